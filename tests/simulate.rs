//! Closed-loop runs of the paper's example 1 with the generated law: the
//! two solvers agree, the barrier holds, the theory's guarantees hold.

use blf_runtime::metrics::{Certificate, Metrics, decay_check, settling_time};
mod common;

use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{Settings, SimError, simulate};
use common::ex1;

#[test]
fn dormand_prince_and_rk4_agree_on_example_1() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(0.56).unwrap();
    assert!((bounds.ka() - 0.46).abs() < 1e-12 && (bounds.kb() - 0.06).abs() < 1e-12);
    let law = ex1::Unified::new(Gains::new([1.0, 1.0]).unwrap(), bounds);
    let s = Settings::new(20.0, 0.01).unwrap();
    let dp = simulate(
        &ex1::Plant,
        &law,
        &yd,
        [-0.14, 1.5],
        &s.dormand_prince(1e-11, 1e-13).unwrap(),
    )
    .unwrap();
    let rk = simulate(&ex1::Plant, &law, &yd, [-0.14, 1.5], &s.rk4(2e-4).unwrap()).unwrap();
    assert_eq!(dp.len(), 2001);
    assert_eq!(dp.t(), rk.t());
    for (a, b) in dp.x().iter().zip(rk.x()) {
        assert!(
            (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-7,
            "{a:?} vs {b:?}"
        );
    }
    for f in [1e-2, 1e-3, 1e-4] {
        let (a, b) = (
            settling_time(&dp, f).unwrap(),
            settling_time(&rk, f).unwrap(),
        );
        assert!((a - b).abs() < 1e-6 * a, "settling to {f}: {a} vs {b}");
    }
}

#[test]
fn guarantees_hold_on_the_paper_cases() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(0.56).unwrap();
    let gains = Gains::new([2.0, 2.0]).unwrap();
    let law = ex1::Unified::new(gains, bounds);
    let s = Settings::new(20.0, 0.01)
        .unwrap()
        .dormand_prince(1e-11, 1e-13)
        .unwrap();
    for x1 in [-0.2, -0.08, 0.12, 0.24] {
        let run = simulate(&ex1::Plant, &law, &yd, [x1, 1.5], &s).unwrap();
        let m = Metrics::of(&run, &bounds).unwrap();
        assert!(
            m.inside_barrier() && m.constraint_held(0.56),
            "x1(0) = {x1}: {m:?}"
        );
        let cert = Certificate::new(&law, run.out()[0].v).unwrap();
        assert!(cert.holds_for(&run), "certificate, x1(0) = {x1}");
        let d = decay_check(&law, &run).unwrap();
        assert!(
            d.holds(1e-9),
            "V·e^(k̃t) grew by {} at x1(0) = {x1}",
            d.max_relative_increase
        );
        assert!(run.z1().last().unwrap().abs() < 1e-6, "z1 → 0");
    }
}

#[test]
fn an_initial_state_outside_the_barrier_is_rejected() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(0.56).unwrap();
    let law = ex1::Unified::new(Gains::new([1.0, 1.0]).unwrap(), bounds);
    let s = Settings::new(1.0, 0.01).unwrap();
    // z1(0) = 0.3 − 0.2 = 0.1 > kb = 0.06.
    let f = simulate(&ex1::Plant, &law, &yd, [0.3, 0.0], &s).unwrap_err();
    assert!(
        matches!(
            f.error,
            SimError::InitialState(ControlError::OutsideBarrier { .. })
        ),
        "{}",
        f.error
    );
    assert!(f.to_string().contains("invalid initial state"));
}

/// Example 1 with g2 and the coefficients of f2 20 % off: a plant the law
/// was not designed on.
#[allow(dead_code)]
#[blf_controller]
pub mod ex1_off {
    pub fn f1(x1: f64) -> f64 {
        0.1 * x1 * x1
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        0.12 * x1 * x2 - 0.24 * x1
    }
    pub fn g2(x1: f64, _x2: f64) -> f64 {
        1.2 * (1.0 + x1.powi(2))
    }
}

#[test]
fn a_law_runs_on_a_plant_it_was_not_designed_on() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(0.56).unwrap();
    let law = ex1::Unified::new(Gains::new([1.0, 1.0]).unwrap(), bounds);
    let s = Settings::new(10.0, 0.01).unwrap();
    let nominal = simulate(&ex1::Plant, &law, &yd, [-0.14, 1.5], &s).unwrap();
    let off = simulate(&ex1_off::Plant, &law, &yd, [-0.14, 1.5], &s).unwrap();
    let gap = nominal
        .x()
        .iter()
        .zip(off.x())
        .map(|(a, b)| (a[1] - b[1]).abs())
        .fold(0.0, f64::max);
    assert!(gap > 1e-3, "the mismatch changed nothing: {gap:e}");
    let m = Metrics::of(&off, &bounds).unwrap();
    assert!(m.inside_barrier(), "{m:?}");
    assert!(off.z1().last().unwrap().abs() < 1e-2);
}
