use blf_runtime::prelude::*;

// A moving-bounds law takes no z1 bounds: they come with the reference.
#[blf_controller(time_varying_bounds)]
mod plant {
    pub fn f1(x1: f64) -> f64 { x1 }
    pub fn g1(_x1: f64) -> f64 { 1.0 }
    pub fn f2(_x1: f64, x2: f64) -> f64 { x2 }
    pub fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
}

fn main() {
    let gains = Gains::new([1.0, 1.0]).unwrap();
    let _ = plant::Unified::new(gains, Bounds::new(0.5, 0.5).unwrap());
}
