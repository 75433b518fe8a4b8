// Every non-smooth construct is reported in one run.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f64) -> f64 { x1.abs() + x1.signum() + x1.min(1.0) + x1.max(0.0) + x1.floor() }
    fn g1(x1: f64) -> f64 { if x1 > 0.0 { 1.0 } else { 2.0 } }
    fn f2(x1: f64, x2: f64) -> f64 {
        match x2 { _ => x1 % 2.0 }
    }
    fn g2(_x1: f64, x2: f64) -> f64 { 1.0 + x2.clamp(0.0, 1.0) }
}

fn main() {}
