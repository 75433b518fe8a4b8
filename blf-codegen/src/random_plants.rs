//! Random strict-feedback plants (orders 1..=6) against an oracle that
//! shares no code with the differentiator, and the compiler against random
//! and hostile input.
//!
//! * The oracle: each random f_i, g_i is evaluated directly from its own
//!   expression tree (not through the IR) and the closed-loop identity
//!   V̇n = v_dot is checked by Ridders' extrapolation of finite differences
//!   of the law's Vn along that directly evaluated vector field. A wrong
//!   derivative anywhere changes V̇n at order 1.
//! * Fuzzing: random token streams and random (valid-grammar) bodies must
//!   give tokens or a `syn::Error`, never a panic, in well under a second.
//!
//! Seeded and bounded so that CI runs the same cases every time.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use crate::attr::LawKind;
use crate::ir::{Graph, Var};
use blf_test_support::ridders;
use proc_macro2::TokenStream;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A random smooth expression over x1..x_i.
#[derive(Clone, Debug)]
enum E {
    Num(f64),
    X(usize),
    Add(Box<E>, Box<E>),
    Sub(Box<E>, Box<E>),
    Mul(Box<E>, Box<E>),
    /// a / (2 + b²): no pole.
    SafeDiv(Box<E>, Box<E>),
    Sin(Box<E>),
    Cos(Box<E>),
    Tanh(Box<E>),
    Atan(Box<E>),
    /// exp(0.3·a)
    Exp(Box<E>),
    /// sqrt(1 + a²)
    Sqrt(Box<E>),
    Powi(Box<E>, i32),
}

impl E {
    fn eval(&self, x: &[f64]) -> f64 {
        match self {
            E::Num(v) => *v,
            E::X(k) => x[k - 1],
            E::Add(a, b) => a.eval(x) + b.eval(x),
            E::Sub(a, b) => a.eval(x) - b.eval(x),
            E::Mul(a, b) => a.eval(x) * b.eval(x),
            E::SafeDiv(a, b) => a.eval(x) / (2.0 + b.eval(x).powi(2)),
            E::Sin(a) => a.eval(x).sin(),
            E::Cos(a) => a.eval(x).cos(),
            E::Tanh(a) => a.eval(x).tanh(),
            E::Atan(a) => a.eval(x).atan(),
            E::Exp(a) => (0.3 * a.eval(x)).exp(),
            E::Sqrt(a) => (1.0 + a.eval(x).powi(2)).sqrt(),
            E::Powi(a, k) => a.eval(x).powi(*k),
        }
    }

    fn source(&self) -> String {
        match self {
            // Parenthesised: `-0.7.powi(2)` is −(0.7²) in Rust.
            E::Num(v) => format!("({v:?})"),
            E::X(k) => format!("x{k}"),
            E::Add(a, b) => format!("({} + {})", a.source(), b.source()),
            E::Sub(a, b) => format!("({} - {})", a.source(), b.source()),
            E::Mul(a, b) => format!("({} * {})", a.source(), b.source()),
            E::SafeDiv(a, b) => format!("({} / (2.0 + {}.powi(2)))", a.source(), b.source()),
            E::Sin(a) => format!("{}.sin()", a.source()),
            E::Cos(a) => format!("f64::cos({})", a.source()),
            E::Tanh(a) => format!("{}.tanh()", a.source()),
            E::Atan(a) => format!("{}.atan()", a.source()),
            E::Exp(a) => format!("(0.3 * {}).exp()", a.source()),
            E::Sqrt(a) => format!("(1.0 + {} * {}).sqrt()", a.source(), a.source()),
            E::Powi(a, k) => format!("{}.powi({k})", a.source()),
        }
    }
}

fn expr(i: usize) -> impl Strategy<Value = E> {
    let leaf = prop_oneof![
        (-2.0f64..2.0).prop_map(|v| E::Num((v * 100.0).round() / 100.0)),
        (1..=i).prop_map(E::X),
    ];
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Add(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Sub(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::Mul(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| E::SafeDiv(a.into(), b.into())),
            inner.clone().prop_map(|a| E::Sin(a.into())),
            inner.clone().prop_map(|a| E::Cos(a.into())),
            inner.clone().prop_map(|a| E::Tanh(a.into())),
            inner.clone().prop_map(|a| E::Atan(a.into())),
            inner.clone().prop_map(|a| E::Exp(a.into())),
            inner.clone().prop_map(|a| E::Sqrt(a.into())),
            (inner, 2..=3i32).prop_map(|(a, k)| E::Powi(a.into(), k)),
        ]
    })
}

/// g_i kept away from zero: 1.5 + sin(e), exp(0.3·e) or 1 + e².
fn gain(i: usize) -> impl Strategy<Value = E> {
    (expr(i), 0..3u8).prop_map(|(e, kind)| match kind {
        0 => E::Add(E::Num(1.5).into(), E::Sin(e.into()).into()),
        1 => E::Exp(e.into()),
        _ => E::Add(E::Num(1.0).into(), E::Powi(e.into(), 2).into()),
    })
}

#[derive(Clone, Debug)]
struct Plant {
    f: Vec<E>,
    g: Vec<E>,
}

impl Plant {
    fn source(&self) -> String {
        let mut s = String::from("mod random {\n");
        for i in 1..=self.f.len() {
            let params: Vec<String> = (1..=i).map(|k| format!("x{k}: f64")).collect();
            let params = params.join(", ");
            s += &format!(
                "fn f{i}({params}) -> f64 {{ {} }}\n",
                self.f[i - 1].source()
            );
            s += &format!(
                "fn g{i}({params}) -> f64 {{ {} }}\n",
                self.g[i - 1].source()
            );
        }
        s + "}"
    }

    fn vector_field(&self, x: &[f64], u: f64) -> Vec<f64> {
        let n = self.f.len();
        (0..n)
            .map(|i| {
                let next = if i + 1 < n { x[i + 1] } else { u };
                self.f[i].eval(&x[..=i]) + self.g[i].eval(&x[..=i]) * next
            })
            .collect()
    }
}

fn plant() -> impl Strategy<Value = Plant> {
    (1..=6usize).prop_flat_map(|n| {
        let f: Vec<_> = (1..=n).map(|i| expr(i).boxed()).collect();
        let g: Vec<_> = (1..=n).map(|i| gain(i).boxed()).collect();
        (f, g).prop_map(|(f, g)| Plant { f, g })
    })
}

/// The law's u, v, v_dot at a point, through the IR interpreter.
struct Point {
    x: Vec<f64>,
    yd: Vec<f64>,
}

fn evaluate(
    graph: &Graph,
    law: &crate::design::Law,
    kind: LawKind,
    p: &Point,
    kappa: &[f64],
    ka: f64,
    kb: f64,
) -> (f64, f64, f64) {
    let z1 = p.x[0] - p.yd[0];
    let env = |v: Var| match v {
        Var::X(k) => p.x[k - 1],
        Var::Yd(m) => p.yd[m],
        Var::Kappa(i) => kappa[i - 1],
        Var::Ka(1) => ka,
        Var::Kb(1) => kb,
        Var::KappaTilde(1) => ka.max(kb).powi(2) / ka.min(kb),
        Var::KMin(1) => ka.min(kb),
        Var::Ka(_) | Var::Kb(_) | Var::KappaTilde(_) | Var::KMin(_) => {
            unreachable!("a barrier on z1 only")
        }
        Var::KSwitch => {
            if z1 > 0.0 {
                kb
            } else {
                ka
            }
        }
        Var::Const(_)
        | Var::Param(_)
        | Var::ThetaHat(_)
        | Var::Gamma(_)
        | Var::MovingKa(_)
        | Var::MovingKb(_) => {
            unreachable!("random plants have no consts, parameters or moving bounds")
        }
    };
    let last = [*law.alpha.last().unwrap(), law.v, law.v_dot]
        .into_iter()
        .max()
        .unwrap();
    let values = graph.eval_all(last, &env);
    let _ = kind;
    (
        values[law.alpha.last().unwrap().index()],
        values[law.v.index()],
        values[law.v_dot.index()],
    )
}

const LAWS: &str = "laws(unified, tee2009(p = 8), sblf, quadratic, tan, universal)";

/// A runner of `cases` cases, seeded: the same cases on every run.
fn seeded_runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

#[test]
fn random_plants_satisfy_the_closed_loop_identity() {
    let mut runner = seeded_runner(48);
    let point = (
        proptest::collection::vec(-0.8f64..0.8, 6),
        proptest::collection::vec(-1.0f64..1.0, 7),
        -0.6f64..0.6,
    );
    let checked = std::cell::Cell::new(0usize);
    let result = runner.run(&(plant(), point), |(plant, (xs, yds, frac))| {
        let n = plant.f.len();
        let attr: TokenStream = LAWS.parse().unwrap();
        let compiled = crate::compile(attr, plant.source().parse().unwrap())
            .map_err(|e| TestCaseError::fail(format!("rejected: {e}\n{}", plant.source())))?;
        // Lowering agrees with the direct evaluation of f_i, g_i.
        let x: Vec<f64> = xs[..n].to_vec();
        for (i, (law_f, law_g)) in compiled.law().f.iter().zip(&compiled.law().g).enumerate() {
            let env = |v: Var| if let Var::X(k) = v { x[k - 1] } else { 0.0 };
            let (f_ir, g_ir) = (compiled.graph.eval(*law_f, &env), compiled.graph.eval(*law_g, &env));
            let (f_d, g_d) = (plant.f[i].eval(&x[..=i]), plant.g[i].eval(&x[..=i]));
            prop_assert!((f_ir - f_d).abs() <= 1e-12 * f_d.abs().max(1.0), "f{}: {f_ir} vs {f_d}", i + 1);
            prop_assert!((g_ir - g_d).abs() <= 1e-12 * g_d.abs().max(1.0), "g{}: {g_ir} vs {g_d}", i + 1);
        }
        let (ka, kb) = (0.4, 0.3);
        let kappa = vec![1.0; n];
        for (kind, law, _) in &compiled.laws {
            let (lo, hi) = if matches!(kind, LawKind::Sblf) { (0.3, 0.3) } else { (ka, kb) };
            let yd0 = 0.05;
            let z1 = if frac < 0.0 { frac * lo } else { frac * hi };
            if z1.abs() < 1e-3 {
                continue;
            }
            let mut x = x.clone();
            x[0] = yd0 + z1;
            let mut yd = vec![yd0];
            yd.extend_from_slice(&yds[..n]);
            let p = Point { x: x.clone(), yd: yd.clone() };
            let (u, v, v_dot) = evaluate(&compiled.graph, law, *kind, &p, &kappa, ka, kb);
            if !(u.is_finite() && v.is_finite() && v_dot.is_finite()) || v_dot.abs() < 1e-8 || u.abs() > 1e6 {
                // Overflowing or degenerate corners say nothing about the derivative.
                continue;
            }
            let dx = plant.vector_field(&x, u);
            let margin = (z1 + lo).min(hi - z1).min(z1.abs());
            let h0 = (0.1 * margin / (dx[0] - yd[1]).abs().max(1e-12)).min(1e-3);
            let v_at = |s: f64| {
                let xs: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + s * d).collect();
                let ys: Vec<f64> = (0..=n).map(|m| if m < n { yd[m] + s * yd[m + 1] } else { yd[m] }).collect();
                evaluate(&compiled.graph, law, *kind, &Point { x: xs, yd: ys }, &kappa, ka, kb).1
            };
            let (fd, _) = ridders(v_at, h0);
            let rel = (fd - v_dot).abs() / v_dot.abs();
            prop_assert!(rel < 1e-6, "{kind:?}, n = {n}: V̇ by finite differences {fd} vs v_dot {v_dot} (rel {rel:e})\n{}", plant.source());
            checked.set(checked.get() + 1);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let checked = checked.get();
    assert!(checked > 100, "only {checked} identity checks ran");
    println!("closed-loop identity checked {checked} times on 48 random plants");
}

/// The bounds (a_i, b_i) of step i in the random barrier test.
fn step_bounds(i: usize) -> (f64, f64) {
    if i == 1 {
        (0.4, 0.3)
    } else {
        (0.5 + 0.1 * i as f64, 0.9 - 0.05 * i as f64)
    }
}

#[test]
fn random_barrier_sets_satisfy_the_closed_loop_identity() {
    let mut runner = seeded_runner(72);
    let point = (
        proptest::collection::vec(-0.8f64..0.8, 6),
        proptest::collection::vec(-1.0f64..1.0, 7),
        any::<u8>(),
        any::<bool>(),
    );
    let (checked, unresolved) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let orders = std::cell::RefCell::new(std::collections::BTreeSet::new());
    let result = runner.run(&(plant(), point), |(plant, (fracs, yds, mask, tight))| {
        let n = plant.f.len();
        // A random subset of z2..zn (bit i−2 of the mask for z_i).
        let steps: Vec<usize> = (2..=n).filter(|i| mask >> (i - 2) & 1 == 1).collect();
        let barrier: Vec<String> = steps.iter().map(|i| format!("z{i}")).collect();
        // One case in two with z1's bounds moving (the unified law alone).
        let moving = mask & 0x80 != 0;
        let unified = if tight { "unified(kappa_tilde = tight)" } else { "unified" };
        let laws = if moving {
            "laws(unified), time_varying_bounds".to_string()
        } else {
            format!("laws({unified}, sblf, universal)")
        };
        let attr = if steps.is_empty() {
            laws
        } else {
            format!("{laws}, barrier({})", barrier.join(", "))
        };
        let compiled = crate::compile(attr.parse().unwrap(), plant.source().parse().unwrap())
            .map_err(|e| TestCaseError::fail(format!("rejected: {e}\n{}", plant.source())))?;
        let kappa = vec![1.0; n];
        for (kind, law, _) in &compiled.laws {
            prop_assert_eq!(&law.barriers[1..], &steps[..]);
            let sblf = matches!(kind, LawKind::Sblf);
            let bounds = |i: usize| {
                let (a, b) = step_bounds(i);
                if sblf { (a.min(b), a.min(b)) } else { (a, b) }
            };
            // y_d⁽ᵐ⁾, then ka⁽ᵐ⁾ and kb⁽ᵐ⁾ of moving bounds, m = 0..n.
            let env_at = |x: &[f64], yd: &[f64], v: Var| match v {
                Var::X(k) => x[k - 1],
                Var::Yd(m) => yd[m],
                Var::MovingKa(m) => yd[n + 1 + m],
                Var::MovingKb(m) => yd[2 * (n + 1) + m],
                Var::Kappa(i) => kappa[i - 1],
                Var::Ka(i) => step_bounds(i).0,
                Var::Kb(i) => step_bounds(i).1,
                Var::KappaTilde(i) => {
                    let (a, b) = step_bounds(i);
                    if tight { (a + b) / 4.0 } else { a.max(b).powi(2) / a.min(b) }
                }
                Var::KMin(i) => bounds(i).0,
                other => panic!("unexpected {other:?}"),
            };
            // x_i = α_(i−1) + z_i with every z_i inside 0.6 of its barrier.
            let yd0 = 0.05;
            let mut yd = vec![yd0];
            yd.extend_from_slice(&yds[..n]);
            let (ka, kb) = step_bounds(1);
            yd.extend((0..=n).map(|m| if m == 0 { ka } else { 0.5 * (m as f64).cos() }));
            yd.extend((0..=n).map(|m| if m == 0 { kb } else { -0.4 * (m as f64 + 0.5).sin() }));
            let mut x = vec![0.0; n];
            let mut alpha_prev = yd0;
            for i in 1..=n {
                let frac = fracs[i - 1];
                let zi = if i == 1 || steps.contains(&i) {
                    let (a, b) = bounds(i);
                    if frac < 0.0 { 0.75 * frac * a } else { 0.75 * frac * b }
                } else {
                    0.5 * frac
                };
                x[i - 1] = alpha_prev + zi;
                alpha_prev = compiled.graph.eval(law.alpha[i - 1], &|v| env_at(&x, &yd, v));
            }
            let values = |x: &[f64], yd: &[f64]| {
                let last = [*law.alpha.last().unwrap(), law.v, law.v_dot].into_iter().max().unwrap();
                let all = compiled.graph.eval_all(last, &|v| env_at(x, yd, v));
                (all[law.alpha.last().unwrap().index()], all[law.v.index()], all[law.v_dot.index()])
            };
            let (u, _, v_dot) = values(&x, &yd);
            if !(u.is_finite() && v_dot.is_finite()) || v_dot.abs() < 1e-8 || u.abs() > 1e6 {
                continue;
            }
            let dx = plant.vector_field(&x, u);
            let v_at = |s: f64| {
                let xs: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + s * d).collect();
                // Each of y_d, ka, kb along its next derivative (the n-th stays).
                let ys: Vec<f64> = (0..yd.len()).map(|j| if j % (n + 1) < n { yd[j] + s * yd[j + 1] } else { yd[j] }).collect();
                values(&xs, &ys).1
            };
            // Shrink the first step until Ridders trusts itself (a step can
            // cross the barrier of a z_i near its bound).
            let speed = dx.iter().fold(1.0f64, |m, d| m.max(d.abs()));
            let mut h = 1e-3 / speed;
            let (mut fd, mut est) = ridders(v_at, h);
            for _ in 0..10 {
                if est.is_finite() && est <= 1e-9 * v_dot.abs() {
                    break;
                }
                h /= 4.0;
                let next = ridders(v_at, h);
                if next.1.is_finite() && (!est.is_finite() || next.1 < est) {
                    (fd, est) = next;
                }
            }
            if !est.is_finite() || est > 1e-8 * v_dot.abs() {
                // Differences that do not converge say nothing either way
                // (states of 1e4 moving at 1e5 in the worst cases, where V
                // curves by 1e8 along the flow).
                unresolved.set(unresolved.get() + 1);
                continue;
            }
            let rel = (fd - v_dot).abs() / v_dot.abs();
            prop_assert!(rel < 1e-6, "{kind:?}, n = {n}, moving {moving}, barrier({}): V̇ by finite differences {fd} vs v_dot {v_dot} (rel {rel:e}, estimate {est:e})\n{}", barrier.join(", "), plant.source());
            checked.set(checked.get() + 1);
            orders.borrow_mut().insert((n, steps.len(), moving));
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let checked = checked.get();
    assert!(checked > 80, "only {checked} identity checks ran");
    let orders = orders.into_inner();
    for moving in [false, true] {
        assert!(
            orders
                .iter()
                .any(|&(n, k, m)| n >= 5 && k >= 2 && m == moving),
            "{orders:?}"
        );
        assert!(
            orders.iter().any(|&(n, _, m)| n == 1 && m == moving),
            "{orders:?}"
        );
    }
    let unresolved = unresolved.get();
    assert!(
        unresolved * 10 < checked,
        "{unresolved} points unresolved, {checked} checked"
    );
    println!(
        "identity checked {checked} times ({unresolved} points unresolved); (order, barriers beyond z1, moving bounds) covered: {orders:?}"
    );
}

/// A random plant linear in Q unknown parameters θ_1..θ_Q:
/// f_i = e_i0(x) + Σ_q [θ_q enters f_i]·θ_q·e_iq(x).
#[derive(Clone, Debug)]
struct LipPlant {
    base: Plant,
    /// Per f_i, the regressors φ_iq = e_iq (None: θ_q not in f_i).
    phi: Vec<Vec<Option<E>>>,
}

impl LipPlant {
    fn unknowns(&self) -> usize {
        self.phi[0].len()
    }

    fn source(&self) -> String {
        let q = self.unknowns();
        let fields: Vec<String> = (1..=q).map(|j| format!("pub t{j}: f64")).collect();
        let mut s = format!(
            "mod random {{\npub struct Params {{ {} }}\n",
            fields.join(", ")
        );
        for i in 1..=self.base.f.len() {
            let params: Vec<String> = (1..=i).map(|k| format!("x{k}: f64")).collect();
            let params = params.join(", ");
            let mut f = self.base.f[i - 1].source();
            for (j, e) in self.phi[i - 1].iter().enumerate() {
                if let Some(e) = e {
                    f += &format!(" + p.t{} * {}", j + 1, e.source());
                }
            }
            s += &format!("fn f{i}({params}, p: &Params) -> f64 {{ {f} }}\n");
            s += &format!(
                "fn g{i}({params}) -> f64 {{ {} }}\n",
                self.base.g[i - 1].source()
            );
        }
        s + "}"
    }

    /// ẋ with the true θ, evaluated from the expression trees.
    fn vector_field(&self, x: &[f64], u: f64, theta: &[f64]) -> Vec<f64> {
        let mut dx = self.base.vector_field(x, u);
        for (i, d) in dx.iter_mut().enumerate() {
            for (j, e) in self.phi[i].iter().enumerate() {
                if let Some(e) = e {
                    *d += theta[j] * e.eval(&x[..=i]);
                }
            }
        }
        dx
    }
}

fn lip_plant() -> impl Strategy<Value = LipPlant> {
    (plant(), 1..=3usize)
        .prop_filter("order 1..=5", |(p, _)| p.f.len() <= 5)
        .prop_flat_map(|(base, q)| {
            let n = base.f.len();
            // Each unknown enters at least one f_i (the first it is drawn for, or f_n).
            let phi: Vec<_> = (1..=n)
                .map(|i| proptest::collection::vec(proptest::option::weighted(0.6, expr(i)), q))
                .collect();
            (Just(base), phi, proptest::collection::vec(1..=n, q))
        })
        .prop_map(|(base, mut phi, forced)| {
            for (j, &i) in forced.iter().enumerate() {
                if phi.iter().all(|row| row[j].is_none()) {
                    phi[i - 1][j] = Some(E::X(1));
                }
            }
            LipPlant { base, phi }
        })
}

/// The closed-loop identity of the adaptive laws (tuning functions) on
/// random plants linear in 1..=3 unknowns, orders 1..=5, every law: with the true θ
/// and θ̂′ = Γτ, d/dt (Vn + ½·θ̃ᵀΓ⁻¹θ̃) by Ridders equals v_dot.
#[test]
fn random_lip_plants_satisfy_the_adaptive_identity() {
    let mut runner = seeded_runner(40);
    let point = (
        proptest::collection::vec(-0.8f64..0.8, 5),
        proptest::collection::vec(-1.0f64..1.0, 6),
        -0.6f64..0.6,
        proptest::collection::vec(-1.5f64..1.5, 6),
    );
    let checked = std::cell::Cell::new(0usize);
    let result = runner.run(&(lip_plant(), point), |(plant, (xs, yds, frac, thetas))| {
        let n = plant.base.f.len();
        let q = plant.unknowns();
        let fields: Vec<String> = (1..=q).map(|j| format!("t{j}")).collect();
        let attr: TokenStream = format!("{LAWS}, adapt({})", fields.join(", "))
            .parse()
            .unwrap();
        let compiled = crate::compile(attr, plant.source().parse().unwrap())
            .map_err(|e| TestCaseError::fail(format!("rejected: {e}\n{}", plant.source())))?;
        let theta = &thetas[..q];
        let theta_hat0: Vec<f64> = thetas[q..2 * q].to_vec();
        let gamma: Vec<f64> = (0..q).map(|j| 0.5 + j as f64).collect();
        let (ka, kb) = (0.4, 0.3);
        let kappa = vec![1.0; n];
        for (kind, law, _) in &compiled.laws {
            prop_assert_eq!(law.theta_hat_dot.len(), q);
            let (lo, hi) = if matches!(kind, LawKind::Sblf) { (0.3, 0.3) } else { (ka, kb) };
            let yd0 = 0.05;
            let z1 = if frac < 0.0 { frac * lo } else { frac * hi };
            if z1.abs() < 1e-3 {
                continue;
            }
            let mut x: Vec<f64> = xs[..n].to_vec();
            x[0] = yd0 + z1;
            let mut yd = vec![yd0];
            yd.extend_from_slice(&yds[..n]);
            let eval = |x: &[f64], th: &[f64], yd: &[f64]| {
                let env = |v: Var| match v {
                    Var::X(k) => x[k - 1],
                    Var::Yd(m) => yd[m],
                    Var::Kappa(i) => kappa[i - 1],
                    Var::Ka(1) => ka,
                    Var::Kb(1) => kb,
                    Var::KappaTilde(1) => ka.max(kb).powi(2) / ka.min(kb),
                    Var::KSwitch => if x[0] - yd[0] > 0.0 { kb } else { ka },
                    Var::KMin(1) => ka.min(kb),
                    Var::ThetaHat(j) => th[j - 1],
                    Var::Gamma(j) => gamma[j - 1],
                    other => panic!("unexpected {other:?}"),
                };
                let last = law.theta_hat_dot.iter().copied().chain([*law.alpha.last().unwrap(), law.v, law.v_dot]).max().unwrap();
                let values = compiled.graph.eval_all(last, &env);
                let dots: Vec<f64> = law.theta_hat_dot.iter().map(|d| values[d.index()]).collect();
                (values[law.alpha.last().unwrap().index()], values[law.v.index()], values[law.v_dot.index()], dots)
            };
            let (u, v, v_dot, dots) = eval(&x, &theta_hat0, &yd);
            if !(u.is_finite() && v.is_finite() && v_dot.is_finite()) || v_dot.abs() < 1e-8 || u.abs() > 1e6 {
                continue;
            }
            let dx = plant.vector_field(&x, u, theta);
            let margin = (z1 + lo).min(hi - z1).min(z1.abs());
            // No state or estimate moves by more than 0.01 in the first step.
            let fastest = dx.iter().chain(&dots).fold(0.0f64, |m, d| m.max(d.abs()));
            let h0 = (0.1 * margin / (dx[0] - yd[1]).abs().max(1e-12))
                .min(1e-2 / fastest.max(1e-12))
                .min(1e-3);
            let v_at = |s: f64| {
                let xs: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + s * d).collect();
                let th: Vec<f64> = theta_hat0.iter().zip(&dots).map(|(t, d)| t + s * d).collect();
                let ys: Vec<f64> = (0..=n).map(|m| if m < n { yd[m] + s * yd[m + 1] } else { yd[m] }).collect();
                let tilde: f64 = (0..q).map(|j| (theta[j] - th[j]).powi(2) / (2.0 * gamma[j])).sum();
                eval(&xs, &th, &ys).1 + tilde
            };
            let (fd, est) = ridders(v_at, h0);
            let rel = (fd - v_dot).abs() / v_dot.abs();
            prop_assert!(rel < 1e-6, "{kind:?}, n = {n}, Q = {q}: dV/dt by finite differences {fd} vs v_dot {v_dot} (rel {rel:e}, Ridders' estimate {est:e}, first step {h0:e})\n{}", plant.source());
            checked.set(checked.get() + 1);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let checked = checked.get();
    assert!(checked > 150, "only {checked} identity checks ran");
    println!("adaptive closed-loop identity checked {checked} times on 40 random LIP plants");
}

/// Tokens from a small vocabulary, including every construct the parser
/// rejects and some it accepts.
fn token_soup() -> impl Strategy<Value = String> {
    let atom = prop_oneof![
        Just("x1"),
        Just("x2"),
        Just("x3"),
        Just("f64"),
        Just("1.0"),
        Just("2"),
        Just("-"),
        Just("+"),
        Just("*"),
        Just("/"),
        Just("%"),
        Just("."),
        Just(","),
        Just(";"),
        Just("sin"),
        Just("powi"),
        Just("powf"),
        Just("abs"),
        Just("let"),
        Just("="),
        Just("if"),
        Just("else"),
        Just("match"),
        Just("fn"),
        Just("mod"),
        Just("f1"),
        Just("g1"),
        Just("f2"),
        Just("g2"),
        Just("->"),
        Just(":"),
        Just("::"),
        Just("return"),
        Just("as"),
        Just("const"),
        Just("A"),
        Just("1e400"),
        Just("0.0f32"),
        Just("self"),
        Just("_"),
        Just("'a'"),
    ];
    proptest::collection::vec(
        prop_oneof![
            4 => atom.prop_map(str::to_string),
            1 => proptest::collection::vec(any::<u8>().prop_map(|b| ["x1", "1.5", "+", "*", ","][b as usize % 5]), 0..6)
                .prop_map(|v| format!("({})", v.join(" "))),
            1 => proptest::collection::vec(any::<u8>().prop_map(|b| ["x1", "2.0", "-", ";", "let s = x1;"][b as usize % 5]), 0..6)
                .prop_map(|v| format!("{{{}}}", v.join(" "))),
        ],
        0..40,
    )
    .prop_map(|v| v.join(" "))
}

fn expand_checked(attr: &str, item: &str) -> Result<(), TestCaseError> {
    let (Ok(attr_tokens), Ok(item_tokens)) =
        (attr.parse::<TokenStream>(), item.parse::<TokenStream>())
    else {
        return Ok(()); // not even tokens: nothing reaches the macro
    };
    let start = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| crate::expand(attr_tokens, item_tokens)));
    let took = start.elapsed();
    prop_assert!(outcome.is_ok(), "the compiler panicked on: {item}");
    prop_assert!(took < Duration::from_secs(1), "expansion took {took:?}");
    Ok(())
}

#[test]
fn hostile_token_streams_never_panic() {
    let mut runner = seeded_runner(600);
    let result = runner.run(
        &(token_soup(), token_soup(), token_soup()),
        |(attr, body, whole)| {
            // A random body inside a well-formed plant, a random attribute, a random item.
            expand_checked(
                "",
                &format!(
                    "mod m {{ fn f1(x1: f64) -> f64 {{ {body} }} fn g1(x1: f64) -> f64 {{ 1.0 }} }}"
                ),
            )?;
            expand_checked(
                &attr,
                "mod m { fn f1(x1: f64) -> f64 { x1 } fn g1(_x1: f64) -> f64 { 1.0 } }",
            )?;
            expand_checked("", &whole)?;
            expand_checked("", &format!("mod m {{ {whole} }}"))
        },
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn valid_random_bodies_expand_quickly() {
    let mut runner = seeded_runner(200);
    let result = runner.run(&(expr(2), expr(2), gain(1), gain(2)), |(f1, f2, g1, g2)| {
        let src = format!(
            "mod m {{ fn f1(x1: f64) -> f64 {{ {} }} fn g1(x1: f64) -> f64 {{ {} }} fn f2(x1: f64, x2: f64) -> f64 {{ {} }} fn g2(x1: f64, x2: f64) -> f64 {{ {} }} }}",
            // f1 over x1 only: map x2 to x1 in the source.
            f1.source().replace("x2", "x1"),
            g1.source(),
            f2.source(),
            g2.source()
        );
        let start = Instant::now();
        let out = catch_unwind(AssertUnwindSafe(|| crate::try_expand(LAWS.parse().unwrap(), src.parse().unwrap())));
        prop_assert!(matches!(out, Ok(Ok(_))), "valid plant rejected or panicked: {src}");
        prop_assert!(start.elapsed() < Duration::from_secs(1), "slow expansion: {src}");
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
}
