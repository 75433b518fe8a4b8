use blf_runtime::blf_controller;

#[blf_controller]
mod plant {
    #[allow(non_upper_case_globals)]
    const ka: f64 = 0.5;
    const KA: f64 = 0.5; // fine
    pub struct Plant;
    fn f1(x1: f64) -> f64 { KA * x1 }
    fn g1(_x1: f64) -> f64 { 1.0 }
}

fn main() {}
