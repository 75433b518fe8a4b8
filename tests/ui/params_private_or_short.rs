// A private `Params`, and a function that takes `&Params` but too few states.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    struct Params { pub mass: f64 }
    fn f1(x1: f64, p: &Params) -> f64 { -x1 / p.mass }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

#[blf_controller]
mod short {
    pub struct Params { pub mass: f64 }
    fn f1(x1: f64, p: &Params) -> f64 { -x1 / p.mass }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f2(x1: f64, p: &Params) -> f64 { x1 * p.mass }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
}

fn main() {}
