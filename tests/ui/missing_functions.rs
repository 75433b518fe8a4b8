// A gap (f2, g2 missing) in an order-3 plant.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f3(_x1: f64, _x2: f64, x3: f64) -> f64 { x3 }
    fn g3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 1.0 }
}

fn main() {}
