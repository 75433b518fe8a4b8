use blf_runtime::blf_controller;

#[blf_controller(scalar = i32)]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

// An f32 law needs f32 plant functions.
#[blf_controller(scalar = f32)]
mod single {
    fn f1(x1: f64) -> f32 { 1.0f64 as f32 + x1 as f32 }
    fn g1(_x1: f32) -> f32 { 1.0f64 }
}

fn main() {}
