//! Order 8 expands, compiles and satisfies the closed-loop identity. The
//! plant is the benchmark family f1 = 0.1·x1², f_i = 0.1·x_i·x1 + sin(x_(i−1)),
//! g_i = 1 + x1²/(i+1).

// f_i takes x1..x_i: order 8 means eight parameters.
#![allow(clippy::too_many_arguments)]

mod common;

use blf_runtime::prelude::*;

#[blf_controller]
pub mod order8 {
    pub fn f1(x1: f64) -> f64 {
        0.1 * x1 * x1
    }
    pub fn g1(x1: f64) -> f64 {
        1.0 + x1 * x1 / 2.0
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        0.1 * x2 * x1 + x1.sin()
    }
    pub fn g2(x1: f64, _x2: f64) -> f64 {
        1.0 + x1 * x1 / 3.0
    }
    pub fn f3(x1: f64, x2: f64, x3: f64) -> f64 {
        0.1 * x3 * x1 + x2.sin()
    }
    pub fn g3(x1: f64, _x2: f64, _x3: f64) -> f64 {
        1.0 + x1 * x1 / 4.0
    }
    pub fn f4(x1: f64, _x2: f64, x3: f64, x4: f64) -> f64 {
        0.1 * x4 * x1 + x3.sin()
    }
    pub fn g4(x1: f64, _x2: f64, _x3: f64, _x4: f64) -> f64 {
        1.0 + x1 * x1 / 5.0
    }
    pub fn f5(x1: f64, _x2: f64, _x3: f64, x4: f64, x5: f64) -> f64 {
        0.1 * x5 * x1 + x4.sin()
    }
    pub fn g5(x1: f64, _x2: f64, _x3: f64, _x4: f64, _x5: f64) -> f64 {
        1.0 + x1 * x1 / 6.0
    }
    pub fn f6(x1: f64, _x2: f64, _x3: f64, _x4: f64, x5: f64, x6: f64) -> f64 {
        0.1 * x6 * x1 + x5.sin()
    }
    pub fn g6(x1: f64, _x2: f64, _x3: f64, _x4: f64, _x5: f64, _x6: f64) -> f64 {
        1.0 + x1 * x1 / 7.0
    }
    pub fn f7(x1: f64, _x2: f64, _x3: f64, _x4: f64, _x5: f64, x6: f64, x7: f64) -> f64 {
        0.1 * x7 * x1 + x6.sin()
    }
    pub fn g7(x1: f64, _x2: f64, _x3: f64, _x4: f64, _x5: f64, _x6: f64, _x7: f64) -> f64 {
        1.0 + x1 * x1 / 8.0
    }
    pub fn f8(x1: f64, _x2: f64, _x3: f64, _x4: f64, _x5: f64, _x6: f64, x7: f64, x8: f64) -> f64 {
        0.1 * x8 * x1 + x7.sin()
    }
    pub fn g8(
        x1: f64,
        _x2: f64,
        _x3: f64,
        _x4: f64,
        _x5: f64,
        _x6: f64,
        _x7: f64,
        _x8: f64,
    ) -> f64 {
        1.0 + x1 * x1 / 9.0
    }
}

#[test]
fn order_8_compiles_and_satisfies_the_identity() {
    assert_eq!(order8::ORDER, 8);
    let b = Bounds::new(0.46, 0.06).unwrap();
    let law = order8::Unified::new(Gains::uniform(1.0).unwrap(), b);
    let worst = common::check_identity(&order8::Plant, &law, b, 8, 50);
    println!(
        "order 8: COST = {:?} ({} ops), worst identity error {worst:.1e}",
        order8::COST,
        order8::COST.total()
    );
}
