// `adapt` naming a field `Params` lacks, listing nothing, or with no `Params`.
use blf_runtime::blf_controller;

#[blf_controller(adapt(b, friction))]
mod unknown_field {
    pub struct Params { pub b: f64 }
    fn f1(x1: f64, p: &Params) -> f64 { -p.b * x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

#[blf_controller(adapt())]
mod empty {
    pub struct Params { pub b: f64 }
    fn f1(x1: f64, p: &Params) -> f64 { -p.b * x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

#[blf_controller(laws(unified), adapt(b))]
mod no_params {
    fn f1(x1: f64) -> f64 { -x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
