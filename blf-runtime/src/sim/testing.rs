//! Plants, laws and references shared by the simulator's tests.

use crate::error_kinds::ControlError;
use crate::law::{Controller, Output, StrictFeedback};
use crate::reference::Reference;
use crate::signal::Signal;

/// y_d = 0 with every derivative 0.
pub(super) struct Zero;

impl Signal for Zero {
    fn derivative(&self, _t: f64, _k: usize) -> f64 {
        0.0
    }
}

/// ẋ = a·x + u.
pub(super) struct Scalar1 {
    pub(super) a: f64,
}

impl StrictFeedback<1> for Scalar1 {
    fn f(&self, x: &[f64; 1]) -> [f64; 1] {
        [self.a * x[0]]
    }
    fn g(&self, _x: &[f64; 1]) -> [f64; 1] {
        [1.0]
    }
}

/// u = −k·z1 with z1 = x − y_d, refusing |z1| ≥ `limit` like a barrier.
pub(super) struct Proportional {
    pub(super) k: f64,
    pub(super) limit: f64,
}

impl Controller<1> for Proportional {
    fn control(&self, x: &[f64; 1], r: &Reference<1>) -> Result<Output<1>, ControlError> {
        let z = x[0] - r.yd();
        if z.abs() >= self.limit {
            return Err(ControlError::OutsideBarrier {
                z1: z,
                ka: self.limit,
                kb: self.limit,
            });
        }
        let u = -self.k * z;
        Ok(Output {
            u,
            z: [z],
            alpha: [u],
            v: 0.5 * z * z,
            v_dot: 0.0,
        })
    }
}
