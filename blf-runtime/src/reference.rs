//! The reference y_d(t) at one instant, with its first N derivatives.

/// y_d and its derivatives y_d′ … y_d⁽ᴺ⁾ at one instant.
///
/// A law of order N needs all of them: α_k depends on y_d … y_d⁽ᵏ⁾.
///
/// ```
/// use blf_runtime::Reference;
/// // y_d = 0.2 + 0.3 sin t at t = 0: y_d = 0.2, y_d' = 0.3, y_d'' = 0
/// let r = Reference::new(0.2, [0.3, 0.0]);
/// assert_eq!(r.yd(), 0.2);
/// assert_eq!(r.derivative(1), Some(0.3));
/// assert_eq!(r.derivative(3), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference<const N: usize> {
    yd: f64,
    derivatives: [f64; N],
}

impl<const N: usize> Reference<N> {
    /// y_d and `[y_d′, …, y_d⁽ᴺ⁾]`. Values are checked by the law that uses them.
    pub const fn new(yd: f64, derivatives: [f64; N]) -> Self {
        Reference { yd, derivatives }
    }

    /// A constant set point: every derivative is zero.
    pub const fn constant(yd: f64) -> Self {
        Reference {
            yd,
            derivatives: [0.0; N],
        }
    }

    /// y_d itself.
    pub const fn yd(&self) -> f64 {
        self.yd
    }

    /// `[y_d′, …, y_d⁽ᴺ⁾]`.
    pub const fn derivatives(&self) -> &[f64; N] {
        &self.derivatives
    }

    /// y_d⁽ᵐ⁾ for m = 0..=N, `None` beyond.
    pub fn derivative(&self, m: usize) -> Option<f64> {
        if m == 0 {
            Some(self.yd)
        } else {
            self.derivatives.get(m - 1).copied()
        }
    }
}
