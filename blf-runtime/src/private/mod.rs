//! What generated code calls and nothing else should: the portable
//! elementary functions the plant bodies are rewritten to (`math`,
//! `math32`), φ, and the one-branch check helpers. Not API: it may change
//! in any release (thiserror's `__private` convention).

pub mod math;

pub use crate::barrier::{ln_rem, phi, phi_pair};
pub use crate::law::{unified_guarantee, unified_guarantee_steps};
pub use crate::params::positive;
pub use crate::scalar::{all_finite, cold};
pub use math::math32;

/// φ in `f32`, for laws generated with `scalar = f32`: evaluated in `f64`
/// and rounded once, so it is correctly rounded but for rare ties.
#[inline]
pub fn phi32(x: f32) -> f32 {
    crate::barrier::phi(f64::from(x)) as f32
}

/// [`phi32`] of two arguments at once, bit for bit (see `barrier::phi_pair`).
#[inline]
pub fn phi32_pair(x: [f32; 2]) -> [f32; 2] {
    crate::barrier::phi_pair(x.map(f64::from)).map(|p| p as f32)
}

/// R_k in `f32` (see `barrier::ln_rem`), evaluated in `f64` and rounded once.
#[inline]
pub fn ln_rem32(k: u32, x: f32) -> f32 {
    crate::barrier::ln_rem(k, f64::from(x)) as f32
}
