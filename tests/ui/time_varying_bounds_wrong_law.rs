use blf_runtime::blf_controller;

// Moving bounds apply to the unified law alone, and not with the paper's
// κ̃₁ = max²/min (not differentiable where ka = kb).
#[blf_controller(laws(unified(kappa_tilde = paper), sblf, tee2009(p = 2)), time_varying_bounds)]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f2(_x1: f64, x2: f64) -> f64 { x2 }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
}

#[blf_controller(time_varying_bounds, time_varying_bounds)]
mod twice {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
