//! Plant parameters at run time (`pub struct Params`): the laws of a plant
//! whose coefficients are fields compute what the same plant with `const`s
//! computes, satisfy the closed-loop identity, follow `set_params`, report
//! a non-finite parameter, and simulate against a plant with other values.

mod common;

use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{Settings, simulate};
use common::{Rng, check_identity};

blf_test_support::arm!(mod arm: f64, laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal));
blf_test_support::arm_params!(mod arm_params: f64, laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal));

// The pendulum of the issue: J·θ̈ = −mgl·sin θ − b·θ̇ + u.
blf_test_support::pendulum!(pub mod pendulum: f64, laws(unified, tee2009(p = 4)));

/// Parameters in f1, in a `powf` exponent, in g2 and f3, next to a const;
/// g1 and g3 take none.
#[blf_controller(laws(unified, tee2009(p = 4), sblf, quadratic, tan, universal))]
pub mod spread {
    const K: f64 = 0.25;
    #[derive(Debug)]
    pub struct Params {
        pub a: f64,
        pub e: f64,
        pub c: f64,
    }
    pub fn f1(x1: f64, p: &Params) -> f64 {
        p.a * x1.powi(3) - x1.tanh()
    }
    pub fn g1(x1: f64) -> f64 {
        (1.0 + x1 * x1).sqrt()
    }
    pub fn f2(x1: f64, x2: f64, q: &Params) -> f64 {
        x1 * x2.atan() + (1.0 + x2 * x2).powf(q.e)
    }
    pub fn g2(x1: f64, _x2: f64, p: &Params) -> f64 {
        p.c + x1.cosh()
    }
    pub fn f3(x1: f64, x2: f64, x3: f64, p: &Params) -> f64 {
        let s = x2.sin();
        p.a * s * s + x3 / (2.0 + x1.cos()) - K * x3
    }
    pub fn g3(_x1: f64, _x2: f64, x3: f64) -> f64 {
        1.5 + x3.tanh()
    }
}

const SPREAD: spread::Params = spread::Params {
    a: 0.5,
    e: 1.5,
    c: 0.5,
};

/// Bit for bit: a field is a leaf of the expression graph as a const is,
/// so both laws are the same arithmetic.
fn same<const N: usize>(a: &Output<N>, b: &Output<N>) -> bool {
    let close = |x: f64, y: f64| x.to_bits() == y.to_bits();
    close(a.u, b.u)
        && close(a.v, b.v)
        && close(a.v_dot, b.v_dot)
        && (0..N).all(|i| close(a.z[i], b.z[i]) && close(a.alpha[i], b.alpha[i]))
}

/// Every law of the arm with `Params` against the arm with consts, at
/// points inside and outside the barrier and where g2 falls below the
/// floor: the same outputs, bit for bit, and the same errors.
#[test]
fn parameters_compute_what_consts_compute() {
    let gains = Gains::new([1.5, 2.5]).unwrap();
    let bounds = Bounds::new(0.4, 0.3).unwrap();
    let p = arm_params::NOMINAL;
    // Each law of the arm with consts, and the same law with `Params`.
    macro_rules! pairs {
        ($($law:ident),*) => {
            [$((
                Box::new(arm::$law::new(gains, bounds)) as Box<dyn Controller<2>>,
                Box::new(arm_params::$law::new(gains, bounds, p)) as Box<dyn Controller<2>>,
            )),*]
        };
    }
    let laws = pairs!(Unified, Tee2009, Sblf, Quadratic, Tan, Universal);
    let mut rng = Rng(12);
    let (mut ok, mut errors) = (0, 0);
    for (with_consts, with_params) in laws {
        for _ in 0..2000 {
            let x = [rng.uniform(-1.2, 0.6), rng.uniform(-3.0, 3.0)];
            let r = Reference::new(rng.uniform(-0.2, 0.2), [rng.uniform(-1.0, 1.0); 2]);
            match (with_consts.control(&x, &r), with_params.control(&x, &r)) {
                (Ok(a), Ok(b)) => {
                    assert!(same(&a, &b), "at {x:?}: {a:?} vs {b:?}");
                    ok += 1;
                }
                (Err(a), Err(b)) => {
                    assert_eq!(a, b, "at {x:?}");
                    errors += 1;
                }
                (a, b) => panic!("at {x:?}: {a:?} vs {b:?}"),
            }
        }
    }
    assert!(
        ok > 3000 && errors > 1000,
        "{ok} evaluated, {errors} refused"
    );
    assert_eq!(arm::COST, arm_params::COST);
}

#[test]
fn u_is_control_u_with_parameters() {
    let law = pendulum::Unified::new(
        Gains::new([2.0, 3.0]).unwrap(),
        Bounds::new(0.5, 0.4).unwrap(),
        pendulum::NOMINAL,
    );
    let mut rng = Rng(3);
    for _ in 0..1000 {
        let x = [rng.uniform(-0.6, 0.6), rng.uniform(-2.0, 2.0)];
        let r = Reference::new(0.1, [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)]);
        match (law.control(&x, &r), law.u(&x, &r)) {
            (Ok(out), Ok(u)) => assert_eq!(out.u.to_bits(), u.to_bits()),
            (Err(a), Err(b)) => assert_eq!(a, b),
            (a, b) => panic!("{a:?} vs {b:?}"),
        }
    }
}

#[test]
fn closed_loop_identity_holds_with_parameters() {
    let bounds = Bounds::new(0.5, 0.4).unwrap();
    let gains = Gains::new([1.0, 2.0, 1.5]).unwrap();
    let plant = spread::Plant::new(SPREAD);
    // One identity run a law, each with its own seed.
    macro_rules! worst {
        ($($law:ident $seed:literal),*) => {
            [$(check_identity(&plant, &spread::$law::new(gains, bounds, SPREAD), bounds, $seed, 30)),*]
        };
    }
    let worst = worst!(Unified 1, Tee2009 2, Sblf 3, Quadratic 4, Tan 5, Universal 6);
    assert!(worst.iter().all(|&e| e < 1e-7), "{worst:?}");
    // With the plant's parameters changed and the law's not, the identity
    // (which assumes the plant the law was designed for) breaks at order 1.
    let other = spread::Plant::new(spread::Params { a: 0.8, ..SPREAD });
    let law = spread::Unified::new(gains, bounds, SPREAD);
    let x = [0.1, 0.3, -0.2];
    let (e, _) = common::identity_error(&other, &law, bounds, x, [0.2, 0.1, 0.0], 0.0);
    assert!(
        e > 1e-3,
        "a mismatched plant still satisfies the identity: {e:e}"
    );
}

#[test]
fn set_params_redesigns_the_law() {
    let (gains, bounds) = (
        Gains::new([1.0, 2.0, 1.5]).unwrap(),
        Bounds::new(0.5, 0.4).unwrap(),
    );
    let other = spread::Params { c: 2.0, ..SPREAD };
    let mut law = spread::Unified::new(gains, bounds, SPREAD);
    let x = [0.1, 0.3, -0.2];
    let r = Reference::new(0.0, [0.2, 0.1, 0.0]);
    let before = law.control(&x, &r).unwrap();
    law.set_params(other);
    assert_eq!(law.params().c, 2.0);
    let after = law.control(&x, &r).unwrap();
    assert_eq!(
        after,
        spread::Unified::new(gains, bounds, other)
            .control(&x, &r)
            .unwrap()
    );
    assert!(
        (after.u - before.u).abs() > 1e-3,
        "{} vs {}",
        after.u,
        before.u
    );
    // with_kappa_tilde takes the parameters too.
    let tight = spread::Unified::with_kappa_tilde(gains, bounds, other, 0.3).unwrap();
    assert_eq!(tight.params().c, 2.0);
    assert_eq!(tight.kappa_tilde(), 0.3);
}

#[test]
fn a_non_finite_parameter_is_a_typed_error() {
    let law = |j: f64| {
        pendulum::Unified::new(
            Gains::new([2.0, 3.0]).unwrap(),
            Bounds::new(0.5, 0.4).unwrap(),
            pendulum::Params {
                mgl: 2.0,
                j,
                b: 0.1,
            },
        )
    };
    let (x, r) = ([0.1, 0.0], Reference::new(0.0, [0.0, 0.0]));
    for j in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = law(j).control(&x, &r).unwrap_err();
        assert!(
            matches!(e, ControlError::NonFiniteParameter { name: "j", value } if value.to_bits() == j.to_bits()),
            "{e:?}"
        );
        let from_u = law(j).u(&x, &r).unwrap_err();
        assert!(
            matches!(from_u, ControlError::NonFiniteParameter { name: "j", value } if value.to_bits() == j.to_bits()),
            "{from_u:?}"
        );
        assert_eq!(
            e.to_string(),
            format!("plant parameter j is not finite ({j})")
        );
    }
    // A parameter is checked before the state.
    let e = law(f64::NAN).control(&[f64::NAN, 0.0], &r).unwrap_err();
    assert!(
        matches!(e, ControlError::NonFiniteParameter { .. }),
        "{e:?}"
    );
}

#[test]
fn the_plant_carries_its_own_parameters() {
    let p = pendulum::NOMINAL;
    let mut plant = pendulum::Plant::new(p);
    let x = [0.3, -1.0];
    assert_eq!(
        plant.f(&x),
        [pendulum::f1(0.3, &p), pendulum::f2(0.3, -1.0, &p)]
    );
    assert_eq!(plant.g(&x), [1.0, 2.0]);
    plant.set_params(pendulum::Params { j: 2.0, ..p });
    assert_eq!(plant.params().j, 2.0);
    assert_eq!(plant.g(&x), [1.0, 0.5]);
}

/// The law designed with nominal values, the plant with others (+30 %
/// inertia, 3× friction): the output stays inside the constraint, and the
/// tracking error is larger than with the true values but stays small.
#[test]
fn a_law_simulates_against_a_mismatched_plant() {
    let (nominal, actual) = (pendulum::NOMINAL, pendulum::MISMATCHED);
    let yd = constant(0.3) + sine(0.2, 1.0, 0.0);
    let bounds = yd.bounds_for(0.6).unwrap();
    let law = pendulum::Unified::new(Gains::new([2.0, 4.0]).unwrap(), bounds, nominal);
    let s = Settings::new(15.0, 0.01)
        .unwrap()
        .dormand_prince(1e-10, 1e-12)
        .unwrap();
    // The largest |z1| over the last 5 s.
    let tail = |plant: &pendulum::Plant| {
        let run = simulate(plant, &law, &yd, [0.0, 0.0], &s).unwrap();
        common::constrained_tail(&run, &bounds, 0.6, 10.0)
    };
    let exact = tail(&pendulum::Plant::new(nominal));
    let mismatched = tail(&pendulum::Plant::new(actual));
    println!("largest |z1| over t in [10, 15]: exact model {exact:e}, mismatched {mismatched:e}");
    assert!(exact < 1e-6, "exact model: |z1| up to {exact:e}");
    assert!(
        mismatched > 10.0 * exact && mismatched < 0.05,
        "mismatched model: |z1| up to {mismatched:e} (exact {exact:e})"
    );
}

#[test]
fn set_params_recomputes_the_constant_part() {
    // The pendulum's law reads mgl/J, b/J and g2 = 1/J, which `new`
    // computes once (SETUP_COST: one division, 1/J, and its products);
    // `set_params` must compute them again.
    let (gains, bounds) = (
        Gains::new([2.0, 3.0]).unwrap(),
        Bounds::new(0.5, 0.4).unwrap(),
    );
    let (p1, p2) = (
        pendulum::NOMINAL,
        pendulum::Params {
            mgl: 3.0,
            j: 0.8,
            b: 0.4,
        },
    );
    const { assert!(pendulum::Unified::SETUP_COST.div == 1) };
    let mut law = pendulum::Unified::new(gains, bounds, p1);
    let (x, r) = ([0.1, -0.3], Reference::new(0.05, [0.2, 0.1]));
    let before = law.control(&x, &r).unwrap();
    law.set_params(p2);
    let fresh = pendulum::Unified::new(gains, bounds, p2);
    assert_eq!(law.control(&x, &r).unwrap(), fresh.control(&x, &r).unwrap());
    assert_eq!(
        law.u(&x, &r).unwrap().to_bits(),
        fresh.u(&x, &r).unwrap().to_bits()
    );
    assert!((law.u(&x, &r).unwrap() - before.u).abs() > 1e-3);
    // The identity (which asserts at every point) with the new parameters.
    check_identity(&pendulum::Plant::new(p2), &law, bounds, 7, 30);
}
