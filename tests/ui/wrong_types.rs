use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f32) -> f64 { x1 as f64 }
    fn g1(_x1: f64) -> i32 { 1 }
    fn f2(_x1: f64, x2: f64) { x2; }
    fn g2(_x1: f64, (a, b): (f64, f64)) -> f64 { a + b }
}

fn main() {}
