//! The source of tests/exported/ex1_constraints.rs: example 1 with moving
//! bounds on z1 and a barrier on z2. `cargo run -p blf-cli -- export --lang
//! rust --module ex1_constraints --out tests/exported
//! tests/exported/ex1_constraints_source.rs` writes it (blf-cli's tests keep
//! it current); tests/export.rs compares the two laws.

use blf_runtime::prelude::*;

#[blf_controller(time_varying_bounds, barrier(z2))]
pub mod ex1_constraints {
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
