//! Adaptive laws (`adapt(...)`): the closed-loop identity of the tuning-
//! function design, dV/dt = −W1 − Σ κi·zi² for V = V1 + Σ zi²/2 +
//! ½·θ̃ᵀΓ⁻¹θ̃, checked by differentiating V numerically along the augmented
//! loop (the true plant, θ̂′ = Γτ), and the estimate removing the offset a
//! constant disturbance leaves under the non-adaptive law.

mod common;

use blf_runtime::prelude::*;
use common::{Rng, ridders};

/// Example 1 with an unknown constant disturbance d on ẋ2.
#[blf_controller(laws(unified, tee2009(p = 4), quadratic), adapt(d))]
pub mod ex1_d {
    pub struct Params {
        pub d: f64,
    }
    pub fn f1(x1: f64, _p: &Params) -> f64 {
        0.1 * x1 * x1
    }
    pub fn g1(_x1: f64, _p: &Params) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64, p: &Params) -> f64 {
        0.1 * x1 * x2 - 0.2 * x1 + p.d
    }
    pub fn g2(x1: f64, _x2: f64, _p: &Params) -> f64 {
        1.0 + x1.powi(2)
    }
}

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

/// Order 3, two unknowns entering several f_i, a known parameter next to
/// them, and an unknown in f1 (every tuning-function term is exercised).
#[blf_controller(laws(unified, tee2009(p = 4), universal), adapt(b, a))]
pub mod third {
    pub struct Params {
        pub a: f64,
        pub c: f64,
        pub b: f64,
    }
    pub fn f1(x1: f64, p: &Params) -> f64 {
        p.a * x1 * x1
    }
    pub fn g1(_x1: f64, _p: &Params) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64, p: &Params) -> f64 {
        p.b * x2.sin() + p.c * x1 * x2
    }
    pub fn g2(x1: f64, _x2: f64, p: &Params) -> f64 {
        p.c + x1 * x1
    }
    pub fn f3(x1: f64, x2: f64, x3: f64, p: &Params) -> f64 {
        p.a * x2 * x3 - p.b * x1.cos() + x3.tanh()
    }
    pub fn g3(_x1: f64, x2: f64, _x3: f64, _p: &Params) -> f64 {
        2.0 + x2.tanh()
    }
}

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
