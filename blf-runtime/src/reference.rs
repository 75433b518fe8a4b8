//! The reference y_d(t) at one instant, with its first N derivatives.

use crate::scalar::Scalar;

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
pub struct Reference<const N: usize, S: Scalar = f64> {
    yd: S,
    derivatives: [S; N],
}

impl<const N: usize, S: Scalar> Reference<N, S> {
    /// y_d and `[y_d′, …, y_d⁽ᴺ⁾]` (in the law's scalar type; plain literals
    /// are `f64`). Values are checked by the law that uses them.
    pub const fn new(yd: S, derivatives: [S; N]) -> Self {
        Reference { yd, derivatives }
    }

    /// A constant set point: every derivative is zero.
    pub const fn constant(yd: S) -> Self {
        Reference {
            yd,
            derivatives: [S::ZERO; N],
        }
    }

    /// y_d itself.
    pub const fn yd(&self) -> S {
        self.yd
    }

    /// `[y_d′, …, y_d⁽ᴺ⁾]`.
    pub const fn derivatives(&self) -> &[S; N] {
        &self.derivatives
    }

    /// The same reference in another float type (rounded to nearest).
    #[cfg(feature = "sim")]
    pub(crate) fn cast<L: Scalar>(&self) -> Reference<N, L> {
        Reference {
            yd: L::from_f64(self.yd.to_f64()),
            derivatives: self.derivatives.map(|d| L::from_f64(d.to_f64())),
        }
    }

    /// y_d⁽ᵐ⁾ for m = 0..=N, `None` beyond.
    pub fn derivative(&self, m: usize) -> Option<S> {
        if m == 0 {
            Some(self.yd)
        } else {
            self.derivatives.get(m - 1).copied()
        }
    }
}
