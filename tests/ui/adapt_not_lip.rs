// Unknown parameters where an adaptive law cannot take them: in a g_i, and
// entering an f_i nonlinearly.
use blf_runtime::blf_controller;

#[blf_controller(adapt(b, d))]
mod plant {
    pub struct Params { pub b: f64, pub d: f64, pub k: f64 }
    fn f1(x1: f64, p: &Params) -> f64 { p.b * p.b * x1 + p.k * x1 }
    fn g1(_x1: f64, p: &Params) -> f64 { p.d }
    fn f2(x1: f64, x2: f64, p: &Params) -> f64 { p.d.sin() * x2 + p.b * p.d * x1 }
    fn g2(_x1: f64, _x2: f64, _p: &Params) -> f64 { 1.0 }
}

#[blf_controller(adapt(e))]
mod exponent {
    pub struct Params { pub e: f64 }
    fn f1(x1: f64, p: &Params) -> f64 { (1.0 + x1 * x1).powf(p.e) }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
