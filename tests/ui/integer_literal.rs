// Integer literals in an f64 body: the macro names the fix.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f64) -> f64 { -2 * x1 }
    fn g1(x1: f64) -> f64 { 1.0 + x1.powi(2) / 3 + f64::powi(x1, 2) }
}

fn main() {}
