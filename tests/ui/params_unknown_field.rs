// A body reads a field that `Params` does not have.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    pub struct Params { pub mass: f64, pub length: f64 }
    fn f1(x1: f64, p: &Params) -> f64 { -p.friction * x1 / p.mass }
    fn g1(_x1: f64, p: &Params) -> f64 { p.length }
}

fn main() {}
