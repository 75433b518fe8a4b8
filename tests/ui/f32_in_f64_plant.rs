// f32 signatures in a plant without `scalar = f32`.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f32) -> f32 { x1 }
    fn g1(_x1: f64) -> f32 { 1.0 }
}

fn main() {}
