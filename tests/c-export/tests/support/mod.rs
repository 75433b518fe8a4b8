//! What the agreement tests of the exported C share: the status of each
//! Rust error, the tolerances and the random inputs.

#![allow(dead_code)]

use blf_runtime::ControlError;
use blf_test_support::Rng;

/// The C status of a Rust error (the header's `enum NAME_status`).
pub fn status(e: &ControlError) -> i32 {
    match e {
        ControlError::NonFiniteState { .. } => 1,
        ControlError::NonFiniteReference { .. } => 2,
        ControlError::OutsideBarrier { .. } => 3,
        ControlError::OutsideStepBarrier { .. } => 8,
        ControlError::SingularInputGain { .. } => 4,
        ControlError::NonFiniteResult { .. } => 5,
        // The C checks a law's parameters together: gains, bounds, fields.
        ControlError::NonFiniteParameter { .. } => INVALID_PARAMETER,
        ControlError::NonFiniteEstimate { .. } => 7,
        other => panic!("no C status for {other:?}"),
    }
}

pub const INVALID_PARAMETER: i32 = 6;

/// 1e-13 relative for f64 and 1e-6 for f32 (a few ulps), the contract; on
/// x86-64 0: gcc -O2 does not contract `a*b + c` into an FMA there, and the
/// C computes every value as the Rust law does.
#[cfg(not(target_arch = "x86_64"))]
pub const TOL_F64: f64 = 1e-13;
#[cfg(not(target_arch = "x86_64"))]
pub const TOL_F32: f64 = 1e-6;
#[cfg(target_arch = "x86_64")]
pub const TOL_F64: f64 = 0.0;
#[cfg(target_arch = "x86_64")]
pub const TOL_F32: f64 = 0.0;

/// How many points ended with each status (index = status).
pub type Stats = [usize; 8];

pub fn close(a: f64, b: f64, tol: f64) -> bool {
    a.to_bits() == b.to_bits() || (a - b).abs() <= tol * a.abs().max(b.abs())
}

/// A value for one input: mostly in range, sometimes hostile.
pub fn pick(rng: &mut Rng, lo: f64, hi: f64, hostile: bool) -> f64 {
    const SPECIAL: [f64; 10] = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e300,
        -1e300,
        1e-310,
        0.0,
        -0.0,
        f64::MAX,
        -5.0,
    ];
    if hostile && rng.uniform(0.0, 1.0) < 0.1 {
        SPECIAL[(rng.next_u64() % SPECIAL.len() as u64) as usize]
    } else {
        rng.uniform(lo, hi)
    }
}
