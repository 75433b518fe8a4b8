use blf_runtime::blf_controller;

// Laws whose bound switches with the sign of z_i, and plain backstepping,
// cannot carry a barrier on z2.
#[blf_controller(laws(unified, tee2009(p = 2), quadratic, tan, sblf), barrier(z2))]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f2(_x1: f64, x2: f64) -> f64 { x2 }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
}

fn main() {}
