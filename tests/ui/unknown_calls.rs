use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn helper(x: f64) -> f64 { x }
    fn f1(x1: f64) -> f64 { x1.cbrt() + helper(x1) + sin(x1) }
    fn g1(x1: f64) -> f64 { 1.0 + f64::hypot(x1, 1.0) }
}

fn main() {}
