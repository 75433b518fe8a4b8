use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    const P: f64 = 1.5;
    fn f1(x1: f64) -> f64 { (1.0 + x1 * x1).powf(P) + 2.0f64.powf(x1) }
    fn g1(x1: f64) -> f64 { 1.0 + x1.powi(x1) }
}

fn main() {}
