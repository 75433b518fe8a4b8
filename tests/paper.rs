//! The reproduction of the paper's example 1 (a) at reduced output: the
//! facts that must hold whatever the tuning.

#[allow(dead_code)]
#[path = "../examples/paper/cases.rs"]
mod cases;

use cases::{Design, ex1_bounds, ex1_case};

#[test]
fn example_1a_facts() {
    let b = ex1_bounds();
    let unified = ex1_case("ex1a", Design::Unified, [-0.14, 1.5], [1.0, 1.0], b, 0.01).unwrap();
    let tee = ex1_case("ex1a", Design::Tee2009, [-0.14, 1.5], [1.0, 1.0], b, 0.01).unwrap();
    for o in [&unified, &tee] {
        assert!(
            !o.violated(),
            "{}: constraint violated: {:?}",
            o.design.name(),
            o.metrics
        );
        let z_end = o.trajectory.z1().last().unwrap();
        assert!(
            z_end.abs() < 1e-3 * 0.34,
            "{}: z1(20) = {z_end}",
            o.design.name()
        );
    }
    // The theory's guarantees, for the unified law.
    assert!(
        unified.decay_increase <= 1e-9,
        "V·e^(k̃t) grew by {}",
        unified.decay_increase
    );
    assert!(
        unified
            .certificate()
            .unwrap()
            .holds_for(&unified.trajectory)
    );
    assert!(
        tee.certificate().is_none(),
        "Tee 2009 gives no such certificate"
    );
    // Unified settles faster than Tee 2009 in case (a), at every threshold.
    for k in 0..3 {
        let (u, t) = (unified.settle[k].unwrap(), tee.settle[k]);
        assert!(
            t.is_none_or(|t| u < t),
            "threshold {k}: unified {u} vs tee {t:?}"
        );
    }
}

/// Every sample of a switched law (Tee 2009) is the solution at its own
/// time: between two samples x moves no more than the vector field allows,
/// |Δx_i| ≤ Δt·max|ẋ_i|·(1 + 1e-6) plus the solver's tolerance. max|ẋ_i| is
/// taken at five points of the chord, and where that is not enough (a sharp
/// peak of u between samples) along a fine RK4 path of the test's own from
/// the first sample. A sample frozen at the state of a later switch breaks
/// it by orders of magnitude.
#[test]
fn switched_samples_follow_the_vector_field() {
    use blf_runtime::prelude::*;
    use blf_runtime::signal::Signal;
    use cases::{ex1, ex1c_bounds, ex2, ex2_bounds, ex2_case, yd1, yd2};

    /// Checks the run, returns how often z1 changed sign.
    fn check<const N: usize, P, C, S>(
        id: &str,
        o: &cases::Outcome<N>,
        plant: &P,
        law: &C,
        yd: &S,
    ) -> usize
    where
        P: StrictFeedback<N>,
        C: Controller<N>,
        S: Signal,
    {
        let tr = &o.trajectory;
        assert!(tr.len() > 1000, "{id}: {} samples", tr.len());
        let mut switches = 0;
        for k in 1..tr.len() {
            let (t0, t1) = (tr.t()[k - 1], tr.t()[k]);
            let (a, b) = (tr.x()[k - 1], tr.x()[k]);
            if (tr.out()[k - 1].z[0] < 0.0) != (tr.out()[k].z[0] < 0.0) {
                switches += 1;
            }
            let mut max_dx = [0.0f64; N];
            for s in [0.0, 0.25, 0.5, 0.75, 1.0] {
                let t = t0 + s * (t1 - t0);
                let x: [f64; N] = core::array::from_fn(|i| a[i] + s * (b[i] - a[i]));
                let Ok(out) = law.control(&x, &yd.at::<N>(t)) else {
                    continue;
                };
                let dx = plant.vector_field(&x, out.u);
                for i in 0..N {
                    max_dx[i] = max_dx[i].max(dx[i].abs());
                }
            }
            let allowed = |max_dx: &[f64; N], i: usize| {
                (t1 - t0) * max_dx[i] * (1.0 + 1e-6) + 1e-10 * a[i].abs().max(b[i].abs()) + 1e-12
            };
            if (0..N).any(|i| (b[i] - a[i]).abs() > allowed(&max_dx, i)) {
                // The field along the path itself (RK4, 50 substeps; a
                // switch inside costs it only h·|jump| of accuracy).
                let field = |t: f64, x: &[f64; N]| {
                    let u = law.control(x, &yd.at::<N>(t)).map(|o| o.u).unwrap_or(0.0);
                    plant.vector_field(x, u)
                };
                let h = (t1 - t0) / 50.0;
                let mut x = a;
                for j in 0..50 {
                    let t = t0 + j as f64 * h;
                    let shift = |x: &[f64; N], k: &[f64; N], c: f64| -> [f64; N] {
                        core::array::from_fn(|i| x[i] + c * h * k[i])
                    };
                    let k1 = field(t, &x);
                    let k2 = field(t + 0.5 * h, &shift(&x, &k1, 0.5));
                    let k3 = field(t + 0.5 * h, &shift(&x, &k2, 0.5));
                    let k4 = field(t + h, &shift(&x, &k3, 1.0));
                    for i in 0..N {
                        for k in [k1[i], k2[i], k3[i], k4[i]] {
                            max_dx[i] = max_dx[i].max(k.abs());
                        }
                        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    }
                }
            }
            for i in 0..N {
                let (moved, allowed) = ((b[i] - a[i]).abs(), allowed(&max_dx, i));
                assert!(
                    moved <= allowed,
                    "{id}: x{} moved {moved:e} in [{t0}, {t1}], the field allows {allowed:e}",
                    i + 1
                );
            }
        }
        switches
    }

    let dt = 1e-3;
    let b1 = ex1_bounds();
    let mut plan1 = vec![("ex1a".to_string(), [-0.14, 1.5], [1.0, 1.0], b1)];
    for x1 in [-0.2, -0.08, 0.12, 0.24] {
        plan1.push((format!("ex1b_{x1}"), [x1, 1.5], [2.0, 2.0], b1));
    }
    for x1 in [0.15, 0.2, 0.24] {
        plan1.push((format!("ex1c_{x1}"), [x1, 1.5], [2.0, 2.0], ex1c_bounds()));
    }
    for (id, x0, kappa, bounds) in plan1 {
        let o = ex1_case(&id, Design::Tee2009, x0, kappa, bounds, dt).unwrap();
        let law = ex1::Tee2009::new(Gains::new(kappa).unwrap(), bounds);
        // Example 1 under Tee switches 23 to 108 times in 20 s (the SciPy
        // check counts them); 10 leaves room for sampling.
        assert!(check(&id, &o, &ex1::Plant, &law, &yd1()) >= 10, "{id}");
    }
    for x1 in [-0.8, -0.65, -0.26, -0.15] {
        let id = format!("ex2_{x1}");
        let o = ex2_case(&id, Design::Tee2009, [x1, 0.0, 0.0], [1.0; 3], dt).unwrap();
        let law = ex2::Tee2009::new(Gains::new([1.0; 3]).unwrap(), ex2_bounds());
        // Example 2 crosses z1 = 0 in some cases only.
        check(&id, &o, &ex2::Plant, &law, &yd2());
    }
}
