//! Barriers on the errors z2..zn (`barrier(...)`): the generated laws
//! against reference vectors derived independently with SymPy at 50 digits
//! (`scripts/barrier_vectors.py`, stored in tests/data/), the closed-loop
//! identity, the checks of each barrier and the guarantee.

mod common;

use blf_runtime::prelude::*;
use common::{floats, load};
use serde_json::Value;

blf_test_support::ex1!(
    /// Example 1 with a barrier on z2.
    mod p2: f64,
    laws(unified, sblf, universal),
    barrier(z2)
);

/// A third-order plant `$name` with the attribute `$attr`.
macro_rules! p3 {
    ($name:ident, $($attr:tt)*) => {
        #[blf_controller($($attr)*)]
        mod $name {
            pub fn f1(x1: f64) -> f64 {
                x1 / 2.0
            }
            pub fn g1(x1: f64) -> f64 {
                1.0 + x1 * x1 / 10.0
            }
            pub fn f2(x1: f64, x2: f64) -> f64 {
                x1.sin() * x2 / 2.0
            }
            pub fn g2(x1: f64, _x2: f64) -> f64 {
                2.0 + x1.cos()
            }
            pub fn f3(x1: f64, x2: f64, x3: f64) -> f64 {
                x1 * x2 * x3 / 5.0 - x3
            }
            pub fn g3(_x1: f64, x2: f64, _x3: f64) -> f64 {
                1.0 + x2 * x2 / 4.0
            }
        }
    };
}

// Barriers on z2 and z3; on z3 only, with κ̃ᵢ = (aᵢ + bᵢ)/4.
p3!(p3, laws(unified, universal), barrier(z2, z3));
p3!(p3_z3, laws(unified(kappa_tilde = tight)), barrier(z3));

/// The gains and the bounds of each barrier step of a vector file.
fn design<const N: usize, const K: usize>(data: &Value) -> (Gains<N>, [Bounds; K]) {
    let gains = Gains::new(floats(&data["kappa"])).unwrap();
    let b = data["bounds"].as_array().expect("bounds");
    assert_eq!(b.len(), K);
    let bounds = std::array::from_fn(|j| {
        let [ka, kb] = floats(&b[j]);
        Bounds::new(ka, kb).unwrap()
    });
    (gains, bounds)
}

/// 1e-12 relative to `scale` (at least 1 and |want|).
fn close(what: &str, point: usize, got: f64, want: f64, scale: f64) {
    let tol = 1e-12 * want.abs().max(scale).max(1.0);
    assert!(
        (got - want).abs() <= tol,
        "point {point}: {what} = {got:e}, reference {want:e} (diff {:e})",
        (got - want).abs()
    );
}

/// Every point of `file` against a law's `control` and `u`: z, α, u, V
/// and V̇, and `u` bit for bit `control`'s. All 50 points are checked,
/// z1 = 0 and z_i ~ 1e-9 of their bounds among them (z and α to 1e-12 of
/// the terms z_i = x_i − α_(i−1) subtracts, V and V̇ relative to
/// themselves).
fn check<const N: usize>(
    file: &str,
    control: impl Fn(&[f64; N], &Reference<N>) -> Result<Output<N>, ControlError>,
    u: impl Fn(&[f64; N], &Reference<N>) -> Result<f64, ControlError>,
) {
    let data = load(file);
    let points = data["points"].as_array().expect("points");
    assert_eq!(points.len(), 50);
    for (k, p) in points.iter().enumerate() {
        let x: [f64; N] = floats(&p["x"]);
        let yd = p["yd"].as_array().expect("yd");
        let derivs: [f64; N] = std::array::from_fn(|i| yd[i + 1].as_f64().expect("number"));
        let r = Reference::new(yd[0].as_f64().expect("number"), derivs);
        let out = control(&x, &r).unwrap_or_else(|e| panic!("{file}, point {k}: {e}"));
        let (z, alpha): ([f64; N], [f64; N]) = (floats(&p["z"]), floats(&p["alpha"]));
        for i in 0..N {
            // z_i = x_i − α_(i−1): relative to the terms it is the difference of.
            let scale = if i == 0 {
                x[0].abs()
            } else {
                alpha[i - 1].abs()
            };
            close(&format!("z{}", i + 1), k, out.z[i], z[i], scale);
            close(&format!("alpha{}", i + 1), k, out.alpha[i], alpha[i], 0.0);
        }
        close("u", k, out.u, p["u"].as_f64().unwrap(), 0.0);
        // V and V̇ relative to themselves, also at z_i ~ 1e-9 (V ~ 1e-18):
        // they inherit z_i's relative error, which the cancellation in
        // x_i − α_(i−1) makes 1e-7 there (and 1e-12 at |α| ~ 1e3), twice
        // over (V ~ z²), and nothing more.
        let z_rel = (0..N)
            .map(|i| ((out.z[i] - z[i]) / z[i]).abs())
            .filter(|e| e.is_finite())
            .fold(0.0, f64::max);
        let (v, v_dot) = (p["v"].as_f64().unwrap(), p["v_dot"].as_f64().unwrap());
        for (what, got, want) in [("v", out.v, v), ("v_dot", out.v_dot, v_dot)] {
            let tol = want.abs() * (2e-12 + 4.0 * z_rel);
            assert!(
                (got - want).abs() <= tol,
                "point {k}: {what} = {got:e}, reference {want:e} (z to {z_rel:e})"
            );
        }
        let fast = u(&x, &r).unwrap();
        assert_eq!(fast.to_bits(), out.u.to_bits(), "{file}, point {k}: u");
    }
}

/// The law `$law` built from `$file`'s gains and bounds, checked on its points.
macro_rules! vectors {
    ($file:literal, $law:ty, $n:literal, $k:literal) => {{
        let (gains, bounds) = design::<$n, $k>(&load($file));
        let law = <$law>::new(gains, bounds);
        check::<$n>($file, |x, r| law.control(x, r), |x, r| law.u(x, r));
    }};
}

#[test]
fn laws_agree_with_the_sympy_vectors() {
    vectors!("barrier_p2_z2_unified.json", p2::Unified, 2, 2);
    vectors!("barrier_p2_z2_sblf.json", p2::Sblf, 2, 2);
    vectors!("barrier_p2_z2_universal.json", p2::Universal, 2, 2);
    vectors!("barrier_p3_z2z3_unified.json", p3::Unified, 3, 3);
    vectors!("barrier_p3_z2z3_universal.json", p3::Universal, 3, 3);
    vectors!("barrier_p3_z3_tight.json", p3_z3::Unified, 3, 2);
}

/// V̇ₙ by Ridders' extrapolation along the closed loop against `v_dot`
/// (error and Ridders' estimate, relative to the largest of |V̇ₙ| and the
/// terms it sums): as `common::identity_error`, with the first step shrunk
/// until the estimate is small, since a step that z1's margin allows can
/// still cross the barrier of a z_i near it.
fn identity_error<const N: usize>(
    plant: &impl StrictFeedback<N>,
    law: &impl Controller<N>,
    x: [f64; N],
    yd: [f64; N],
    yd0: f64,
) -> (f64, f64) {
    let out = law.control(&x, &Reference::new(yd0, yd)).unwrap();
    let dx = plant.vector_field(&x, out.u);
    let v_at = common::v_along_flow(law, (x, dx), (yd0, yd), 1.0);
    // Relative to the terms V̇ sums (∂V/∂x_j·ẋ_j, and the reference's),
    // which cancel to a small V̇ near a barrier: each by a central
    // difference along that coordinate alone.
    let terms: f64 = (0..N)
        .map(|k| {
            let dk: [f64; N] = std::array::from_fn(|i| if i == k { dx[i] } else { 0.0 });
            let moved = common::v_along_flow(law, (x, dk), (yd0, yd), 0.0);
            let h = 1e-7 / dx[k].abs().max(1e-300);
            ((moved(h) - moved(-h)) / (2.0 * h)).abs()
        })
        .filter(|t| t.is_finite())
        .sum();
    let reference = {
        let v = common::v_along_flow(law, (x, [0.0; N]), (yd0, yd), 1.0);
        ((v(1e-7) - v(-1e-7)) / 2e-7).abs()
    };
    let scale = out.v_dot.abs().max(terms + reference);
    let speed = dx.iter().fold(1.0f64, |m, d| m.max(d.abs()));
    common::ridders_shrinking(&v_at, 1e-3 / speed, out.v_dot, scale)
}

/// The closed-loop identity V̇ₙ = −Σ Wᵢ (Ridders along the plant) at the
/// points of each vector file, near the barriers among them; not at those
/// with zᵢ ~ 1e-9 or z1 = 0, where V̇ (below 1e-12) is under what the
/// differences resolve (the vector test checks V̇ there).
macro_rules! identity {
    ($file:literal, $module:ident :: $law:ident, $n:literal, $k:literal) => {{
        let data = load($file);
        let (gains, bounds) = design::<$n, $k>(&data);
        let law = $module::$law::new(gains, bounds);
        let mut worst = 0.0f64;
        for p in data["points"].as_array().unwrap() {
            let x: [f64; $n] = floats(&p["x"]);
            let yd = p["yd"].as_array().unwrap();
            let derivs: [f64; $n] = std::array::from_fn(|i| yd[i + 1].as_f64().unwrap());
            let yd0 = yd[0].as_f64().unwrap();
            let out = law.control(&x, &Reference::new(yd0, derivs)).unwrap();
            if out.v_dot.abs() < 1e-12 {
                // z ≈ 0 everywhere: V̇ is below what differences resolve.
                continue;
            }
            let (e, est) = identity_error(&$module::Plant, &law, x, derivs, yd0);
            assert!(
                e < 1e-7,
                "{}: identity off by {e:e} (estimate {est:e}) at x = {x:?}",
                $file
            );
            worst = worst.max(e);
        }
        worst
    }};
}

#[test]
fn the_closed_loop_identity_holds_with_barriers_on_the_errors() {
    let worst = [
        identity!("barrier_p2_z2_unified.json", p2::Unified, 2, 2),
        identity!("barrier_p2_z2_sblf.json", p2::Sblf, 2, 2),
        identity!("barrier_p2_z2_universal.json", p2::Universal, 2, 2),
        identity!("barrier_p3_z2z3_unified.json", p3::Unified, 3, 3),
        identity!("barrier_p3_z2z3_universal.json", p3::Universal, 3, 3),
        identity!("barrier_p3_z3_tight.json", p3_z3::Unified, 3, 2),
    ];
    println!("worst relative error of the identity per case: {worst:?}");
}

fn p2_law() -> p2::Unified {
    let gains = Gains::new([1.0, 1.0]).unwrap();
    p2::Unified::new(
        gains,
        [
            Bounds::new(0.46, 0.06).unwrap(),
            Bounds::new(2.0, 1.5).unwrap(),
        ],
    )
}

#[test]
fn each_barrier_is_checked_with_its_own_error() {
    let law = p2_law();
    let r = Reference::new(0.0, [0.0, 0.0]);
    // α1 at x1 = 0.01, then x2 past b2 = 1.5 above it, and past a2 = 2 below.
    let alpha1 = law.control(&[0.01, 0.0], &r).unwrap().alpha[0];
    for (x2, z2) in [(alpha1 + 1.6, 1.6), (alpha1 - 2.1, -2.1)] {
        let e = law.control(&[0.01, x2], &r).unwrap_err();
        match e {
            ControlError::OutsideStepBarrier { step, z, ka, kb } => {
                assert_eq!((step, ka, kb), (2, 2.0, 1.5));
                assert!((z - z2).abs() < 1e-12, "{z}");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(law.u(&[0.01, x2], &r), Err(e));
        assert!(e.to_string().contains("z2"), "{e}");
    }
    // Exactly on the barrier is outside too (r2 would be infinite).
    let on = law.control(&[0.01, alpha1 + 1.5], &r);
    assert!(
        matches!(on, Err(ControlError::OutsideStepBarrier { step: 2, .. })),
        "{on:?}"
    );
    // z1 is checked first, with the output's error.
    assert!(matches!(
        law.control(&[0.1, 100.0], &r),
        Err(ControlError::OutsideBarrier { .. })
    ));
    assert!(matches!(
        law.control(&[0.01, f64::NAN], &r),
        Err(ControlError::NonFiniteState { index: 2, .. })
    ));
    // Inside both barriers the law is defined, and V̇ < 0.
    let out = law.control(&[0.01, alpha1 + 1.4], &r).unwrap();
    assert!(out.v_dot < 0.0 && out.v > 0.0);
}

#[test]
fn the_guarantee_counts_each_barrier_step_at_its_rate() {
    let b = [
        Bounds::new(0.4, 0.3).unwrap(),
        Bounds::new(1.2, 0.8).unwrap(),
        Bounds::new(3.0, 2.5).unwrap(),
    ];
    let gains = Gains::new([1.5, 0.5, 2.5]).unwrap();
    // Every step a barrier: min(κ1, κ2, κ3), not min(κ1, 2κ2, 2κ3).
    let all = p3::Unified::new(gains, b).guarantee().unwrap();
    assert_eq!((all.k_tilde, all.ka, all.kb), (0.5, 0.4, 0.3));
    // Steps 1 and 3: z2 is quadratic, 2κ2 = 1.
    let z3 = p3_z3::Unified::new(gains, [b[0], b[2]])
        .guarantee()
        .unwrap();
    assert_eq!(z3.k_tilde, 1.0);
    // κ̃3 at a fifth of (a3 + b3)/4 slows step 3 to κ3/5.
    let slow = p3_z3::Unified::with_kappa_tilde(gains, [b[0], b[2]], [0.175, 5.5 / 20.0]).unwrap();
    assert_eq!(slow.kappa_tilde(), [0.175, 0.275]);
    assert!((slow.guarantee().unwrap().k_tilde - 0.5).abs() < 1e-15);
    assert!(p3_z3::Unified::with_kappa_tilde(gains, [b[0], b[2]], [0.175, -1.0]).is_err());
    // The tight form: κ̃ᵢ = (aᵢ + bᵢ)/4 on each barrier step.
    assert_eq!(
        p3_z3::Unified::new(gains, [b[0], b[2]]).kappa_tilde(),
        [0.175, 1.375]
    );
}

#[test]
fn a_run_keeps_every_error_inside_its_barrier() {
    use blf_runtime::signal::{Signal, constant, sine};
    use blf_runtime::sim::{Settings, simulate};
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let gains = Gains::new([1.0, 1.0]).unwrap();
    let (b1, b2) = (yd.bounds_for(0.56).unwrap(), Bounds::new(0.4, 0.3).unwrap());
    let law = p2::Unified::new(gains, [b1, b2]);
    let s = Settings::new(10.0, 0.01).unwrap();
    // z2(0) = 1.5 − α1(0) is inside (−0.4, 0.3) only for x2(0) near α1(0).
    // α1 is the same as without the barrier on z2 (which `control` checks).
    let alpha1 = common::ex1::Unified::new(gains, b1)
        .control(&[-0.14, 0.0], &yd.at::<2>(0.0))
        .unwrap()
        .alpha[0];
    let run = simulate(&p2::Plant, &law, &yd, [-0.14, alpha1 + 0.25], &s).unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for out in run.out() {
        lo = lo.min(out.z[1]);
        hi = hi.max(out.z[1]);
        assert!(-b1.ka() < out.z[0] && out.z[0] < b1.kb());
    }
    assert!(-0.4 < lo && hi < 0.3, "z2 in [{lo}, {hi}]");
    // It starts near the upper bound and is driven away from it.
    assert!(hi >= 0.25 && run.out().last().unwrap().z[1].abs() < 0.01);
}

/// ẍ = u with a barrier on z2, κ negligible: u = α2 = −g1·r1·q2 − κ2κ̃2r2 +
/// α̇1 ≈ −r1·q2, which gives q2 from the law.
#[blf_controller(barrier(z2))]
mod double_integrator {
    pub fn f1(_x1: f64) -> f64 {
        0.0
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
    pub fn f2(_x1: f64, _x2: f64) -> f64 {
        0.0
    }
    pub fn g2(_x1: f64, _x2: f64) -> f64 {
        1.0
    }
}

#[test]
fn q_matches_the_reference_from_1e_12_to_0_99_of_the_bound() {
    // scripts/moving_bounds_reference.py: q = (a + z)(b − z)/(a + b) at 120
    // digits, z/a and z/b from ±1e-12 to ±0.99 (its T is the moving term's).
    let data = load("moving_bounds_tq.json");
    let gains = Gains::new([1e-300, 1e-300]).unwrap();
    let z1_bounds = Bounds::new(1.0, 1.0).unwrap();
    let (z1, r1) = (0.25, 2.0 * 0.25 / (1.25 * 0.75));
    let mut worst = 0.0f64;
    for p in data["points"].as_array().unwrap() {
        let [a, b, z, q] = ["a", "b", "z", "q"].map(|k| p[k].as_f64().unwrap());
        let law = double_integrator::Unified::new(gains, [z1_bounds, Bounds::new(a, b).unwrap()]);
        // α1 ≈ −5e-301 is below half an ulp of x2 = z: z2 = z exactly (but
        // at z = 0, where q(5e-301) = q(0)).
        let out = law
            .control(&[z1, z], &Reference::new(0.0, [0.0, 0.0]))
            .unwrap();
        assert!(out.z[1] == z || z == 0.0, "z2 = {:e}", out.z[1]);
        let got = -out.u / r1;
        let err = ((got - q) / q).abs();
        assert!(
            err < 1e-12,
            "a = {a}, b = {b}, z = {z:e}: q = {got:e}, reference {q:e} ({err:e})"
        );
        worst = worst.max(err);
    }
    println!("q2: worst relative error {worst:e}");
}
