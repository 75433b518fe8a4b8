use blf_runtime::blf_controller;

#[blf_controller(laws(unified, bogus), speed = 3)]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
