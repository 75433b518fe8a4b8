// f2 depends on x3: not strict-feedback. g1 takes no state.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1() -> f64 { 1.0 }
    fn f2(x1: f64, x2: f64, x3: f64) -> f64 { x1 + x2 + x3 }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
}

fn main() {}
