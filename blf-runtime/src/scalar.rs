//! The floating-point types a law can be generated in: `f64` (the default)
//! and `f32` (`#[blf_controller(scalar = f32)]`, for FPUs without doubles).

use core::fmt::{Debug, Display};
use core::ops::{Add, Div, Mul, Neg, Sub};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// `f32` or `f64`.
pub trait Scalar:
    sealed::Sealed
    + Copy
    + PartialOrd
    + Debug
    + Display
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// The default floor g₀ of a law's input gains (1e-6): below it a
    /// generated law refuses the state (`ControlError::SingularInputGain`)
    /// rather than divide by a near-zero gᵢ.
    const G_FLOOR: Self;
    /// Whether the value is neither NaN nor infinite.
    fn is_finite(self) -> bool;
    /// The value as an `f64` (exact for both types); errors carry `f64`s.
    fn to_f64(self) -> f64;
    /// The nearest value of this type.
    fn from_f64(v: f64) -> Self;
}

impl Scalar for f64 {
    const ZERO: f64 = 0.0;
    const G_FLOOR: f64 = 1e-6;
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn from_f64(v: f64) -> f64 {
        v
    }
}

impl Scalar for f32 {
    const ZERO: f32 = 0.0;
    const G_FLOOR: f32 = 1e-6;
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    fn from_f64(v: f64) -> f32 {
        v as f32
    }
}

/// Whether every value is finite, the tests combined with a non-short-circuit
/// `&`. The generated laws test all their inputs and results with one call
/// and one `if` (which LLVM may still lay out as a few predictable branches).
///
/// ```
/// use blf_runtime::__private::all_finite;
/// assert!(all_finite([1.0, -2.5e300, 0.0]));
/// assert!(!all_finite([1.0, f64::INFINITY]));
/// assert!(!all_finite([f32::NAN, 1.0f32]));
/// assert!(all_finite::<f64, 0>([]));
/// ```
#[inline(always)]
pub fn all_finite<S: Scalar, const K: usize>(values: [S; K]) -> bool {
    let mut ok = true;
    for v in values {
        ok &= v.is_finite();
    }
    ok
}

/// Calls `f` out of line and marks the call unlikely. The generated laws
/// find their precise error through it, so that their hot path is a few
/// dozen instructions the caller's compiler is willing to inline.
///
/// ```
/// let e = blf_runtime::__private::cold(|| blf_runtime::ControlError::NonFiniteResult { quantity: "u" });
/// assert!(matches!(e, blf_runtime::ControlError::NonFiniteResult { .. }));
/// ```
#[cold]
#[inline(never)]
pub fn cold<T>(f: impl FnOnce() -> T) -> T {
    f()
}
