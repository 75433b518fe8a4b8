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
    moving: Option<MovingBounds<N, S>>,
}

/// z1's bounds at one instant, with their first N derivatives, for a law
/// with `time_varying_bounds` (see [`Reference::with_bounds`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingBounds<const N: usize, S: Scalar = f64> {
    ka: S,
    kb: S,
    ka_derivatives: [S; N],
    kb_derivatives: [S; N],
}

impl<const N: usize, S: Scalar> MovingBounds<N, S> {
    /// ka with `[ka′, …, ka⁽ᴺ⁾]` and kb with `[kb′, …, kb⁽ᴺ⁾]` (see
    /// [`Reference::with_moving_bounds`]).
    pub const fn new(ka: S, ka_derivatives: [S; N], kb: S, kb_derivatives: [S; N]) -> Self {
        MovingBounds {
            ka,
            kb,
            ka_derivatives,
            kb_derivatives,
        }
    }

    /// The lower barrier distance ka (z1 > −ka).
    pub const fn ka(&self) -> S {
        self.ka
    }

    /// The upper barrier distance kb (z1 < kb).
    pub const fn kb(&self) -> S {
        self.kb
    }

    /// `[ka′, …, ka⁽ᴺ⁾]`.
    pub const fn ka_derivatives(&self) -> &[S; N] {
        &self.ka_derivatives
    }

    /// `[kb′, …, kb⁽ᴺ⁾]`.
    pub const fn kb_derivatives(&self) -> &[S; N] {
        &self.kb_derivatives
    }
}

impl<const N: usize, S: Scalar> Reference<N, S> {
    /// y_d and `[y_d′, …, y_d⁽ᴺ⁾]` (in the law's scalar type; plain literals
    /// are `f64`). Values are checked by the law that uses them.
    pub const fn new(yd: S, derivatives: [S; N]) -> Self {
        Reference {
            yd,
            derivatives,
            moving: None,
        }
    }

    /// A constant set point: every derivative is zero.
    pub const fn constant(yd: S) -> Self {
        Reference {
            yd,
            derivatives: [S::ZERO; N],
            moving: None,
        }
    }

    /// The same reference with z1's bounds at this instant, for a law with
    /// `time_varying_bounds`: `[ka, ka′, …, ka⁽ᴺ⁾]` and `[kb, kb′, …,
    /// kb⁽ᴺ⁾]` (N + 1 values each; another length fails to build, an error
    /// `cargo build` reports where the call is instantiated and `cargo
    /// check` does not). The
    /// law checks them: ka, kb > 0 and every derivative finite, else
    /// `ControlError::InvalidMovingBound`.
    ///
    /// For an output envelope ℓ(t) < y < h(t), ka = y_d − ℓ and kb = h − y_d
    /// (`signal::Envelope` computes them).
    ///
    /// ```
    /// use blf_runtime::Reference;
    /// let r = Reference::new(0.2, [0.3, 0.0]).with_bounds([0.5, -0.1, 0.0], [0.4, 0.0, 0.0]);
    /// let b = r.moving_bounds().unwrap();
    /// assert_eq!((b.ka(), b.kb(), b.ka_derivatives()[0]), (0.5, 0.4, -0.1));
    /// assert!(Reference::new(0.2, [0.3, 0.0]).moving_bounds().is_none());
    /// ```
    pub const fn with_bounds<const M: usize>(self, ka: [S; M], kb: [S; M]) -> Self {
        const {
            assert!(
                M == N + 1,
                "with_bounds takes N + 1 values of each bound: the bound and its N derivatives"
            )
        };
        let mut ka_derivatives = [S::ZERO; N];
        let mut kb_derivatives = [S::ZERO; N];
        let mut m = 0;
        while m < N {
            ka_derivatives[m] = ka[m + 1];
            kb_derivatives[m] = kb[m + 1];
            m += 1;
        }
        self.with_moving_bounds(MovingBounds::new(
            ka[0],
            ka_derivatives,
            kb[0],
            kb_derivatives,
        ))
    }

    /// The same reference with z1's bounds `bounds`: what
    /// [`with_bounds`](Self::with_bounds) does, for code generic in N
    /// (which cannot write an array of N + 1).
    pub const fn with_moving_bounds(mut self, bounds: MovingBounds<N, S>) -> Self {
        self.moving = Some(bounds);
        self
    }

    /// z1's bounds of [`with_bounds`](Self::with_bounds), if given.
    pub const fn moving_bounds(&self) -> Option<&MovingBounds<N, S>> {
        self.moving.as_ref()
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
        let cast = |d: S| L::from_f64(d.to_f64());
        Reference {
            yd: cast(self.yd),
            derivatives: self.derivatives.map(cast),
            moving: self.moving.map(|m| MovingBounds {
                ka: cast(m.ka),
                kb: cast(m.kb),
                ka_derivatives: m.ka_derivatives.map(cast),
                kb_derivatives: m.kb_derivatives.map(cast),
            }),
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
