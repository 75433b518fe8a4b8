// Bodies that read parameters without taking `&Params`, or use it whole.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    pub struct Params { pub mass: f64 }
    fn f1(x1: f64) -> f64 { -x1 / p.mass }
    fn g1(_x1: f64, p: &Params) -> f64 { p * 2.0 }
}

fn main() {}
