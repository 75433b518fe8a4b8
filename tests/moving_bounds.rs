//! Bounds that move (`time_varying_bounds`): T₁ against a 120-digit
//! reference, the closed-loop identity with the bounds moving along their
//! own derivatives, the checks of the moving bounds, and the agreement with
//! constant bounds when they stand still.

mod common;

use blf_runtime::Trajectory;
use blf_runtime::prelude::*;
use common::{Rng, load};

/// ẋ = u: α₁ = u = y_d′ − κ₁κ̃₁r₁ − T₁, so with y_d′ = 0 and a negligible κ₁
/// the law returns −T₁.
#[blf_controller(time_varying_bounds)]
mod integrator {
    pub fn f1(_x1: f64) -> f64 {
        0.0
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
}

blf_test_support::ex1!(
    /// Example 1 with moving bounds.
    mod ex1_moving: f64,
    time_varying_bounds
);

blf_test_support::ex1!(
    /// Example 1 with constant bounds and κ̃₁ = (ka + kb)/4.
    mod ex1_tight: f64,
    laws(unified(kappa_tilde = tight))
);

blf_test_support::ex2!(
    /// Example 2 with moving bounds on z1 and a barrier on z3.
    mod ex2_moving: f64,
    time_varying_bounds,
    barrier(z3)
);

#[test]
fn the_moving_term_matches_the_reference_from_1e_12_to_0_99_of_the_bound() {
    // scripts/moving_bounds_reference.py: T = (∂V/∂ka·ka′ + ∂V/∂kb·kb′)/r at
    // 120 digits, z/ka and z/kb from ±1e-12 to ±0.99, and z = 0.
    let data = load("moving_bounds_tq.json");
    let points = data["points"].as_array().unwrap();
    let law = integrator::Unified::new(Gains::new([1e-300]).unwrap());
    let mut worst = 0.0f64;
    for p in points {
        let [a, b, da, db, z, t] = ["a", "b", "da", "db", "z", "T"].map(|k| p[k].as_f64().unwrap());
        let r = Reference::new(0.0, [0.0]).with_bounds([a, da], [b, db]);
        let out = law.control(&[z], &r).unwrap();
        // u = −κ₁κ̃₁r₁ − T₁, and κ₁κ̃₁r₁ is below 1e-290.
        let got = -out.u;
        // Relative to T itself, also where ka = kb and ka′ = −kb′ make the
        // ka′ and kb′ terms cancel to O(z²) (the points of (1, 1, 1e-3, −1e-3)).
        let err = if t == 0.0 {
            got.abs()
        } else {
            ((got - t) / t).abs()
        };
        assert!(
            err < 1e-12,
            "a = {a}, b = {b}, ka′ = {da}, kb′ = {db}, z = {z:e}: T = {got:e}, reference {t:e} ({err:e})"
        );
        worst = worst.max(err);
    }
    println!(
        "T₁: worst relative error {worst:e} over {} points",
        points.len()
    );
}

/// x advances along the plant, y_d⁽ᵐ⁾ along y_d⁽ᵐ⁺¹⁾, ka⁽ᵐ⁾ and kb⁽ᵐ⁾ along
/// their next derivatives: V̇ by Ridders against `v_dot`.
fn identity_error<const N: usize, const M: usize>(
    plant: &impl StrictFeedback<N>,
    law: &impl Controller<N>,
    x: [f64; N],
    yd: [f64; M],
    (ka, kb): Moving<M>,
) -> f64 {
    let at = |s: f64| {
        let moved = |v: &[f64; M]| -> [f64; M] {
            std::array::from_fn(|m| if m + 1 < M { v[m] + s * v[m + 1] } else { v[m] })
        };
        let (y, a, b) = (moved(&yd), moved(&ka), moved(&kb));
        Reference::new(y[0], std::array::from_fn(|i| y[i + 1])).with_bounds(a, b)
    };
    let out = law.control(&x, &at(0.0)).unwrap();
    let dx = plant.vector_field(&x, out.u);
    let v = |s: f64| {
        let xs: [f64; N] = std::array::from_fn(|i| x[i] + s * dx[i]);
        law.control(&xs, &at(s)).map_or(f64::NAN, |o| o.v)
    };
    // The first step small enough for Ridders to trust itself (a larger
    // one can leave a moving barrier).
    let h0 = 1e-3 / dx.iter().fold(1.0f64, |m, d| m.max(d.abs()));
    common::ridders_shrinking(v, h0, out.v_dot, out.v_dot.abs()).0
}

/// Both bounds with their derivatives, `[ka, ka′, …]` and `[kb, kb′, …]`.
type Moving<const M: usize> = ([f64; M], [f64; M]);

/// Random bounds in (0.1, 0.6) with derivatives in [−2, 2], y_d and its
/// derivatives in [−1, 1], z1 inside 0.9 of the bounds, the other states
/// in [−1, 1]: (x, y_d…, (ka…, kb…)).
fn point<const N: usize, const M: usize>(rng: &mut Rng) -> ([f64; N], [f64; M], Moving<M>) {
    let bound = |rng: &mut Rng| -> [f64; M] {
        std::array::from_fn(|m| {
            if m == 0 {
                rng.uniform(0.1, 0.6)
            } else {
                rng.uniform(-2.0, 2.0)
            }
        })
    };
    let (ka, kb) = (bound(rng), bound(rng));
    let yd: [f64; M] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
    let z1 = rng.uniform(-0.9 * ka[0], 0.9 * kb[0]);
    let x = std::array::from_fn(|i| {
        if i == 0 {
            yd[0] + z1
        } else {
            rng.uniform(-1.0, 1.0)
        }
    });
    (x, yd, (ka, kb))
}

#[test]
fn the_closed_loop_identity_holds_with_moving_bounds() {
    let mut rng = Rng(0x7B);
    let gains = Gains::new([1.0, 2.0]).unwrap();
    let law = ex1_moving::Unified::new(gains);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        let (x, yd, bounds) = point::<2, 3>(&mut rng);
        let e = identity_error(&ex1_moving::Plant, &law, x, yd, bounds);
        assert!(
            e < 1e-7,
            "identity off by {e:e} at x = {x:?}, yd = {yd:?}, bounds = {bounds:?}"
        );
        worst = worst.max(e);
    }
    // Order 3, with a barrier on z3 as well, (−40, 50): most random points
    // are inside it.
    let gains = Gains::new([1.0, 2.0, 1.5]).unwrap();
    let law = ex2_moving::Unified::new(gains, Bounds::new(40.0, 50.0).unwrap());
    let mut checked = 0;
    for _ in 0..200 {
        let (x, yd, bounds) = point::<3, 4>(&mut rng);
        if law
            .control(
                &x,
                &Reference::new(yd[0], [yd[1], yd[2], yd[3]]).with_bounds(bounds.0, bounds.1),
            )
            .is_err()
        {
            continue;
        }
        let e = identity_error(&ex2_moving::Plant, &law, x, yd, bounds);
        assert!(e < 1e-7, "order 3: identity off by {e:e} at x = {x:?}");
        worst = worst.max(e);
        checked += 1;
    }
    assert!(checked > 150, "{checked}");
    println!("worst relative error of the identity with moving bounds: {worst:e}");
}

#[test]
fn bounds_that_stand_still_give_the_constant_law() {
    let gains = Gains::new([1.0, 1.0]).unwrap();
    let moving = ex1_moving::Unified::new(gains);
    let fixed = ex1_tight::Unified::new(gains, Bounds::new(0.46, 0.06).unwrap());
    let mut rng = Rng(5);
    for _ in 0..100 {
        let z1 = rng.uniform(-0.4, 0.05);
        let x = [0.2 + z1, rng.uniform(-1.0, 1.0)];
        let d = [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
        let r = Reference::new(0.2, d);
        let a = moving
            .control(&x, &r.with_bounds([0.46, 0.0, 0.0], [0.06, 0.0, 0.0]))
            .unwrap();
        let b = fixed.control(&x, &r).unwrap();
        for (p, q) in [(a.u, b.u), (a.v, b.v), (a.v_dot, b.v_dot)] {
            assert!((p - q).abs() <= 1e-13 * q.abs().max(1.0), "{p} vs {q}");
        }
    }
}

#[test]
fn moving_bounds_are_checked() {
    let law = ex1_moving::Unified::new(Gains::new([1.0, 1.0]).unwrap());
    let x = [0.1, 0.0];
    let r = Reference::new(0.0, [0.0, 0.0]);
    assert_eq!(law.control(&x, &r), Err(ControlError::NoMovingBounds));
    assert_eq!(law.u(&x, &r), Err(ControlError::NoMovingBounds));
    let bad = [
        ([0.0, 0.0, 0.0], [0.5, 0.0, 0.0], "ka", 0),
        ([0.5, 0.0, 0.0], [-0.1, 0.0, 0.0], "kb", 0),
        ([0.5, f64::NAN, 0.0], [0.5, 0.0, 0.0], "ka", 1),
        ([0.5, 0.0, 0.0], [0.5, 0.0, f64::INFINITY], "kb", 2),
        ([f64::INFINITY, 0.0, 0.0], [0.5, 0.0, 0.0], "ka", 0),
    ];
    for (ka, kb, name, m) in bad {
        let e = law.control(&x, &r.with_bounds(ka, kb)).unwrap_err();
        assert!(
            matches!(e, ControlError::InvalidMovingBound { bound, order, .. } if bound == name && order == m),
            "{e:?}"
        );
        // (NaN ≠ NaN: compared by their text.)
        let u = law.u(&x, &r.with_bounds(ka, kb)).unwrap_err();
        assert_eq!(format!("{u:?}"), format!("{e:?}"));
        assert!(e.to_string().contains(name), "{e}");
    }
    // z1 = 0.1 outside kb = 0.05: the moving barrier holds.
    let e = law.control(&x, &r.with_bounds([0.5, 0.0, 0.0], [0.05, 0.0, 0.0]));
    assert!(
        matches!(e, Err(ControlError::OutsideBarrier { kb, .. }) if kb == 0.05),
        "{e:?}"
    );
    // No fixed bounds to hold, no certificate to give.
    assert!(law.guarantee().is_none());
}

/// A funnel around y_d = 0.2 + 0.3 sin t: half-width 0.05 + 0.45 e^(−t/0.6).
fn funnel() -> impl blf_runtime::signal::Signal + Sync {
    use blf_runtime::signal::{Signal, constant, envelope, from_fn, sine};
    let width = |t: f64, k: usize| {
        let e = 0.45 * (-1.0f64 / 0.6).powi(k as i32) * (-t / 0.6).exp();
        if k == 0 { 0.05 + e } else { e }
    };
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let lower = from_fn(move |t, k| yd.derivative(t, k) - width(t, k));
    let upper = from_fn(move |t, k| yd.derivative(t, k) + width(t, k));
    envelope(yd, lower, upper)
}

blf_test_support::ex1_load!(
    /// Example 1 with an unknown load d, adaptive, in moving bounds.
    mod ex1_load_moving: f64,
    adapt(d),
    time_varying_bounds
);

#[test]
fn every_simulator_drives_a_law_with_moving_bounds() {
    use blf_runtime::metrics::{Metrics, barrier_margins};
    use blf_runtime::sim::{Rig, Settings, grid, simulate, simulate_adaptive, simulate_on, sweep};
    let yd = funnel();
    let gains = Gains::new([1.0, 1.0]).unwrap();
    let law = ex1_moving::Unified::new(gains);
    let settings = Settings::new(6.0, 1e-2).unwrap();
    // z1(0) = −0.4: inside the funnel's ±0.5 at t = 0.
    let x0 = [-0.2, 0.0];
    let inside = |run: &Trajectory<2>| {
        let m = barrier_margins(run, &[]).unwrap();
        assert_eq!(m.len(), 1, "z1 against the moving bounds");
        assert!(m[0].inside(), "{m:?}");
        // The funnel is ±0.053 at t = 3 s, and z1 inside it after.
        let late: Vec<f64> = run
            .t()
            .iter()
            .zip(run.z1())
            .filter(|(t, _)| **t >= 3.0)
            .map(|(_, z)| z)
            .collect();
        assert!(late.len() > 100 && late.iter().all(|z| z.abs() < 0.053));
        m[0]
    };
    let continuous = simulate(&ex1_moving::Plant, &law, &yd, x0, &settings).unwrap();
    let c = inside(&continuous);
    // Metrics::of reads the moving bounds of each sample: the bounds
    // passed are not used for z1's margins.
    let m = Metrics::of(&continuous, &Bounds::new(1e3, 1e3).unwrap()).unwrap();
    assert_eq!((m.min_margin_lower, m.min_margin_upper), (c.lower, c.upper));
    let rig = Rig::new().zoh(1e-3, 0.0).unwrap();
    inside(&simulate_on(&ex1_moving::Plant, &law, &yd, x0, &settings, &rig).unwrap());
    let cases = grid(&[x0, [0.1, 0.0]], &[gains, Gains::new([2.0, 1.0]).unwrap()]);
    let bounds = Bounds::new(1.0, 1.0).unwrap();
    let metrics = sweep(
        &ex1_moving::Plant,
        |g: &Gains<2>| ex1_moving::Unified::new(*g),
        &bounds,
        &yd,
        &settings,
        &rig,
        &cases,
    )
    .unwrap();
    assert_eq!(metrics.len(), 4);
    assert!(
        metrics
            .iter()
            .all(|m| m.as_ref().is_ok_and(|m| m.inside_barrier())),
        "{metrics:?}"
    );
    // The adaptive law learns d = 0.5 while z1 stays in the funnel.
    let truth = ex1_load_moving::Params { d: 0.5 };
    let adaptive = ex1_load_moving::Unified::new(gains, truth, Adaptation::new([5.0]).unwrap());
    let settings = Settings::new(20.0, 1e-2).unwrap();
    let run = simulate_adaptive(
        &ex1_load_moving::Plant::new(truth),
        &adaptive,
        &yd,
        x0,
        [0.0],
        &settings,
    )
    .unwrap();
    inside(run.trajectory());
    let d_hat = run.theta_hat().last().unwrap()[0];
    assert!((d_hat - 0.5).abs() < 0.05, "d̂ = {d_hat}");
}

/// `barriers()` gives z1's moving bounds from the reference (none without
/// them) and a barrier step's constant ones.
#[test]
fn barriers_of_a_moving_law_come_with_the_reference() {
    let law = ex2_moving::Unified::new(
        Gains::new([1.0; 3]).unwrap(),
        Bounds::new(2.0, 3.0).unwrap(),
    );
    let r = Reference::new(0.0, [0.0; 3]);
    assert_eq!(law.barriers(&r), [None, None, Some((2.0, 3.0))]);
    let r = r.with_bounds([0.4, 0.1, 0.0, 0.0], [0.5, -0.1, 0.0, 0.0]);
    assert_eq!(law.barriers(&r), [Some((0.4, 0.5)), None, Some((2.0, 3.0))]);
}
