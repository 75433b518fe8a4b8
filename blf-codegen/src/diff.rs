//! Differentiation over the IR: partial derivatives ∂/∂v and the Lie
//! derivative D along the plant, both one memoized pass.
//!
//! Both are derivations (linear, Leibniz rule), so one routine serves: it
//! needs only the derivative of each variable (the *seed*). For ∂/∂v the seed
//! is 1 at v and 0 elsewhere; for the Lie derivative along the plant it is
//! D(x_j) = f_j + g_j·x_(j+1) and D(y_d^(m)) = y_d^(m+1). Memoizing per node
//! makes D of α_k reuse every derivative already built for α_(k−1).

use std::collections::HashMap;

use crate::ir::{Func, Graph, Id, Node, Var};

/// ∂/∂v as a derivation (seed 1 at v, 0 elsewhere), memoized across the
/// roots it is applied to.
pub type Partial = Derivation<Box<dyn FnMut(&mut Graph, Var) -> Id>>;

/// The partial derivative in `v`.
pub fn partial_in(v: Var) -> Partial {
    Derivation::new(Box::new(move |g: &mut Graph, w: Var| {
        g.num(if w == v { 1.0 } else { 0.0 })
    }))
}

/// A derivation with a fixed seed and its memo.
pub struct Derivation<S> {
    seed: S,
    memo: HashMap<Id, Id>,
}

impl<S: FnMut(&mut Graph, Var) -> Id> Derivation<S> {
    pub fn new(seed: S) -> Self {
        Derivation {
            seed,
            memo: HashMap::new(),
        }
    }

    /// The derivative of `root`. Iterative (explicit stack): the graphs of
    /// high-order laws are deep.
    pub fn apply(&mut self, g: &mut Graph, root: Id) -> Id {
        let mut stack = vec![(root, false)];
        while let Some((id, children_done)) = stack.pop() {
            if self.memo.contains_key(&id) {
                continue;
            }
            let node = g.node(id);
            if !children_done {
                stack.push((id, true));
                match node {
                    Node::Num(_) | Node::Var(_) => {}
                    Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => {
                        stack.push((a, false));
                        stack.push((b, false));
                    }
                    // The exponent of powf is constant: its derivative is 0.
                    Node::Neg(a) | Node::Powi(a, _) | Node::Powf(a, _) | Node::Call(_, a) => {
                        stack.push((a, false));
                    }
                }
                continue;
            }
            let d = |memo: &HashMap<Id, Id>, x: Id| memo[&x];
            let result = match node {
                Node::Num(_) => g.num(0.0),
                Node::Var(v) => (self.seed)(g, v),
                Node::Add(a, b) => {
                    let (da, db) = (d(&self.memo, a), d(&self.memo, b));
                    g.add(da, db)
                }
                Node::Sub(a, b) => {
                    let (da, db) = (d(&self.memo, a), d(&self.memo, b));
                    g.sub(da, db)
                }
                Node::Neg(a) => {
                    let da = d(&self.memo, a);
                    g.neg(da)
                }
                Node::Mul(a, b) => {
                    let (da, db) = (d(&self.memo, a), d(&self.memo, b));
                    let l = g.mul(da, b);
                    let r = g.mul(a, db);
                    g.add(l, r)
                }
                Node::Div(a, b) => {
                    // (a/b)' = (a' − (a/b)·b') / b: reuses the quotient, one division.
                    let (da, db) = (d(&self.memo, a), d(&self.memo, b));
                    let qdb = g.mul(id, db);
                    let num = g.sub(da, qdb);
                    g.div(num, b)
                }
                Node::Powi(a, k) => {
                    let da = d(&self.memo, a);
                    // a^(k−1), also for k = i32::MIN (merged exponents can reach it).
                    let p = match k.checked_sub(1) {
                        Some(km1) => g.powi(a, km1),
                        None => g.div(id, a),
                    };
                    let c = g.num(f64::from(k));
                    let cp = g.mul(c, p);
                    g.mul(cp, da)
                }
                Node::Powf(a, c) => {
                    let da = d(&self.memo, a);
                    let one = g.num(1.0);
                    let cm1 = g.sub(c, one);
                    let p = g.powf(a, cm1);
                    let cp = g.mul(c, p);
                    g.mul(cp, da)
                }
                Node::Call(f, a) => {
                    let da = d(&self.memo, a);
                    let outer = outer_derivative(g, f, a, id);
                    g.mul(outer, da)
                }
            };
            self.memo.insert(id, result);
        }
        self.memo[&root]
    }
}

/// f′(a) for the call node `this` = f(a).
fn outer_derivative(g: &mut Graph, f: Func, a: Id, this: Id) -> Id {
    match f {
        Func::Sqrt => {
            let half = g.num(0.5);
            g.div(half, this)
        }
        Func::Exp => this,
        Func::Ln => {
            let one = g.num(1.0);
            g.div(one, a)
        }
        Func::Log10 => {
            let ln10 = g.num(std::f64::consts::LN_10);
            let d = g.mul(ln10, a);
            let one = g.num(1.0);
            g.div(one, d)
        }
        Func::Sin => g.call(Func::Cos, a),
        Func::Cos => {
            let s = g.call(Func::Sin, a);
            g.neg(s)
        }
        Func::Tan => {
            let one = g.num(1.0);
            let t2 = g.powi(this, 2);
            g.add(one, t2)
        }
        Func::Sinh => g.call(Func::Cosh, a),
        Func::Cosh => g.call(Func::Sinh, a),
        Func::Tanh => {
            let one = g.num(1.0);
            let t2 = g.powi(this, 2);
            g.sub(one, t2)
        }
        Func::Atan => {
            let one = g.num(1.0);
            let a2 = g.powi(a, 2);
            let d = g.add(one, a2);
            g.div(one, d)
        }
        Func::Ln1p => {
            let one = g.num(1.0);
            let d = g.add(one, a);
            g.div(one, d)
        }
        Func::Phi => {
            // φ′(x) = x / (1 + x)
            let one = g.num(1.0);
            let d = g.add(one, a);
            g.div(a, d)
        }
        Func::LnRem(k) => {
            // R_k′ = (−1)^k/(1 + x) − k·R_(k+1)
            let sign = g.num(if k % 2 == 0 { 1.0 } else { -1.0 });
            let one = g.num(1.0);
            let d = g.add(one, a);
            let first = g.div(sign, d);
            let next = g.call(Func::LnRem(k + 1), a);
            let kk = g.num(f64::from(k));
            let second = g.mul(kk, next);
            g.sub(first, second)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∂root/∂v.
    fn partial(g: &mut Graph, root: Id, v: Var) -> Id {
        partial_in(v).apply(g, root)
    }

    fn env(v: Var) -> f64 {
        match v {
            Var::X(1) => 0.37,
            Var::X(2) => -1.21,
            Var::X(_) => 0.5,
            Var::Yd(m) => 0.1 * m as f64,
            _ => 1.5,
        }
    }

    /// Every function of the grammar, differentiated in x1, against a
    /// 4th-order central difference.
    #[test]
    fn derivative_rules_match_finite_differences() {
        type Build = Box<dyn Fn(&mut Graph, Id, Id) -> Id>;
        let cases: Vec<(&str, Build)> = vec![
            ("sqrt", Box::new(|g, x, _| g.call(Func::Sqrt, x))),
            (
                "exp",
                Box::new(|g, x, y| {
                    let p = g.mul(x, y);
                    g.call(Func::Exp, p)
                }),
            ),
            (
                "ln",
                Box::new(|g, x, _| {
                    let two = g.num(2.0);
                    let s = g.add(two, x);
                    g.call(Func::Ln, s)
                }),
            ),
            ("log10", Box::new(|g, x, _| g.call(Func::Log10, x))),
            (
                "sin",
                Box::new(|g, x, y| {
                    let p = g.mul(x, y);
                    g.call(Func::Sin, p)
                }),
            ),
            (
                "cos",
                Box::new(|g, x, _| {
                    let c = g.call(Func::Cos, x);
                    g.powi(c, 3)
                }),
            ),
            ("tan", Box::new(|g, x, _| g.call(Func::Tan, x))),
            ("sinh", Box::new(|g, x, _| g.call(Func::Sinh, x))),
            ("cosh", Box::new(|g, x, _| g.call(Func::Cosh, x))),
            ("tanh", Box::new(|g, x, _| g.call(Func::Tanh, x))),
            (
                "atan",
                Box::new(|g, x, y| {
                    let p = g.mul(x, y);
                    g.call(Func::Atan, p)
                }),
            ),
            ("phi", Box::new(|g, x, _| g.call(Func::Phi, x))),
            ("ln_1p", Box::new(|g, x, _| g.call(Func::Ln1p, x))),
            (
                "div",
                Box::new(|g, x, y| {
                    let s = g.sub(x, y);
                    let p = g.mul(x, s);
                    g.div(p, y)
                }),
            ),
            (
                "powi(-3)",
                Box::new(|g, x, y| {
                    let s = g.add(x, y);
                    g.powi(s, -3)
                }),
            ),
            (
                "powf",
                Box::new(|g, x, _| {
                    let c = g.num(1.7);
                    g.powf(x, c)
                }),
            ),
            (
                "powf(const var)",
                Box::new(|g, x, _| {
                    let c = g.var(Var::Kappa(1));
                    g.powf(x, c)
                }),
            ),
        ];
        for (name, build) in cases {
            let mut g = Graph::new();
            let x = g.var(Var::X(1));
            let y = g.var(Var::X(2));
            let e = build(&mut g, x, y);
            let d = partial(&mut g, e, Var::X(1));
            let exact = g.eval(d, &env);
            let h = 1e-3;
            let at = |g: &Graph, dx: f64| {
                g.eval(e, &|v| if v == Var::X(1) { env(v) + dx } else { env(v) })
            };
            let fd = (-at(&g, 2.0 * h) + 8.0 * at(&g, h) - 8.0 * at(&g, -h) + at(&g, -2.0 * h))
                / (12.0 * h);
            assert!(
                (exact - fd).abs() <= 1e-8 * (1.0 + exact.abs()),
                "{name}: {exact} vs {fd}"
            );
        }
    }

    #[test]
    fn partial_of_other_variable_is_zero_and_memo_shares() {
        let mut g = Graph::new();
        let x = g.var(Var::X(1));
        let s = g.call(Func::Sin, x);
        let e = g.mul(s, s);
        let d = partial(&mut g, e, Var::X(2));
        assert_eq!(g.num_value(d), Some(0.0));
        // D(x1) = x2: the Lie derivative of sin(x1)² is 2·sin·cos·x2.
        let mut lie = Derivation::new(|g: &mut Graph, v: Var| match v {
            Var::X(1) => g.var(Var::X(2)),
            _ => g.num(0.0),
        });
        let d1 = lie.apply(&mut g, e);
        let n = g.len();
        let d2 = lie.apply(&mut g, e);
        assert_eq!((d1, g.len()), (d2, n), "second pass is a memo hit");
        let v = g.eval(d1, &env);
        let want = 2.0 * 0.37f64.sin() * 0.37f64.cos() * -1.21;
        assert!((v - want).abs() < 1e-15);
    }
}
