//! The generated unified laws against the reference vectors (computed
//! independently with a CAS at 60 digits; stored in tests/data/).

mod common;

use blf_runtime::prelude::*;
use common::{ex1, floats, load};
use serde_json::Value;

blf_test_support::ex2!(mod ex2: f64, laws(unified, tee2009(p = 4)));

/// Example 1 with its coefficients as run-time parameters (a = 0.1, c = 0.2).
#[blf_controller(laws(unified, tee2009(p = 2)))]
mod ex1_params {
    pub struct Params {
        pub a: f64,
        pub c: f64,
    }
    pub fn f1(x1: f64, p: &Params) -> f64 {
        p.a * x1 * x1
    }
    pub fn g1(_x1: f64, _p: &Params) -> f64 {
        1.0
    }
    pub fn f2(x1: f64, x2: f64, p: &Params) -> f64 {
        p.a * x1 * x2 - p.c * x1
    }
    pub fn g2(x1: f64, _x2: f64, _: &Params) -> f64 {
        1.0 + x1.powi(2)
    }
}

const EX1_PARAMS: ex1_params::Params = ex1_params::Params { a: 0.1, c: 0.2 };

/// 1e-12 relative, or 1e-12 absolute for values below 1 in magnitude.
fn close(what: &str, point: usize, got: f64, want: f64) {
    let tol = 1e-12 * want.abs().max(1.0);
    assert!(
        (got - want).abs() <= tol,
        "point {point}: {what} = {got:e}, reference {want:e} (diff {:e})",
        (got - want).abs()
    );
}

/// Checks every point of `file`; with `skip_below`, points with |z1| under
/// it are skipped (Tee with p = n: u jumps at z1 = 0). Returns the count checked.
fn check<const N: usize>(file: &str, law: &dyn Controller<N>, skip_below: f64) -> usize {
    let data = load(file);
    let points = data["points"].as_array().expect("points");
    assert_eq!(points.len(), 50);
    let mut checked = 0;
    for (k, p) in points.iter().enumerate() {
        let z_ref: [f64; N] = floats(&p["z"]);
        if z_ref[0].abs() < skip_below {
            continue;
        }
        checked += 1;
        let x: [f64; N] = floats(&p["x"]);
        let yd = p["yd"].as_array().expect("yd");
        let derivs: [f64; N] = std::array::from_fn(|i| yd[i + 1].as_f64().expect("number"));
        let r = Reference::new(yd[0].as_f64().expect("number"), derivs);
        let out = law
            .control(&x, &r)
            .unwrap_or_else(|e| panic!("point {k}: {e}"));
        let z: [f64; N] = floats(&p["z"]);
        let alpha: [f64; N] = floats(&p["alpha"]);
        for i in 0..N {
            close(&format!("z{}", i + 1), k, out.z[i], z[i]);
            close(&format!("alpha{}", i + 1), k, out.alpha[i], alpha[i]);
        }
        close("u", k, out.u, p["u"].as_f64().expect("u"));
        assert_eq!(out.u, out.alpha[N - 1]);
        close("V", k, out.v, p["V"].as_f64().expect("V"));
        close("Vdot", k, out.v_dot, p["Vdot"].as_f64().expect("Vdot"));
        if let Some(q) = p["q"].as_f64() {
            assert_eq!(q == 1.0, out.z[0] > 0.0, "point {k}: switch q");
        }
    }
    checked
}

#[test]
fn example_1_unified_matches_reference_vectors() {
    let data = load("ex1_unified.json");
    let kappa: [f64; 2] = floats(&data["design"]["kappa"]);
    let sys = &data["system"];
    let bounds = Bounds::new(
        sys["ka_float"].as_f64().unwrap(),
        sys["kb_float"].as_f64().unwrap(),
    )
    .unwrap();
    let law = ex1::Unified::new(Gains::new(kappa).unwrap(), bounds);
    assert_eq!(law.kappa_tilde(), data["design"]["kt1"].as_f64().unwrap());
    assert_eq!(data["design"]["type"], "unified");
    assert_eq!(check("ex1_unified.json", &law, 0.0), 50);
}

/// The same vectors through the law of a plant whose coefficients are
/// run-time parameters; and at every point the const version's numbers to
/// 1e-15 (the products associate differently: `a·x1·x1` with a a field,
/// `0.1·x1²` with a literal).
#[test]
fn example_1_with_parameters_matches_reference_vectors() {
    let data = load("ex1_unified.json");
    let gains = Gains::new(floats(&data["design"]["kappa"])).unwrap();
    let bounds = bounds_of(&data);
    let law = ex1_params::Unified::new(gains, bounds, EX1_PARAMS);
    assert_eq!(check("ex1_unified.json", &law, 0.0), 50);
    let tee_data = load("ex1_tee_p2.json");
    let tee_gains = Gains::new(floats(&tee_data["design"]["kappa"])).unwrap();
    let tee = ex1_params::Tee2009::new(tee_gains, bounds_of(&tee_data), EX1_PARAMS);
    assert!(check("ex1_tee_p2.json", &tee, 1e-6) >= 45);
    let consts = ex1::Unified::new(gains, bounds);
    let mut worst = 0.0f64;
    for p in data["points"].as_array().expect("points") {
        let x: [f64; 2] = floats(&p["x"]);
        let yd = p["yd"].as_array().expect("yd");
        let r = Reference::new(
            yd[0].as_f64().unwrap(),
            [yd[1].as_f64().unwrap(), yd[2].as_f64().unwrap()],
        );
        let (a, b) = (
            law.control(&x, &r).unwrap(),
            consts.control(&x, &r).unwrap(),
        );
        for (u, v) in [
            (a.u, b.u),
            (a.v, b.v),
            (a.v_dot, b.v_dot),
            (a.alpha[0], b.alpha[0]),
        ] {
            worst = worst.max((u - v).abs() / v.abs().max(1.0));
        }
    }
    println!("example 1, parameters vs consts: worst relative difference {worst:e}");
    assert!(worst <= 1e-15, "parameters vs consts: {worst:e}");
}

#[test]
fn example_2_unified_matches_reference_vectors() {
    let data = load("ex2_unified.json");
    let kappa: [f64; 3] = floats(&data["design"]["kappa"]);
    let sys = &data["system"];
    let bounds = Bounds::from_output(
        sys["ky"].as_f64().unwrap(),
        sys["Y_lb"].as_f64().unwrap(),
        sys["Y_ub"].as_f64().unwrap(),
    )
    .unwrap();
    let law = ex2::Unified::new(Gains::new(kappa).unwrap(), bounds);
    assert!((law.kappa_tilde() - data["design"]["kt1"].as_f64().unwrap()).abs() < 1e-14);
    assert_eq!(data["design"]["type"], "unified");
    assert_eq!(check("ex2_unified.json", &law, 0.0), 50);
}

fn bounds_of(data: &Value) -> Bounds {
    let sys = &data["system"];
    Bounds::new(
        sys["ka_float"].as_f64().unwrap(),
        sys["kb_float"].as_f64().unwrap(),
    )
    .unwrap()
}

#[test]
fn example_1_tee2009_p2_matches_reference_vectors() {
    let data = load("ex1_tee_p2.json");
    assert_eq!(
        (
            data["design"]["type"].as_str(),
            data["design"]["p"].as_u64()
        ),
        (Some("tee2009"), Some(2))
    );
    let kappa: [f64; 2] = floats(&data["design"]["kappa"]);
    let law = ex1::Tee2009::new(Gains::new(kappa).unwrap(), bounds_of(&data));
    // p = n: u jumps at z1 = 0, so points with |z1| < 1e-6 are skipped.
    let checked = check("ex1_tee_p2.json", &law, 1e-6);
    assert!(checked >= 45, "only {checked} points checked");
}

#[test]
fn example_2_tee2009_p4_matches_reference_vectors() {
    let data = load("ex2_tee_p4.json");
    assert_eq!(
        (
            data["design"]["type"].as_str(),
            data["design"]["p"].as_u64()
        ),
        (Some("tee2009"), Some(4))
    );
    let kappa: [f64; 3] = floats(&data["design"]["kappa"]);
    let law = ex2::Tee2009::new(Gains::new(kappa).unwrap(), bounds_of(&data));
    assert_eq!(check("ex2_tee_p4.json", &law, 0.0), 50);
}

#[test]
fn generated_constants_and_plant() {
    assert_eq!(ex1::ORDER, 2);
    assert_eq!(ex2::ORDER, 3);
    assert!(ex1::COST.total() > 0 && ex2::COST.total() > ex1::COST.total());
    let p = ex1::Plant;
    assert_eq!(p.f(&[0.5, 2.0]), [ex1::f1(0.5), ex1::f2(0.5, 2.0)]);
    assert_eq!(p.g(&[0.5, 2.0]), [1.0, 1.25]);
    let dx = p.vector_field(&[0.5, 2.0], 3.0);
    assert_eq!(dx, [0.025 + 2.0, ex1::f2(0.5, 2.0) + 1.25 * 3.0]);
    let dx = ex2::Plant.vector_field(&[0.5, 2.0, -1.0], 3.0);
    assert_eq!(dx, [0.125 + 2.0, -1.0, 3.0]);
}
