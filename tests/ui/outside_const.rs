// A body that reaches outside the plant module.
use blf_runtime::blf_controller;

const OUTSIDE: f64 = 0.5;

#[blf_controller]
mod plant {
    fn f1(x1: f64) -> f64 { super::OUTSIDE * x1 }
    const INSIDE: f64 = 2.0;
    fn g1(_x1: f64) -> f64 { crate::OUTSIDE + self::INSIDE }
}

fn main() {}
