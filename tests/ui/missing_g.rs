use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
}

fn main() {}
