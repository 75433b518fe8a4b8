// Bodies are smooth f64 expressions: no casts, returns, f32, unknown names.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    const N: usize = 3;
    fn f1(x1: f64) -> f64 {
        let (a, b) = (x1, x1);
        return a + b;
    }
    fn g1(x1: f64) -> f64 { 1.0f32 as f64 + y + N as f64 + x1 }
    fn f2(x1: f64, _x2: f64) -> f64 { x1 % 2.0 }
    fn g2(_x1: f64, x2: f64) -> f64 { x2 == 1.0 }
}

fn main() {}
