//! Shared helpers of the integration tests: a deterministic generator and
//! the closed-loop identity check.

#![allow(dead_code)]

use blf_runtime::prelude::*;

blf_test_support::ex1!(
    /// The paper's example 1 with every law (shared by the test crates).
    pub mod ex1: f64,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal)
);

pub use blf_test_support::{Rng, ridders};

/// A JSON file of tests/data/.
pub fn load(name: &str) -> serde_json::Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A JSON array of N numbers.
pub fn floats<const N: usize>(v: &serde_json::Value) -> [f64; N] {
    let a = v.as_array().expect("array");
    assert_eq!(a.len(), N);
    std::array::from_fn(|i| a[i].as_f64().expect("number"))
}

/// V along the closed loop from (x, y_d, y_d′..): x advancing along `dx`,
/// y_d^(m) along `rate`·y_d^(m+1) (1 for the flow, 0 to hold the
/// reference; y_d^(N) does not enter Vn); NaN where the law fails.
pub fn v_along_flow<const N: usize>(
    law: &impl Controller<N>,
    (x, dx): ([f64; N], [f64; N]),
    (yd0, yd): (f64, [f64; N]),
    rate: f64,
) -> impl Fn(f64) -> f64 {
    move |s: f64| {
        let xs: [f64; N] = std::array::from_fn(|i| x[i] + s * dx[i]);
        let ys: [f64; N] = std::array::from_fn(|i| {
            if i + 1 < N {
                yd[i] + rate * s * yd[i + 1]
            } else {
                yd[i]
            }
        });
        law.control(&xs, &Reference::new(yd0 + rate * s * yd[0], ys))
            .map_or(f64::NAN, |o| o.v)
    }
}

/// Ridders' derivative of `v` at 0 against `want`, from a first step `h0`
/// shrunk fourfold (at most 13 times) until Ridders' own estimate is below
/// 1e-10 of `scale`: (|derivative − want|, estimate), both relative to
/// `scale`, of the try with the smallest estimate. A step a barrier's
/// margin allows can still be too large where V curves hard.
pub fn ridders_shrinking(v: impl Fn(f64) -> f64, h0: f64, want: f64, scale: f64) -> (f64, f64) {
    let mut h = h0;
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..14 {
        let (fd, estimate) = ridders(&v, h);
        let e = ((fd - want).abs() / scale, estimate / scale);
        // A zero estimate is a tableau of equal differences (a step so
        // small that V does not change in its last digits), not a
        // converged one.
        if e.1.is_finite() && e.1 > 0.0 && e.1 < best.1 {
            best = e;
        }
        if best.1 < 1e-10 {
            break;
        }
        h /= 4.0;
    }
    best
}

/// Checks V̇n = `v_dot` at one point, independently of the emitter:
/// differentiates the generated `v` numerically along the closed loop
/// (x advancing along F(x, u), y_d^(m) along y_d^(m+1)) by Ridders'
/// extrapolation. Returns the relative error.
///
/// The first step moves z1 by at most a tenth of its distance to the
/// barrier (so every evaluation is admissible) and Ridders' tableau then
/// extrapolates the step to 0. On these plants that reaches 1e-12..1e-8
/// relative (the worst where u ~ 1e6 forces a small step); the returned
/// error also includes Ridders' own estimate. A wrong derivative anywhere
/// in the law changes V̇n at order 1, and a 1e-4 change of u shows as
/// 1e-4 (see `identity_detects_a_perturbed_law`).
///
/// Returns (relative error, Ridders' relative error estimate).
pub fn identity_error<const N: usize>(
    plant: &impl StrictFeedback<N>,
    law: &impl Controller<N>,
    bounds: Bounds,
    x: [f64; N],
    yd: [f64; N],
    yd0: f64,
) -> (f64, f64) {
    let r = Reference::new(yd0, yd);
    let out = law.control(&x, &r).expect("admissible point");
    let dx = plant.vector_field(&x, out.u);
    let z1 = x[0] - yd0;
    let margin = (z1 + bounds.ka()).min(bounds.kb() - z1);
    // z1 must stay admissible; below that a larger first step has less
    // rounding error, and Ridders removes the truncation error. Where a
    // state moves so far that the law fails (cosh overflowing in g_i), the
    // evaluation is NaN and the step shrinks tenfold.
    let z1_speed = (dx[0] - yd[0]).abs().max(1e-300);
    // Switched laws (Tee 2009, tan) change branch at z1 = 0: stay on one side.
    let margin = margin.min(z1.abs());
    let mut h = (0.1 * margin / z1_speed).min(1e-3);
    let v_at = v_along_flow(law, (x, dx), (yd0, yd), 1.0);
    let (mut fd, mut estimate) = ridders(&v_at, h);
    for _ in 0..12 {
        if fd.is_finite() && estimate.is_finite() {
            break;
        }
        h /= 10.0;
        (fd, estimate) = ridders(&v_at, h);
    }
    let scale = out.v_dot.abs().max(1e-300);
    ((fd - out.v_dot).abs() / scale, estimate / scale)
}

/// Runs the identity at `points` random admissible points; returns the
/// worst relative error.
///
/// The tolerance is 1e-7 relative: the worst seen on these plants is about
/// 1e-8 (where u reaches 1e9 and v 1e14), a wrong law is off at order 1.
pub fn check_identity<const N: usize>(
    plant: &impl StrictFeedback<N>,
    law: &impl Controller<N>,
    bounds: Bounds,
    seed: u64,
    points: usize,
) -> f64 {
    let mut rng = Rng(seed);
    let mut worst = 0.0f64;
    for _ in 0..points {
        let (x, yd0, yd) = admissible_point(&mut rng, bounds);
        let (e, est) = identity_error(plant, law, bounds, x, yd, yd0);
        assert!(
            e < 1e-7,
            "closed-loop identity fails at x = {x:?}, yd = {yd0}, {yd:?}: relative error {e:e}, estimate {est:e}"
        );
        worst = worst.max(e);
    }
    worst
}

/// A random state and reference with z1 inside 0.6·(−ka, kb), the other
/// states and y_d's derivatives in [−1, 1], y_d in [−0.1, 0.1]:
/// (x, y_d, y_d′..y_d^(N)).
pub fn admissible_point<const N: usize>(
    rng: &mut Rng,
    bounds: Bounds,
) -> ([f64; N], f64, [f64; N]) {
    let yd0 = rng.uniform(-0.1, 0.1);
    let z1 = rng.uniform(-0.6 * bounds.ka(), 0.6 * bounds.kb());
    let x: [f64; N] = std::array::from_fn(|i| {
        if i == 0 {
            yd0 + z1
        } else {
            rng.uniform(-1.0, 1.0)
        }
    });
    let yd: [f64; N] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
    (x, yd0, yd)
}

/// Asserts that `traj` stayed inside the barrier and kept |y| ≤ `ky`, and
/// returns the largest |z1| over its samples at t ≥ `from`.
pub fn constrained_tail<const N: usize>(
    traj: &blf_runtime::Trajectory<N>,
    bounds: &Bounds,
    ky: f64,
    from: f64,
) -> f64 {
    let m = blf_runtime::metrics::Metrics::of(traj, bounds).expect("samples");
    assert!(m.inside_barrier() && m.constraint_held(ky), "{m:?}");
    blf_runtime::metrics::max_abs_z1_from(traj, from).expect("samples after `from`")
}
