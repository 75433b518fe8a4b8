use blf_runtime::blf_controller;

#[blf_controller(barrier(z2, z3))]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f2(_x1: f64, x2: f64) -> f64 { x2 }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
}

#[blf_controller(barrier(z2))]
mod first_order {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
