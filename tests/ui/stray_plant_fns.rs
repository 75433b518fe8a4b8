// f0 and g01 are no plant functions; f3 has no g3 in an order-2 plant.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f0(x1: f64) -> f64 { x1 }
    fn g01(x1: f64) -> f64 { x1 }
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f2(_x1: f64, x2: f64) -> f64 { x2 }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
    fn f3(_x1: f64, _x2: f64, x3: f64) -> f64 { x3 }
}

fn main() {}
