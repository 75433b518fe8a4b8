//! Evaluation time of the adaptive laws' `control` (ns per call over 4096
//! admissible inputs) on the adaptive family
//! (`blf_test_support::adaptive_family!`: the benchmark family with two
//! unknowns in fₙ, `adapt(a, b)`) at n = 2, 4, 6, 8, and on its unmatched
//! variant (unknowns in f1) at n = 4, 6, each next to the non-adaptive law
//! of the same family, in interleaved rounds.
//!
//! `cargo bench --bench adaptive`

#![allow(clippy::too_many_arguments, unused_variables)]

use blf_runtime::prelude::*;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

#[path = "eval.rs"]
#[allow(dead_code)]
mod eval;

blf_test_support::adaptive_family!(pub mod adaptive_family2: f64, order = 2, adapt(a, b));
blf_test_support::adaptive_family!(pub mod adaptive_family4: f64, order = 4, adapt(a, b));
blf_test_support::adaptive_family!(pub mod adaptive_family6: f64, order = 6, adapt(a, b));
blf_test_support::adaptive_family!(pub mod adaptive_family8: f64, order = 8, adapt(a, b));

blf_test_support::adaptive_family!(pub mod unmatched4: f64, order = 4, unknowns in f1, adapt(a, b));
blf_test_support::adaptive_family!(pub mod unmatched6: f64, order = 6, unknowns in f1, adapt(a, b));

blf_test_support::family!(pub mod family2: f64, order = 2);
blf_test_support::family!(pub mod family4: f64, order = 4);
blf_test_support::family!(pub mod family6: f64, order = 6);
blf_test_support::family!(pub mod family8: f64, order = 8);

macro_rules! pair {
    ($c:expr, $fixed:ident, $adaptive:ident, $n:literal) => {{
        let b = Bounds::new(0.46, 0.06).unwrap();
        let data = eval::inputs::<$n>(&b);
        let fixed = $fixed::Unified::new(Gains::uniform(1.0).unwrap(), b);
        let adaptive = $adaptive::Unified::new(
            Gains::uniform(1.0).unwrap(),
            b,
            $adaptive::Params { a: 0.0, b: 0.0 },
            Adaptation::new([1.0, 1.0]).unwrap(),
        );
        let theta_hat = [0.3, -0.2];
        let mut run_fixed = || {
            let mut acc = 0.0;
            for (x, r) in &data {
                if let Ok(out) = fixed.control(black_box(x), black_box(r)) {
                    acc += out.u;
                }
            }
            acc
        };
        let mut run_adaptive = || {
            let mut acc = 0.0;
            for (x, r) in &data {
                if let Ok(out) = adaptive.control(black_box(x), black_box(&theta_hat), black_box(r))
                {
                    acc += out.u + out.theta_hat_dot[0];
                }
            }
            acc
        };
        println!(
            "n = {}: COST non-adaptive {}, adaptive {}",
            $n,
            $fixed::COST.total(),
            $adaptive::COST.total()
        );
        eval::side_by_side(
            $c,
            concat!("adaptive/", stringify!($adaptive)),
            data.len(),
            &mut [
                ("non-adaptive", &mut run_fixed),
                ("adaptive", &mut run_adaptive),
            ],
        );
    }};
}

fn adaptive(c: &mut Criterion) {
    pair!(c, family2, adaptive_family2, 2);
    pair!(c, family4, adaptive_family4, 4);
    pair!(c, family6, adaptive_family6, 6);
    pair!(c, family8, adaptive_family8, 8);
    pair!(c, family4, unmatched4, 4);
    pair!(c, family6, unmatched6, 6);
}

criterion_group!(benches, adaptive);
criterion_main!(benches);
