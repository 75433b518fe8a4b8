//! Adaptive laws (`adapt(...)`): the closed-loop identity of the tuning-
//! function design, dV/dt = −W1 − Σ κi·zi² for V = V1 + Σ zi²/2 +
//! ½·θ̃ᵀΓ⁻¹θ̃, checked by differentiating V numerically along the augmented
//! loop (the true plant, θ̂′ = Γτ), and the estimate removing the offset a
//! constant disturbance leaves under the non-adaptive law.

mod common;

use blf_runtime::metrics::{Metrics, mean_z1_from};
use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{
    Rig, Settings, SimError, simulate, simulate_adaptive, simulate_adaptive_on, simulate_on,
};
use common::{Rng, ridders};

blf_test_support::ex1_load!(pub mod ex1_d: f64, laws(unified, tee2009(p = 4), quadratic), adapt(d));
// The same plant with d known to the law (designed with d = 0: the load is
// not modelled).
blf_test_support::ex1_load!(pub mod ex1_fixed: f64);
blf_test_support::ex2_coefficient!(pub mod ex2_a: f64, laws(unified, tee2009(p = 4)), adapt(a));
blf_test_support::ex2_coefficient!(pub mod ex2_fixed: f64);
blf_test_support::dc_arm!(pub mod arm: f64, laws(unified), adapt(b, load));
blf_test_support::dc_arm!(pub mod arm_fixed: f64);

// The third-order DC-motor arm of docs/hardware.md, its load adapted.
#[path = "../examples/rig/arm.rs"]
#[macro_use]
mod arm_plant;
arm!(
    /// The arm of docs/hardware.md as designed.
    hardware_arm,
    0.05
);
arm!(
    /// The same with the load torque adapted.
    load hardware_arm_load,
    0.05,
    adapt(load)
);

/// Order 1, the unknown in f1 (τ1 = r·φ1 alone).
#[blf_controller(laws(unified, sblf), adapt(a))]
pub mod first {
    pub struct Params {
        pub a: f64,
    }
    pub fn f1(x1: f64, p: &Params) -> f64 {
        p.a * x1.sin() - x1
    }
    pub fn g1(x1: f64, _p: &Params) -> f64 {
        2.0 + x1.cos()
    }
}

// Order 3, two unknowns entering several f_i, a known parameter next to
// them, `adapt(b, a)` in another order than the fields (every
// tuning-function term is exercised).
blf_test_support::adaptive3!(pub mod third: f64, laws(unified, tee2009(p = 4), universal), adapt(b, a));

/// The relative error of the identity at one point: the numerical
/// derivative of V (with the true θ) along ẋ = F(x, u) on the true plant,
/// θ̂′ = Γτ and y_d^(m)′ = y_d^(m+1), against the law's `v_dot`.
#[allow(clippy::too_many_arguments)]
fn identity_error<const N: usize, const Q: usize>(
    plant: &impl StrictFeedback<N>,
    law: &impl AdaptiveController<N, Q>,
    bounds: Bounds,
    theta: [f64; Q],
    gamma: [f64; Q],
    x: [f64; N],
    theta_hat: [f64; Q],
    yd: [f64; N],
    yd0: f64,
) -> f64 {
    let r = Reference::new(yd0, yd);
    let out = law.control(&x, &theta_hat, &r).expect("admissible point");
    let dx = plant.vector_field(&x, out.u);
    let z1 = x[0] - yd0;
    let margin = (z1 + bounds.ka()).min(bounds.kb() - z1).min(z1.abs());
    let speed = (dx[0] - yd[0]).abs().max(1e-300);
    let h = (0.1 * margin / speed).min(1e-3);
    let v_at = |s: f64| {
        let xs: [f64; N] = std::array::from_fn(|i| x[i] + s * dx[i]);
        let ths: [f64; Q] = std::array::from_fn(|q| theta_hat[q] + s * out.theta_hat_dot[q]);
        let ys: [f64; N] = std::array::from_fn(|i| {
            if i + 1 < N {
                yd[i] + s * yd[i + 1]
            } else {
                yd[i]
            }
        });
        let o = law.control(&xs, &ths, &Reference::new(yd0 + s * yd[0], ys));
        o.map_or(f64::NAN, |o| {
            o.v + (0..Q)
                .map(|q| (theta[q] - ths[q]).powi(2) / (2.0 * gamma[q]))
                .sum::<f64>()
        })
    };
    let (fd, _) = ridders(v_at, h);
    (fd - out.v_dot).abs() / out.v_dot.abs().max(1e-300)
}

/// The identity at `points` random admissible points; the worst error.
fn check<const N: usize, const Q: usize>(
    plant: &impl StrictFeedback<N>,
    law: &impl AdaptiveController<N, Q>,
    bounds: Bounds,
    theta: [f64; Q],
    gamma: [f64; Q],
    seed: u64,
) -> f64 {
    let mut rng = Rng(seed);
    let mut worst = 0.0f64;
    for _ in 0..40 {
        let (x, yd0, yd) = common::admissible_point::<N>(&mut rng, bounds);
        let theta_hat: [f64; Q] = std::array::from_fn(|q| theta[q] + rng.uniform(-1.0, 1.0));
        let e = identity_error(plant, law, bounds, theta, gamma, x, theta_hat, yd, yd0);
        assert!(
            e < 1e-7,
            "identity fails at x = {x:?}, theta_hat = {theta_hat:?}: relative error {e:e}"
        );
        worst = worst.max(e);
    }
    worst
}

#[test]
fn closed_loop_identity_holds_along_the_augmented_loop() {
    let bounds = Bounds::new(0.5, 0.4).unwrap();

    let gamma = Adaptation::new([3.0]).unwrap();
    let truth = ex1_d::Params { d: 5.0 };
    let plant = ex1_d::Plant::new(truth);
    // The law's copy of d is not read: the estimate replaces it.
    let guess = ex1_d::Params { d: f64::NAN };
    let g2 = Gains::new([1.0, 2.0]).unwrap();
    let mut worst = vec![
        check(
            &plant,
            &ex1_d::Unified::new(g2, bounds, guess, gamma),
            bounds,
            [5.0],
            [3.0],
            1,
        ),
        check(
            &plant,
            &ex1_d::Tee2009::new(g2, bounds, guess, gamma),
            bounds,
            [5.0],
            [3.0],
            2,
        ),
        check(
            &plant,
            &ex1_d::Quadratic::new(g2, bounds, guess, gamma),
            bounds,
            [5.0],
            [3.0],
            3,
        ),
    ];

    let truth = first::Params { a: -0.7 };
    let plant = first::Plant::new(truth);
    let g1 = Gains::new([1.5]).unwrap();
    let gamma1 = Adaptation::new([0.5]).unwrap();
    worst.push(check(
        &plant,
        &first::Unified::new(g1, bounds, truth, gamma1),
        bounds,
        [-0.7],
        [0.5],
        4,
    ));
    worst.push(check(
        &plant,
        &first::Sblf::new(g1, bounds, truth, gamma1),
        bounds,
        [-0.7],
        [0.5],
        5,
    ));

    // θ = (b, a) in adapt's order.
    let truth = third::Params {
        a: 0.4,
        c: 1.5,
        b: -0.8,
    };
    let plant = third::Plant::new(truth);
    let g3 = Gains::new([1.0, 2.0, 1.5]).unwrap();
    let gamma2 = Adaptation::new([2.0, 0.7]).unwrap();
    let th = [-0.8, 0.4];
    let gm = [2.0, 0.7];
    worst.push(check(
        &plant,
        &third::Unified::new(g3, bounds, truth, gamma2),
        bounds,
        th,
        gm,
        6,
    ));
    worst.push(check(
        &plant,
        &third::Tee2009::new(g3, bounds, truth, gamma2),
        bounds,
        th,
        gm,
        7,
    ));
    worst.push(check(
        &plant,
        &third::Universal::new(g3, bounds, truth, gamma2),
        bounds,
        th,
        gm,
        8,
    ));
    println!("worst relative errors of the identity: {worst:?}");
}

// The third-order plant with barriers on z2 and z3 as well: the tuning
// functions carry r_k = ∂V_k/∂z_k where a quadratic step has z_k.
blf_test_support::adaptive3!(pub mod third_barriers: f64, laws(unified, universal), adapt(b, a), barrier(z2, z3));

#[test]
fn the_adaptive_identity_holds_with_barriers_on_the_errors() {
    let bounds = Bounds::new(0.5, 0.4).unwrap();
    // Wide, so that the random points are inside, and asymmetric, so that
    // r_k is far from z_k (for the unified law r ≈ z/100 near 0 with these
    // bounds; for the universal one r = s·s′ differs from z at O(z/a)).
    let wide = [
        bounds,
        Bounds::new(300.0, 100.0).unwrap(),
        Bounds::new(200.0, 150.0).unwrap(),
    ];
    let truth = third_barriers::Params {
        a: 0.4,
        c: 1.5,
        b: -0.8,
    };
    let plant = third_barriers::Plant::new(truth);
    let g3 = Gains::new([1.0, 2.0, 1.5]).unwrap();
    let gamma = Adaptation::new([2.0, 0.7]).unwrap();
    let worst = [
        check(
            &plant,
            &third_barriers::Unified::new(g3, wide, truth, gamma),
            bounds,
            [-0.8, 0.4],
            [2.0, 0.7],
            9,
        ),
        check(
            &plant,
            &third_barriers::Universal::new(g3, wide, truth, gamma),
            bounds,
            [-0.8, 0.4],
            [2.0, 0.7],
            10,
        ),
    ];
    println!("worst relative errors of the identity with barrier(z2, z3): {worst:?}");
}

/// The same check detects a law whose adaptation term is off (an estimate
/// moving at another rate than Γτ): the identity is not vacuous.
#[test]
fn the_identity_sees_a_wrong_adaptation_rate() {
    let bounds = Bounds::new(0.5, 0.4).unwrap();
    let truth = third::Params {
        a: 0.4,
        c: 1.5,
        b: -0.8,
    };
    let plant = third::Plant::new(truth);
    let law = third::Unified::new(
        Gains::new([1.0, 2.0, 1.5]).unwrap(),
        bounds,
        truth,
        Adaptation::new([2.0, 0.7]).unwrap(),
    );
    // The V of a Γ that is not the law's.
    let e = identity_error(
        &plant,
        &law,
        bounds,
        [-0.8, 0.4],
        [2.2, 0.7],
        [0.1, 0.3, -0.2],
        [0.0, 0.0],
        [0.2, 0.1, 0.0],
        0.0,
    );
    assert!(e > 1e-4, "{e:e}");
}

#[test]
fn u_is_control_u_and_estimates_are_checked() {
    let law = third::Unified::new(
        Gains::new([1.0, 2.0, 1.5]).unwrap(),
        Bounds::new(0.5, 0.4).unwrap(),
        third::Params {
            a: 0.0,
            c: 1.5,
            b: 0.0,
        },
        Adaptation::new([2.0, 0.7]).unwrap(),
    );
    let (x, r) = ([0.1, 0.3, -0.2], Reference::new(0.0, [0.2, 0.1, 0.0]));
    let out = law.control(&x, &[0.3, -0.1], &r).unwrap();
    assert_eq!(
        out.u.to_bits(),
        law.u(&x, &[0.3, -0.1], &r).unwrap().to_bits()
    );
    assert_eq!(law.adaptation().as_array(), &[2.0, 0.7]);
    let e = law.control(&x, &[0.3, f64::NAN], &r).unwrap_err();
    assert!(
        matches!(e, ControlError::NonFiniteEstimate { index: 2, .. }),
        "{e:?}"
    );
    let e = law.u(&x, &[f64::INFINITY, 0.0], &r).unwrap_err();
    assert!(
        matches!(e, ControlError::NonFiniteEstimate { index: 1, .. }),
        "{e:?}"
    );
}

fn settings(t_end: f64) -> Settings {
    Settings::new(t_end, 0.01)
        .unwrap()
        .dormand_prince(1e-10, 1e-12)
        .unwrap()
}

/// Example 1 under an unmodelled constant load d = 5 on ẋ2, tracking the
/// paper's reference under |y| ≤ 0.56: the non-adaptive law keeps an error,
/// the adaptive one drives z1 to 0 and d̂ to d; the constraint holds in both.
#[test]
fn an_unknown_load_on_example_1_is_learned() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let ky = 0.56;
    let bounds = yd.bounds_for(ky).unwrap();
    let gains = Gains::new([2.0, 2.0]).unwrap();
    let truth = 5.0;
    let fixed = ex1_fixed::Unified::new(gains, bounds, ex1_fixed::Params { d: 0.0 });
    let plant = ex1_fixed::Plant::new(ex1_fixed::Params { d: truth });
    let run = simulate(&plant, &fixed, &yd, [0.1, 0.0], &settings(40.0)).unwrap();
    let offset = common::constrained_tail(&run, &bounds, ky, 30.0);

    let law = ex1_d::Unified::new(
        gains,
        bounds,
        ex1_d::Params { d: 0.0 },
        Adaptation::new([20.0]).unwrap(),
    );
    let plant = ex1_d::Plant::new(ex1_d::Params { d: truth });
    let run = simulate_adaptive(&plant, &law, &yd, [0.1, 0.0], [0.0], &settings(40.0)).unwrap();
    let adaptive = common::constrained_tail(run.trajectory(), &bounds, ky, 30.0);
    let d_hat = run.theta_hat().last().unwrap()[0];
    println!(
        "example 1, load d = 5: max |z1| over t in [30, 40] s: non-adaptive {offset:e}, adaptive {adaptive:e}; d_hat(40) = {d_hat}"
    );
    assert!(
        offset > 1e-3,
        "the non-adaptive law shows no offset: {offset:e}"
    );
    assert!(adaptive < 1e-3 * offset, "{adaptive:e} vs {offset:e}");
    assert!((d_hat - truth).abs() < 1e-2, "d_hat = {d_hat}");
    assert_v_decreases(&run, [truth], [20.0]);
}

/// The same load learned as firmware learns it: at 1 kHz, |u| ≤ 20 (the
/// law asks for more at the start), θ̂ stepped once a sample by the law's
/// `Adaptation::step`, with noise on the measurement; and the estimate's
/// box holds on the rig.
#[test]
fn an_unknown_load_is_learned_on_a_sampled_saturated_rig() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let ky = 0.56;
    let bounds = yd.bounds_for(ky).unwrap();
    let gains = Gains::new([2.0, 2.0]).unwrap();
    let truth = 5.0;
    let plant = ex1_d::Plant::new(ex1_d::Params { d: truth });
    let model = ex1_d::Params { d: 0.0 };
    let s = Settings::new(40.0, 0.01).unwrap();
    let rig = Rig::new().zoh(1e-3, 0.0).unwrap().saturation(20.0).unwrap();
    let law = ex1_d::Unified::new(gains, bounds, model, Adaptation::new([20.0]).unwrap());
    let run = simulate_adaptive_on(&plant, &law, &yd, [0.1, 0.0], [0.0], &s, &rig).unwrap();
    let tail = common::constrained_tail(run.trajectory(), &bounds, ky, 30.0);
    let d_hat = run.theta_hat().last().unwrap()[0];
    let peak = run
        .trajectory()
        .out()
        .iter()
        .map(|o| o.u.abs())
        .fold(0.0, f64::max);
    println!("on the rig: d_hat(40) = {d_hat}, max |z1| over [30, 40] s {tail:e}, peak |u| {peak}");
    assert!((d_hat - truth).abs() < 0.01 * truth, "d_hat = {d_hat}");
    assert_eq!(peak, 20.0, "saturated at the start");
    // The estimate steps once a sample: constant within each hold.
    let (t, th) = (run.trajectory().t(), run.theta_hat());
    for k in 1..run.len() {
        let same_hold = (t[k] / 1e-3).floor() == (t[k - 1] / 1e-3).floor();
        assert!(!same_hold || th[k] == th[k - 1], "t = {}", t[k]);
    }
    // With noise on the measurement the estimate still lands within 1 %.
    let noisy = Rig::new()
        .zoh(1e-3, 0.0)
        .unwrap()
        .saturation(20.0)
        .unwrap()
        .noise([1e-4, 1e-3], 3)
        .unwrap();
    let run = simulate_adaptive_on(&plant, &law, &yd, [0.1, 0.0], [0.0], &s, &noisy).unwrap();
    let d_hat = run.theta_hat().last().unwrap()[0];
    assert!(
        (d_hat - truth).abs() < 0.01 * truth,
        "noisy: d_hat = {d_hat}"
    );
    // A box below the truth: the estimate stops at its face, as firmware's.
    let boxed = ex1_d::Unified::new(
        gains,
        bounds,
        model,
        Adaptation::new([20.0])
            .unwrap()
            .with_box([0.0], [3.0], 0.1)
            .unwrap(),
    );
    let run = simulate_adaptive_on(
        &plant,
        &boxed,
        &yd,
        [0.1, 0.0],
        [0.0],
        &Settings::new(10.0, 0.01).unwrap(),
        &rig,
    );
    let th = match &run {
        Ok(run) => run.theta_hat().to_vec(),
        Err(f) => f.trajectory.theta_hat().to_vec(),
    };
    assert!(th.iter().all(|t| t[0] <= 3.0), "the box");
    // It is pressed into the layer (2.9, 3] below the face, where the
    // projection slows it to 0.
    let top = th.iter().map(|t| t[0]).fold(f64::NEG_INFINITY, f64::max);
    assert!(top > 2.9, "the estimate stays at {top}, below the layer");
}

/// Example 2 with the coefficient a of f1 unknown (true a = 1, the law's
/// model a = 0.3 for the non-adaptive law, θ̂(0) = 0.3), on the paper's
/// reference and bounds (ky = 1, Y_lb = 0.79, Y_ub = 0.39), from the
/// paper's x1(0) = −0.65. (From x1(0) = −0.15, z1(0) = 0.55 next to kb =
/// 0.61, V(0) ≈ 1.8e3 and the transient is so stiff that Dormand–Prince's
/// step collapses at t ≈ 0.39 s, while V still decreases.)
#[test]
fn an_unknown_coefficient_of_example_2_is_learned() {
    use blf_runtime::signal::cosine;
    let yd = constant(-0.2) + sine(0.3, 1.0, 0.0) - cosine(0.5, 1.0, 0.0);
    let bounds = Bounds::from_output(1.0, 0.79, 0.39).unwrap();
    let gains = Gains::new([1.0, 1.0, 1.0]).unwrap();
    let x0 = [-0.65, 0.0, 0.0];
    let truth = ex2_fixed::Params { a: 1.0 };
    let fixed = ex2_fixed::Unified::new(gains, bounds, ex2_fixed::Params { a: 0.3 });
    let run = simulate(
        &ex2_fixed::Plant::new(truth),
        &fixed,
        &yd,
        x0,
        &settings(60.0),
    )
    .unwrap();
    let offset = common::constrained_tail(&run, &bounds, 1.0, 50.0);

    let law = ex2_a::Unified::new(
        gains,
        bounds,
        ex2_a::Params { a: 0.3 },
        Adaptation::new([1.0]).unwrap(),
    );
    let plant = ex2_a::Plant::new(ex2_a::Params { a: 1.0 });
    let run = simulate_adaptive(&plant, &law, &yd, x0, [0.3], &settings(60.0)).unwrap();
    let adaptive = common::constrained_tail(run.trajectory(), &bounds, 1.0, 50.0);
    let a_hat = run.theta_hat().last().unwrap()[0];
    println!(
        "example 2, a = 1 (model 0.3): max |z1| over t in [50, 60] s: non-adaptive {offset:e}, adaptive {adaptive:e}; a_hat(60) = {a_hat}"
    );
    assert!(adaptive < 1e-3 * offset, "{adaptive:e} vs {offset:e}");
    assert!((a_hat - 1.0).abs() < 1e-3, "a_hat = {a_hat}");
    assert_v_decreases(&run, [1.0], [1.0]);
}

/// V = V1 + Σ zi²/2 + ½·θ̃ᵀΓ⁻¹θ̃ with the true θ never increases along the
/// sampled run (to 1e-9 relative: the integration error).
fn assert_v_decreases<const N: usize, const Q: usize>(
    run: &blf_runtime::sim::AdaptiveTrajectory<N, Q>,
    theta: [f64; Q],
    gamma: [f64; Q],
) {
    let v: Vec<f64> = run
        .trajectory()
        .out()
        .iter()
        .zip(run.theta_hat())
        .map(|(o, th)| {
            o.v + (0..Q)
                .map(|q| (theta[q] - th[q]).powi(2) / (2.0 * gamma[q]))
                .sum::<f64>()
        })
        .collect();
    for (k, w) in v.windows(2).enumerate() {
        assert!(
            w[1] <= w[0] + 1e-9 * v[0],
            "V increases at sample {k}: {} -> {}",
            w[0],
            w[1]
        );
    }
}

/// The DC-motor arm with unknown viscous friction and load torque, from
/// rest: the angle tracks 300 times closer than without adaptation and the
/// constraint |θ| ≤ 0.6 holds. The estimates stay bounded (V decreases)
/// but do not reach the true values in 60 s: after the initial transient
/// the reference excites b·x2 + load only weakly.
#[test]
fn unknown_friction_and_load_of_a_dc_arm_are_learned() {
    let (truth, model) = (arm::TRUTH, arm::MODEL);
    let yd = constant(0.2) + sine(0.25, 0.8, 0.0);
    let (ky, gains) = (arm::KY, Gains::new(arm::KAPPA).unwrap());
    let bounds = yd.bounds_for(ky).unwrap();
    let fixed = arm_fixed::Unified::new(gains, bounds, arm_fixed::MODEL);
    let run = simulate(
        &arm_fixed::Plant::new(arm_fixed::TRUTH),
        &fixed,
        &yd,
        [0.0, 0.0],
        &settings(60.0),
    )
    .unwrap();
    let offset = common::constrained_tail(&run, &bounds, ky, 50.0);

    let law = arm::Unified::new(gains, bounds, model, Adaptation::new([5.0, 5.0]).unwrap());
    let run = simulate_adaptive(
        &arm::Plant::new(truth),
        &law,
        &yd,
        [0.0, 0.0],
        [0.0, 0.0],
        &settings(60.0),
    )
    .unwrap();
    let adaptive = common::constrained_tail(run.trajectory(), &bounds, ky, 50.0);
    let [b_hat, load_hat] = *run.theta_hat().last().unwrap();
    println!(
        "DC arm, b = 0.4, load = 0.8 (model 0, 0): max |z1| over t in [50, 60] s: non-adaptive {offset:e}, adaptive {adaptive:e}; b_hat = {b_hat}, load_hat = {load_hat}"
    );
    assert!(adaptive < 1e-2 * offset, "{adaptive:e} vs {offset:e}");
    assert_v_decreases(&run, [0.4, 0.8], [5.0, 5.0]);
}

/// u, v, v_dot, the z, the α and θ̂′ in one list, in the JSON's order.
fn flat<const N: usize, const Q: usize>(o: &AdaptiveOutput<N, Q>) -> Vec<f64> {
    [o.u, o.v, o.v_dot]
        .into_iter()
        .chain(o.z)
        .chain(o.alpha)
        .chain(o.theta_hat_dot)
        .collect()
}

/// The adaptive unified law against an independent SymPy derivation of
/// the tuning functions (scripts/crosscheck_adaptive.py, evaluated at 40
/// digits; tests/data/adaptive_sympy.json) on example 1 with a load and on
/// `third`: every output to 1e-12 relative (absolute below 1).
#[test]
fn the_laws_match_an_independent_sympy_derivation() {
    let path = format!(
        "{}/tests/data/adaptive_sympy.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    let floats = |v: &serde_json::Value| -> Vec<f64> {
        v.as_array()
            .expect("array")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect()
    };
    let mut worst = 0.0f64;
    let mut compare = |got: &[f64], want: &[f64], what: &str| {
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            let e = (g - w).abs() / w.abs().max(1.0);
            assert!(e <= 1e-12, "{what}: {g:e} vs SymPy {w:e} ({e:e})");
            worst = worst.max(e);
        }
    };
    let mut checked = 0;
    for case in data["cases"].as_array().expect("cases") {
        let bounds =
            Bounds::new(case["ka"].as_f64().unwrap(), case["kb"].as_f64().unwrap()).unwrap();
        let (kappa, gamma) = (floats(&case["kappa"]), floats(&case["gamma"]));
        for p in case["points"].as_array().expect("points") {
            let (x, yd, th) = (floats(&p["x"]), floats(&p["yd"]), floats(&p["theta_hat"]));
            let want: Vec<f64> = [
                p["u"].as_f64().unwrap(),
                p["v"].as_f64().unwrap(),
                p["v_dot"].as_f64().unwrap(),
            ]
            .into_iter()
            .chain(floats(&p["z"]))
            .chain(floats(&p["alpha"]))
            .chain(floats(&p["theta_hat_dot"]))
            .collect();
            let got: Vec<f64> = match case["plant"].as_str().unwrap() {
                "ex1_load" => {
                    let law = ex1_d::Unified::new(
                        Gains::new([kappa[0], kappa[1]]).unwrap(),
                        bounds,
                        ex1_d::Params { d: f64::NAN },
                        Adaptation::new([gamma[0]]).unwrap(),
                    );
                    let o = law
                        .control(
                            &[x[0], x[1]],
                            &[th[0]],
                            &Reference::new(yd[0], [yd[1], yd[2]]),
                        )
                        .unwrap();
                    flat(&o)
                }
                "third" => {
                    let c = case["known"]["c"].as_f64().unwrap();
                    let law = third::Unified::new(
                        Gains::new([kappa[0], kappa[1], kappa[2]]).unwrap(),
                        bounds,
                        third::Params {
                            a: f64::NAN,
                            c,
                            b: f64::NAN,
                        },
                        Adaptation::new([gamma[0], gamma[1]]).unwrap(),
                    );
                    let r = Reference::new(yd[0], [yd[1], yd[2], yd[3]]);
                    let o = law
                        .control(&[x[0], x[1], x[2]], &[th[0], th[1]], &r)
                        .unwrap();
                    flat(&o)
                }
                other => panic!("unknown plant {other}"),
            };
            compare(&got, &want, case["plant"].as_str().unwrap());
            checked += 1;
        }
    }
    assert_eq!(checked, 50);
    println!("50 points against SymPy: worst relative difference {worst:e}");
}

/// Projection onto a box: the estimate never leaves it, even when the true
/// value lies outside (the load 5 against the box [0, 3]); and with the true
/// value inside the box shrunk by its layer (box [0, 10], layer 0.5 a face,
/// d = 5), V with the true θ still decreases at every sample while the
/// projection acts (d enters f2 = fₙ only, so α1 does not read θ̂).
#[test]
fn projection_keeps_the_estimate_in_its_box() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let ky = 0.56;
    let bounds = yd.bounds_for(ky).unwrap();
    let gains = Gains::new([2.0, 2.0]).unwrap();
    let plant = ex1_d::Plant::new(ex1_d::Params { d: 5.0 });
    let run_with = |adaptation: Adaptation<1>, theta0: f64| {
        let law = ex1_d::Unified::new(gains, bounds, ex1_d::Params { d: 0.0 }, adaptation);
        simulate_adaptive(&plant, &law, &yd, [0.1, 0.0], [theta0], &settings(40.0)).unwrap()
    };
    // The true load outside the box: θ̂ is held at the face.
    let boxed = Adaptation::new([20.0])
        .unwrap()
        .with_box([0.0], [3.0], 0.05)
        .unwrap();
    let run = run_with(boxed, 0.0);
    let highest = run
        .theta_hat()
        .iter()
        .map(|t| t[0])
        .fold(f64::MIN, f64::max);
    let lowest = run
        .theta_hat()
        .iter()
        .map(|t| t[0])
        .fold(f64::MAX, f64::min);
    assert!(
        (0.0..=3.0).contains(&lowest) && (0.0..=3.0).contains(&highest),
        "{lowest}..{highest}"
    );
    assert!(
        highest > 2.9,
        "the estimate never reached the face: {highest}"
    );
    let m = Metrics::of(run.trajectory(), &bounds).unwrap();
    assert!(m.inside_barrier() && m.constraint_held(ky), "{m:?}");

    // The true load inside the shrunk box, the estimate starting in the
    // upper layer and pushed through it: V never increases.
    let boxed = Adaptation::new([20.0])
        .unwrap()
        .with_box([0.0], [10.0], 0.05)
        .unwrap();
    let run = run_with(boxed, 9.9);
    assert!(run.theta_hat().iter().all(|t| (0.0..=10.0).contains(&t[0])));
    // Samples where the projection changed the law's Γτ.
    let free = ex1_d::Unified::new(
        gains,
        bounds,
        ex1_d::Params { d: 0.0 },
        Adaptation::new([20.0]).unwrap(),
    );
    let tr = run.trajectory();
    let projected = (0..tr.len())
        .filter(|&k| {
            let raw = free
                .control(&tr.x()[k], &run.theta_hat()[k], &tr.reference()[k])
                .unwrap();
            raw.theta_hat_dot != run.theta_hat_dot()[k]
        })
        .count();
    assert!(projected > 0, "the projection never acted");
    assert_v_decreases(&run, [5.0], [20.0]);
    let d_hat = run.theta_hat().last().unwrap()[0];
    assert!((d_hat - 5.0).abs() < 1e-2, "d_hat = {d_hat}");
    println!(
        "projection: box [0, 3] held theta_hat in [{lowest}, {highest}]; box [0, 10] from 9.9: projection active at {projected} samples, d_hat(40) = {d_hat}"
    );
}

blf_test_support::ex1_load!(pub mod ex1_d32: f32, laws(unified), adapt(d), scalar = f32);

/// `scalar = f32` adaptive laws: the f64 law's values to f32 rounding, the
/// f32 `Adaptation`, and the firmware step.
#[test]
fn f32_adaptive_laws_follow_the_f64_ones() {
    let law64 = ex1_d::Unified::new(
        Gains::new([1.0, 2.0]).unwrap(),
        Bounds::new(0.5, 0.4).unwrap(),
        ex1_d::Params { d: 0.0 },
        Adaptation::new([3.0]).unwrap(),
    );
    let gamma32 = Adaptation::new([3.0f32]).unwrap();
    let law32 = ex1_d32::Unified::new(
        Gains::new([1.0f32, 2.0]).unwrap(),
        Bounds::new(0.5f32, 0.4).unwrap(),
        ex1_d32::Params { d: 0.0 },
        gamma32,
    );
    let (x, th) = ([0.1, 0.3], [0.7]);
    let o64 = law64
        .control(&x, &th, &Reference::new(0.0, [0.2, 0.1]))
        .unwrap();
    let o32 = law32
        .control(
            &[0.1f32, 0.3],
            &[0.7f32],
            &Reference::new(0.0f32, [0.2, 0.1]),
        )
        .unwrap();
    for (a, b) in [
        (o64.u, o32.u),
        (o64.v_dot, o32.v_dot),
        (o64.theta_hat_dot[0], o32.theta_hat_dot[0]),
    ] {
        assert!(
            (a - f64::from(b)).abs() <= 1e-5 * a.abs().max(1.0),
            "{a} vs {b}"
        );
    }
    let next = gamma32.step([0.7f32], o32.theta_hat_dot, 1e-3).unwrap();
    assert!((next[0] - (0.7 + 1e-3 * o32.theta_hat_dot[0])).abs() < 1e-7);
}

/// The arm of docs/hardware.md on its 1 kHz, ±12 V rig (saturated at the
/// start) with a 0.3 N·m load from 2 s: the law that adapts the load
/// learns it to 1 % within 60 s and the offset the plain law keeps
/// (about −0.03 rad) is gone; both keep the constraint.
#[test]
fn the_arm_learns_its_load_on_the_sampled_saturated_rig() {
    let load = 0.3;
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let ky = 0.6;
    let bounds = yd.bounds_for(ky).unwrap();
    let gains = Gains::new([2.0, 10.0, 10.0]).unwrap();
    let x0 = [-0.25, 0.0, 0.0];
    let s = Settings::new(60.0, 1e-3).unwrap();
    let rig = Rig::new()
        .zoh(1e-3, 0.0)
        .unwrap()
        .saturation(12.0)
        .unwrap()
        .disturbance(move |t, _x| [0.0, if t >= 2.0 { -load / 0.05 } else { 0.0 }, 0.0]);
    let adaptation = Adaptation::new([0.01])
        .unwrap()
        .with_box([-1.0], [1.0], 0.1)
        .unwrap();
    let law = hardware_arm_load::Unified::new(
        gains,
        bounds,
        hardware_arm_load::Params { load: 0.0 },
        adaptation,
    );
    let run = simulate_adaptive_on(&hardware_arm::Plant, &law, &yd, x0, [0.0], &s, &rig).unwrap();
    let fixed = hardware_arm::Unified::new(gains, bounds);
    let plain = simulate_on(&hardware_arm::Plant, &fixed, &yd, x0, &s, &rig).unwrap();
    let load_hat = run.theta_hat().last().unwrap()[0];
    assert!(
        (load_hat - load).abs() < 0.01 * load,
        "load estimate {load_hat}"
    );
    let (offset, removed) = (
        mean_z1_from(&plain, 50.0).unwrap(),
        mean_z1_from(run.trajectory(), 50.0).unwrap(),
    );
    assert!(
        (-0.031..-0.028).contains(&offset),
        "plain law's offset {offset}"
    );
    assert!(removed.abs() < 1e-4, "adaptive law's offset {removed}");
    for traj in [&plain, run.trajectory()] {
        let m = Metrics::of(traj, &bounds).unwrap();
        assert!(m.constraint_held(ky) && m.inside_barrier(), "{m:?}");
        assert_eq!(m.peak_abs_u, 12.0, "saturated at the start");
    }
}

/// A sweep of an adaptive law on the rig gives, case by case and in input
/// order, what the single runs give, on one thread or two; a case that
/// cannot start keeps its place as its error.
#[test]
fn adaptive_laws_sweep_like_their_single_runs() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(0.56).unwrap();
    let plant = ex1_d::Plant::new(ex1_d::Params { d: 5.0 });
    let model = ex1_d::Params { d: 0.0 };
    let s = Settings::new(10.0, 0.01).unwrap();
    let rig = Rig::new().zoh(1e-3, 0.0).unwrap().saturation(20.0).unwrap();
    let law = |gains: &Gains<2>| {
        ex1_d::Unified::new(*gains, bounds, model, Adaptation::new([20.0]).unwrap())
    };
    // x1(0) = 0.9 puts z1 outside (−ka, kb).
    let x0 = [[0.1, 0.0], [0.9, 0.0], [0.25, 0.5]];
    let gains = [
        Gains::new([2.0, 2.0]).unwrap(),
        Gains::new([3.0, 1.0]).unwrap(),
    ];
    let cases = blf_runtime::sim::grid(&x0, &gains);
    let runs = |threads| {
        blf_runtime::sim::Sweep::new()
            .threads(threads)
            .unwrap()
            .run_adaptive(&plant, law, &bounds, &yd, [0.0], &s, &rig, &cases)
            .unwrap()
    };
    let (one, two) = (runs(1), runs(2));
    assert_eq!(one, two);
    for (case, result) in cases.iter().zip(&one) {
        let single = simulate_adaptive_on(&plant, &law(&case.gains), &yd, case.x0, [0.0], &s, &rig);
        match (single, result) {
            (Ok(run), Ok(r)) => {
                assert_eq!(r.metrics, Metrics::of(run.trajectory(), &bounds).unwrap());
                assert_eq!(r.theta_hat, *run.theta_hat().last().unwrap());
                assert!(r.metrics.inside_barrier());
            }
            (Err(f), Err(e)) => {
                assert_eq!(f.error, *e);
                // Outside from the start, or pushed out while u saturates.
                assert!(
                    matches!(
                        (case.x0[0], e),
                        (0.9, SimError::InitialState(_)) | (0.25, SimError::BarrierCrossed { .. })
                    ),
                    "{case:?}: {e}"
                );
            }
            (single, r) => panic!("{case:?}: {:?} vs {r:?}", single.map(|_| ())),
        }
    }
    assert_eq!(one.iter().filter(|r| r.is_ok()).count(), 3, "{one:?}");
}
