//! The generated `u` against the same unified law evaluated with nested
//! forward-mode dual numbers at run time (`benches/dual/law.rs`): two
//! independent routes to every α̇ᵢ must give the same control.

#![allow(clippy::too_many_arguments, unused_variables, dead_code)]

#[path = "../benches/eval.rs"]
#[allow(unused)]
mod eval;

#[path = "../benches/dual/law.rs"]
mod law;

use blf_runtime::prelude::*;
use eval::{ex1, ex2, family4, family6, family8};
use law::{Ex1, Ex2, Family, Params, Plant, Step, Steps2, Steps3, Steps4, Steps6, Steps8};

/// Worst relative difference of u over the benchmark inputs.
fn worst<P: Plant<N>, S: Step, const N: usize>(
    b: &Bounds,
    kappa: [f64; N],
    blf: impl Fn(&[f64; N], &Reference<N>) -> Result<f64, ControlError>,
) -> f64 {
    let k = Params::paper(kappa, b);
    let mut worst = 0.0f64;
    for (x, r) in eval::inputs::<N>(b).iter().take(512) {
        let u = blf(x, r).expect("admissible input");
        let dual = law::u::<P, S, N>(*x, r.yd(), *r.derivatives(), &k);
        worst = worst.max(eval::rel(u, dual));
    }
    worst
}

#[test]
fn generated_u_equals_dual_numbers_for_the_paper_examples_and_the_family() {
    let b1 = Bounds::new(0.46, 0.06).unwrap();
    let b2 = Bounds::new(0.21, 0.61).unwrap();
    let k1 = [1.5, 0.7];
    let l1 = ex1::Unified::new(Gains::new(k1).unwrap(), b1);
    let k2 = [2.0, 1.0, 0.5];
    let l2 = ex2::Unified::new(Gains::new(k2).unwrap(), b2);
    let l4 = family4::Unified::new(Gains::uniform(1.0).unwrap(), b1);
    let l6 = family6::Unified::new(Gains::uniform(1.0).unwrap(), b1);
    let l8 = family8::Unified::new(Gains::uniform(1.0).unwrap(), b1);
    let results = [
        ("ex1", worst::<Ex1, Steps2, 2>(&b1, k1, |x, r| l1.u(x, r))),
        ("ex2", worst::<Ex2, Steps3, 3>(&b2, k2, |x, r| l2.u(x, r))),
        (
            "family4",
            worst::<Family, Steps4, 4>(&b1, [1.0; 4], |x, r| l4.u(x, r)),
        ),
        (
            "family6",
            worst::<Family, Steps6, 6>(&b1, [1.0; 6], |x, r| l6.u(x, r)),
        ),
        (
            "family8",
            worst::<Family, Steps8, 8>(&b1, [1.0; 8], |x, r| l8.u(x, r)),
        ),
    ];
    for (name, w) in results {
        println!("{name}: worst relative difference {w:.1e}");
        assert!(
            w < 1e-10,
            "{name}: generated u and dual numbers differ by {w:e}"
        );
    }
}

#[test]
fn the_comparison_detects_a_different_gain() {
    let b = Bounds::new(0.21, 0.61).unwrap();
    let law = ex2::Unified::new(Gains::new([2.0, 1.0, 0.5]).unwrap(), b);
    let w = worst::<Ex2, Steps3, 3>(&b, [2.0, 1.0, 0.5 * (1.0 + 1e-6)], |x, r| law.u(x, r));
    assert!(w > 1e-9, "a 1e-6 change of kappa3 went unseen: {w:e}");
}
