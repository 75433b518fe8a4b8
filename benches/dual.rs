//! The generated `u` against the same law through forward-mode dual numbers
//! at run time (no code generation, `benches/dual/law.rs`), side by side in
//! one run over the same 4096 inputs, for perspective.
//!
//! `cargo bench --bench dual`

#![allow(clippy::too_many_arguments, unused_variables, dead_code)]

#[path = "eval.rs"]
#[allow(unused)]
mod eval;

#[path = "dual/law.rs"]
mod law;

use blf_runtime::prelude::*;
use criterion::Criterion;
use eval::{ex1, ex2, family4, family6, family8};
use law::{Ex1, Ex2, Family, Params, Plant, Step, Steps2, Steps3, Steps4, Steps6, Steps8};
use std::hint::black_box;

fn pair<P: Plant<N>, S: Step, const N: usize>(
    c: &mut Criterion,
    name: &str,
    b: &Bounds,
    blf: impl Fn(&[f64; N], &Reference<N>) -> Result<f64, ControlError>,
) {
    let data = eval::inputs::<N>(b);
    let k = Params::paper([1.0; N], b);
    let dual = |x: &[f64; N], r: &Reference<N>| law::u::<P, S, N>(*x, r.yd(), *r.derivatives(), &k);
    let mut worst = 0.0f64;
    for (x, r) in &data {
        if let Ok(u) = blf(x, r) {
            worst = worst.max(eval::rel(u, dual(x, r)));
        }
    }
    println!("{name}: max relative difference of u, generated vs dual numbers: {worst:.1e}");
    eval::side_by_side(
        c,
        &format!("dual_vs_blf/{name}"),
        data.len(),
        &mut [
            ("blf_u", &mut || {
                data.iter()
                    .map(|(x, r)| blf(black_box(x), black_box(r)).unwrap_or(0.0))
                    .sum()
            }),
            ("dual", &mut || {
                data.iter()
                    .map(|(x, r)| dual(black_box(x), black_box(r)))
                    .sum()
            }),
        ],
    );
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let b1 = Bounds::new(0.46, 0.06).unwrap();
    let b2 = Bounds::new(0.21, 0.61).unwrap();
    let l1 = ex1::Unified::new(Gains::uniform(1.0).unwrap(), b1);
    pair::<Ex1, Steps2, 2>(&mut c, "ex1", &b1, |x, r| l1.u(x, r));
    let l2 = ex2::Unified::new(Gains::uniform(1.0).unwrap(), b2);
    pair::<Ex2, Steps3, 3>(&mut c, "ex2", &b2, |x, r| l2.u(x, r));
    let l4 = family4::Unified::new(Gains::uniform(1.0).unwrap(), b1);
    pair::<Family, Steps4, 4>(&mut c, "family4", &b1, |x, r| l4.u(x, r));
    let l6 = family6::Unified::new(Gains::uniform(1.0).unwrap(), b1);
    pair::<Family, Steps6, 6>(&mut c, "family6", &b1, |x, r| l6.u(x, r));
    let l8 = family8::Unified::new(Gains::uniform(1.0).unwrap(), b1);
    pair::<Family, Steps8, 8>(&mut c, "family8", &b1, |x, r| l8.u(x, r));
    c.final_summary();
}
