use blf_runtime::blf_controller;

#[blf_controller(laws(tee2009(p = 2)))]
mod plant {
    fn f1(x1: f64) -> f64 { x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
    fn f2(_x1: f64, x2: f64) -> f64 { x2 }
    fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
    fn f3(_x1: f64, _x2: f64, x3: f64) -> f64 { x3 }
    fn g3(_x1: f64, _x2: f64, _x3: f64) -> f64 { 1.0 }
}

fn main() {}
