// The plant modules the Python tests export (`blf export --lang python`)
// and `src/main.rs` runs in Rust: one for each shape of the classes'
// API.

use blf_runtime::prelude::*;

/// Example 1 of the paper, every law.
#[blf_controller(laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal))]
pub mod ex1 {
    pub fn f1(x1: f64) -> f64 {
        0.1 * x1 * x1
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        0.1 * x1 * x2 - 0.2 * x1
    }
    pub fn g2(x1: f64, _x2: f64) -> f64 {
        1.0 + x1.powi(2)
    }
}

/// Order 3 with a barrier on every error (bounds per step, κ̃ per step).
#[blf_controller(laws(unified, sblf), barrier(z2, z3))]
pub mod chain3 {
    pub fn f1(x1: f64) -> f64 {
        x1 * x1 * (1.0 - x1)
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        -x1.sin() - 0.5 * x2
    }
    pub fn g2(_x1: f64, _x2: f64) -> f64 {
        1.0
    }
    pub fn f3(_x1: f64, x2: f64, x3: f64) -> f64 {
        0.2 * x2 * x3
    }
    pub fn g3(x1: f64, _x2: f64, _x3: f64) -> f64 {
        2.0 + x1.cos()
    }
}

/// Example 1 with z1's bounds moving and a barrier on z2.
#[blf_controller(time_varying_bounds, barrier(z2))]
pub mod funnel {
    pub fn f1(x1: f64) -> f64 {
        0.1 * x1 * x1
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        0.1 * x1 * x2 - 0.2 * x1
    }
    pub fn g2(x1: f64, _x2: f64) -> f64 {
        1.0 + x1.powi(2)
    }
}

/// Example 1 with a disturbance d and a gain b in `Params`, d adapted.
#[blf_controller(laws(unified, sblf), adapt(d))]
pub mod load {
    pub struct Params {
        pub b: f64,
        pub d: f64,
    }
    pub fn f1(x1: f64, _p: &Params) -> f64 {
        0.1 * x1 * x1
    }
    pub fn g1(_x1: f64, _p: &Params) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64, p: &Params) -> f64 {
        0.1 * x1 * x2 - 0.2 * x1 + p.d
    }
    pub fn g2(x1: f64, _x2: f64, p: &Params) -> f64 {
        p.b + x1.powi(2)
    }
}

/// Example 1 in f32.
#[blf_controller(laws(unified, tan), scalar = f32)]
pub mod single {
    pub fn f1(x1: f32) -> f32 {
        0.1 * x1 * x1
    }
    pub fn g1(_x1: f32) -> f32 {
        1.0
    }
    pub fn f2(x1: f32, x2: f32) -> f32 {
        0.1 * x1 * x2 - 0.2 * x1
    }
    pub fn g2(x1: f32, _x2: f32) -> f32 {
        1.0 + x1.powi(2)
    }
}
