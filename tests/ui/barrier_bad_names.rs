use blf_runtime::blf_controller;

// z1 always has its barrier; there is no z0; z2 twice; x2 is a state, not
// an error; z02 is not how z2 is written; `barrier` given twice.
#[blf_controller(barrier(z1, z0, z2, z2, x2, z02), barrier(z2))]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f2(_x1: f64, x2: f64) -> f64 { x2 }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
}

#[blf_controller(barrier())]
mod empty {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
