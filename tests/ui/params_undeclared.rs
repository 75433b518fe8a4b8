// A plant function takes `&Params`, but the module declares none; and a
// body reads a field with no `Params` at all.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f64, p: &Params) -> f64 { -x1 / p.mass }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

#[blf_controller]
mod other {
    fn f1(x1: f64) -> f64 { -x1 / q.mass }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
