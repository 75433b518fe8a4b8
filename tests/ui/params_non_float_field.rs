// Fields of `Params` that are not the plant's scalar type.
use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    pub struct Params { pub mass: f64, pub links: usize, pub damping: f32 }
    fn f1(x1: f64, p: &Params) -> f64 { -x1 / p.mass }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

#[blf_controller]
mod tuple {
    pub struct Params(f64);
    fn f1(x1: f64) -> f64 { -x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
