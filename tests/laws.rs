//! Relations the theory fixes between the laws generated from one plant.

mod common;

use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{Settings, simulate};
use common::ex1;

#[blf_controller(laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal))]
mod first {
    pub fn f1(x1: f64) -> f64 {
        x1.sin()
    }
    pub fn g1(x1: f64) -> f64 {
        2.0 + x1.cos()
    }
}

#[blf_controller(laws(unified(kappa_tilde = tight)))]
mod tight_only {
    pub fn f1(x1: f64) -> f64 {
        0.1 * x1 * x1
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn sblf_is_tee_p2_when_symmetric() {
    let b = Bounds::new(0.3, 0.3).unwrap();
    let g = Gains::new([1.5, 0.7]).unwrap();
    let (s, t) = (ex1::Sblf::new(g, b), ex1::Tee2009::new(g, b));
    let mut rng = common::Rng(7);
    for _ in 0..200 {
        let x = [rng.uniform(-0.25, 0.25), rng.uniform(-2.0, 2.0)];
        let r = Reference::new(
            rng.uniform(-0.02, 0.02),
            [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
        );
        let (a, c) = (s.control(&x, &r).unwrap(), t.control(&x, &r).unwrap());
        assert!(
            close(a.u, c.u, 1e-12) && close(a.v, c.v, 1e-12) && close(a.v_dot, c.v_dot, 1e-12),
            "{a:?} vs {c:?}"
        );
    }
}

#[test]
fn unified_barrier_is_2k_times_the_symmetric_one() {
    // Order 1: v = V1 only. With ka = kb = k, V1 = k·ln(k²/(k² − z²)) = 2k·(½·ln(k²/(k² − z²))).
    let k = 0.4;
    let b = Bounds::new(k, k).unwrap();
    let g = Gains::new([1.0]).unwrap();
    let (u, s) = (first::Unified::new(g, b), first::Sblf::new(g, b));
    for z in [-0.39, -0.2, -1e-3, 1e-9, 0.05, 0.3, 0.399] {
        let r = Reference::new(0.1, [0.2]);
        let (a, c) = (
            u.control(&[0.1 + z], &r).unwrap(),
            s.control(&[0.1 + z], &r).unwrap(),
        );
        assert!(
            close(a.v, 2.0 * k * c.v, 1e-12),
            "z = {z}: {} vs {}",
            a.v,
            2.0 * k * c.v
        );
    }
}

#[test]
fn tan_and_universal_tend_to_quadratic_as_the_bounds_grow() {
    let g = Gains::new([1.0, 2.0]).unwrap();
    let x = [0.3, -0.4];
    let r = Reference::new(0.1, [0.2, -0.1]);
    let mut last = [f64::INFINITY; 2];
    for k in [1e1, 1e2, 1e3, 1e4] {
        let b = Bounds::new(k, k).unwrap();
        let q = ex1::Quadratic::new(g, b).control(&x, &r).unwrap();
        let t = ex1::Tan::new(g, b).control(&x, &r).unwrap();
        let u = ex1::Universal::new(g, b).control(&x, &r).unwrap();
        let d = [(t.u - q.u).abs() / q.u.abs(), (u.u - q.u).abs() / q.u.abs()];
        assert!(
            d[0] < last[0] && d[1] < last[1],
            "k = {k}: {d:?} not below {last:?}"
        );
        last = d;
    }
    assert!(last[0] < 1e-10 && last[1] < 1e-6, "{last:?}");
}

#[test]
fn quadratic_accepts_any_z1_and_sblf_uses_the_smaller_bound() {
    let b = Bounds::new(0.46, 0.06).unwrap();
    let g = Gains::new([1.0, 1.0]).unwrap();
    let r = Reference::new(0.2, [0.3, 0.0]);
    assert!(ex1::Quadratic::new(g, b).control(&[5.0, 0.0], &r).is_ok());
    // z1 = −0.1: inside (−ka, kb) but outside (−k, k) with k = 0.06.
    assert!(ex1::Unified::new(g, b).control(&[0.1, 0.0], &r).is_ok());
    assert!(matches!(
        ex1::Sblf::new(g, b).control(&[0.1, 0.0], &r),
        Err(ControlError::OutsideBarrier { ka, kb, .. }) if ka == 0.06 && kb == 0.06
    ));
    assert_eq!(ex1::Sblf::new(g, b).k(), 0.06);
}

#[test]
fn tight_kappa_tilde_is_smaller_and_keeps_the_decay() {
    let b = Bounds::new(0.46, 0.06).unwrap();
    let g = Gains::new([1.0]).unwrap();
    let law = tight_only::Unified::new(g, b);
    assert!((law.kappa_tilde() - 0.13).abs() < 1e-15);
    assert!(
        (ex1::Unified::new(Gains::new([1.0, 1.0]).unwrap(), b).kappa_tilde() - 0.46 * 0.46 / 0.06)
            .abs()
            < 1e-12
    );
    // V̇1 ≤ −k̃·V1 with k̃ = κ1 holds for the tight κ̃1 on the whole barrier.
    for i in 1..1000 {
        let z = -0.46 + 0.52 * f64::from(i) / 1000.0;
        let out = law
            .control(&[0.2 + z], &Reference::new(0.2, [0.0]))
            .unwrap();
        assert!(
            out.v_dot <= -out.v * (1.0 - 1e-12),
            "z = {z}: {} > {}",
            out.v_dot,
            -out.v
        );
    }
    assert!(matches!(
        ex1::Unified::with_kappa_tilde(Gains::new([1.0, 1.0]).unwrap(), b, -1.0),
        Err(ParamError::NotPositive {
            name: "kappa_tilde",
            ..
        })
    ));
}

#[test]
fn constrained_laws_keep_the_barrier_and_quadratic_does_not() {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let b = yd.bounds_for(0.56).unwrap();
    let g = Gains::new([2.0, 2.0]).unwrap();
    let s = Settings::new(20.0, 0.01)
        .unwrap()
        .dormand_prince(1e-10, 1e-12)
        .unwrap();
    let inside =
        |run: &blf_runtime::Trajectory<2>, lo: f64, hi: f64| run.z1().all(|z| -lo < z && z < hi);
    for x1 in [-0.2, -0.08, 0.12, 0.24] {
        let x0 = [x1, 1.5];
        let run = simulate(&ex1::Plant, &ex1::Unified::new(g, b), &yd, x0, &s).unwrap();
        assert!(inside(&run, b.ka(), b.kb()), "unified, x1(0) = {x1}");
        let run = simulate(
            &ex1::Plant,
            &ex1::Unified::with_kappa_tilde(g, b, 0.13).unwrap(),
            &yd,
            x0,
            &s,
        )
        .unwrap();
        assert!(inside(&run, b.ka(), b.kb()), "unified tight, x1(0) = {x1}");
        let run = simulate(&ex1::Plant, &ex1::Tee2009::new(g, b), &yd, x0, &s).unwrap();
        assert!(inside(&run, b.ka(), b.kb()), "tee2009, x1(0) = {x1}");
        let run = simulate(&ex1::Plant, &ex1::Tan::new(g, b), &yd, x0, &s).unwrap();
        assert!(inside(&run, b.ka(), b.kb()), "tan, x1(0) = {x1}");
        let run = simulate(&ex1::Plant, &ex1::Universal::new(g, b), &yd, x0, &s).unwrap();
        assert!(inside(&run, b.ka(), b.kb()), "universal, x1(0) = {x1}");
    }
    // Sblf's barrier is (−0.06, 0.06): only initial states inside it.
    let run = simulate(&ex1::Plant, &ex1::Sblf::new(g, b), &yd, [0.24, 1.5], &s).unwrap();
    assert!(inside(&run, 0.06, 0.06), "sblf");
    // Plain backstepping from x1(0) = 0.24 (z1(0) = 0.04 < kb): x2(0) = 1.5 pushes
    // y over the constraint.
    let run = simulate(
        &ex1::Plant,
        &ex1::Quadratic::new(g, b),
        &yd,
        [0.24, 1.5],
        &s,
    )
    .unwrap();
    let worst = run.z1().fold(f64::NEG_INFINITY, f64::max);
    assert!(worst > b.kb(), "quadratic stayed inside: max z1 = {worst}");
    assert!(
        run.y().any(|y| y.abs() >= 0.56),
        "|y| < ky held for quadratic"
    );
}

/// The `u` fast path gives bit-identical u and the same errors as `control`,
/// non-finite inputs included; `Controller::control_input` (what the
/// simulator's right-hand side calls) is that `u`.
#[test]
fn u_fast_path_matches_control() {
    let b = Bounds::new(0.46, 0.06).unwrap();
    let g = Gains::new([1.0, 2.0]).unwrap();
    let mut rng = common::Rng(11);
    macro_rules! same {
        ($law:expr) => {{
            let law = $law;
            for i in 0..2000 {
                let mut v = [
                    rng.uniform(-0.6, 0.4),
                    rng.uniform(-3.0, 3.0),
                    0.1,
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                ];
                // Every fifth point, one or two inputs are not finite.
                if i % 5 == 0 {
                    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
                    v[i / 5 % 5] = bad[i / 25 % 3];
                    if i % 2 == 0 {
                        v[i / 7 % 5] = bad[i / 11 % 3];
                    }
                }
                let x = [v[0], v[1]];
                let r = Reference::new(v[2], [v[3], v[4]]);
                assert_eq!(
                    format!("{:?}", Controller::control_input(&law, &x, &r)),
                    format!("{:?}", law.u(&x, &r))
                );
                match (law.control(&x, &r), law.u(&x, &r)) {
                    (Ok(out), Ok(u)) => assert_eq!(out.u.to_bits(), u.to_bits()),
                    // Debug, not ==: the errors may carry a NaN.
                    (Err(a), Err(b)) => assert_eq!(format!("{a:?}"), format!("{b:?}")),
                    (a, b) => panic!("control {a:?} vs u {b:?}"),
                }
            }
        }};
    }
    same!(ex1::Unified::new(g, b));
    same!(ex1::Tee2009::new(g, b));
    same!(ex1::Sblf::new(g, b));
    same!(ex1::Quadratic::new(g, b));
    same!(ex1::Tan::new(g, b));
    same!(ex1::Universal::new(g, b));
    assert!(ex1::Unified::U_COST.total() < ex1::Unified::COST.total());
    assert_eq!(
        ex1::Unified::U_COST.call,
        0,
        "u needs no transcendental call in example 1"
    );
}

/// The certificate and the decay check encode the unified law's guarantee
/// (Vn ≤ Vn(0)e^(−k̃t), Theorem 3's bounds); every other law is refused
/// instead of being reported as violating a promise it never made (tan's
/// Vn·e^(k̃t) "grows" by millions).
#[test]
fn guarantee_checks_refuse_laws_without_that_guarantee() {
    use blf_runtime::metrics::{Certificate, GuaranteeError, decay_check};
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let (g, b) = (
        Gains::new([2.0, 2.0]).unwrap(),
        Bounds::new(0.46, 0.06).unwrap(),
    );
    let s = Settings::new(5.0, 0.01).unwrap();
    fn check<C: Controller<2>>(law: &C, yd: &impl Signal, s: &Settings) -> Option<GuaranteeError> {
        let run = simulate(&ex1::Plant, law, yd, [0.15, 0.3], s).unwrap();
        let c = Certificate::new(law, run.out()[0].v).err();
        assert_eq!(c, decay_check(law, &run).err());
        c
    }
    assert_eq!(check(&ex1::Unified::new(g, b), &yd, &s), None);
    for refused in [
        check(&ex1::Tee2009::new(g, b), &yd, &s),
        check(&ex1::Sblf::new(g, b), &yd, &s),
        check(&ex1::Quadratic::new(g, b), &yd, &s),
        check(&ex1::Tan::new(g, b), &yd, &s),
        check(&ex1::Universal::new(g, b), &yd, &s),
    ] {
        assert_eq!(refused, Some(GuaranteeError::NotOffered));
    }
}

#[blf_controller]
mod integrator {
    pub fn f1(_x1: f64) -> f64 {
        0.0
    }
    pub fn g1(_x1: f64) -> f64 {
        1.0
    }
}

/// A κ̃1 below (ka + kb)/4 (`with_kappa_tilde`) slows step 1 to
/// κ1·4κ̃1/(ka + kb); the guarantee says so, and the decay check along a
/// run holds at that rate, while at the gains' rate κ1 (what it claimed
/// before) Vn·e^(k̃t) grows: with ẋ1 = u, near z1 = 0 the loop decays at
/// 2κ1κ̃1(ka + kb)/(ka·kb) = 0.1, not 1.
#[test]
fn a_small_kappa_tilde_lowers_the_guaranteed_rate() {
    use blf_runtime::metrics::decay_check;
    let (g, b) = (Gains::new([1.0]).unwrap(), Bounds::new(0.1, 0.1).unwrap());
    let paper = integrator::Unified::new(g, b).guarantee().unwrap();
    let tight = integrator::Unified::with_kappa_tilde(g, b, 0.05).unwrap();
    assert_eq!(
        (paper.k_tilde, tight.guarantee().unwrap().k_tilde),
        (1.0, 1.0)
    );
    let law = integrator::Unified::with_kappa_tilde(g, b, 0.0025).unwrap();
    let rate = law.guarantee().unwrap().k_tilde;
    assert!((rate - 0.05).abs() < 1e-15, "{rate}");
    let run = simulate(
        &integrator::Plant,
        &law,
        &constant(0.0),
        [0.01],
        &Settings::new(20.0, 0.01).unwrap(),
    )
    .unwrap();
    let check = decay_check(&law, &run).unwrap();
    assert!(check.holds(1e-6), "{check:?}");
    let v0 = run.out()[0].v;
    let (t, v) = (run.t().last().unwrap(), run.out().last().unwrap().v);
    assert!(v * t.exp() > 100.0 * v0, "Vn(20) = {v}");
}

/// The line the README says `cargo run --example quickstart` prints.
#[test]
fn the_readme_quotes_what_the_quickstart_prints() {
    let law = ex1::Unified::new(
        Gains::new([1.0, 1.0]).unwrap(),
        Bounds::new(0.46, 0.06).unwrap(),
    );
    let out = law
        .control(&[-0.14, 1.5], &Reference::new(0.2, [0.3, 0.0]))
        .unwrap();
    let line = format!("u = {}, z = {:?}, V = {}", out.u, out.z, out.v);
    let readme = include_str!("../README.md");
    assert!(readme.contains(&format!("`{line}`")), "{line}");
}
