// Every law-list mistake is reported in one run.
use blf_runtime::blf_controller;

#[blf_controller(laws(unified(kappa_tilde = loose), tee2009, tee2009(p = 3), sblf(k = 1), sblf, sblf, lqr))]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
