//! Design: backstepping with the unified asymmetric barrier (the paper's
//! Section IV), built as IR nodes.
//!
//! ```text
//! z1 = x1 − yd,   r = (ka + kb)·z1 / ((ka + z1)(kb − z1))      (= V1′(z1))
//! α1 = (−f1 − κ1·κ̃1·r + yd′) / g1
//! α2 = (−f2 − g1·r − κ2·z2 + α̇1) / g2
//! αi = (−fi − g(i−1)·z(i−1) − κi·zi + α̇(i−1)) / gi,   i ≥ 3,   u = αn
//! Vn = ka·φ(z1/ka) + kb·φ(−z1/kb) + Σ zi²/2
//! V̇n = −κ1·κ̃1·r² − Σ(i≥2) κi·zi²
//! ```
//!
//! α̇ is the Lie derivative along the plant, D(x_j) = f_j + g_j·x_(j+1),
//! D(y_d^(m)) = y_d^(m+1): one memoized pass shared by every step.

use crate::diff::Derivation;
use crate::expr::{Func, Graph, Id, Var};

/// The nodes of a designed law.
pub struct Law {
    /// f_1..f_n as lowered.
    pub f: Vec<Id>,
    pub z: Vec<Id>,
    pub alpha: Vec<Id>,
    /// g_1..g_n, which the law divides by (checked at run time).
    pub g: Vec<Id>,
    /// r(z1) = V1′(z1).
    pub r: Id,
    pub v: Id,
    pub v_dot: Id,
}

/// The unified-ABLF law for the plant with drift `f` and input gains `g`.
pub fn unified(graph: &mut Graph, f: &[Id], g: &[Id]) -> Law {
    let n = f.len();
    assert!(n >= 1 && g.len() == n, "plant of order 0");
    // D(x_j) = f_j + g_j·x_(j+1), needed for j < n only (α_(n−1) depends on x_1..x_(n−1)).
    let mut dx = Vec::with_capacity(n.saturating_sub(1));
    for j in 1..n {
        let next = graph.var(Var::X(j + 1));
        let gx = graph.mul(g[j - 1], next);
        dx.push(graph.add(f[j - 1], gx));
    }
    let mut lie = Derivation::new(move |graph: &mut Graph, v: Var| match v {
        Var::X(j) if j < n => dx[j - 1],
        Var::X(_) => unreachable!("α_(n−1) does not depend on x_n"),
        Var::Yd(m) => graph.var(Var::Yd(m + 1)),
        _ => graph.num(0.0),
    });

    let x1 = graph.var(Var::X(1));
    let yd = graph.var(Var::Yd(0));
    let ka = graph.var(Var::Ka);
    let kb = graph.var(Var::Kb);
    let z1 = graph.sub(x1, yd);
    let r = {
        let sum = graph.add(ka, kb);
        let num = graph.mul(sum, z1);
        let lo = graph.add(ka, z1);
        let hi = graph.sub(kb, z1);
        let den = graph.mul(lo, hi);
        graph.div(num, den)
    };
    let kappa = |graph: &mut Graph, i: usize| graph.var(Var::Kappa(i));

    // α1
    let k1 = kappa(graph, 1);
    let kt = graph.var(Var::KappaTilde);
    let k1kt = graph.mul(k1, kt);
    let damping = graph.mul(k1kt, r);
    let yd1 = graph.var(Var::Yd(1));
    let a = graph.sub(yd1, f[0]);
    let a = graph.sub(a, damping);
    let alpha1 = graph.div(a, g[0]);

    let mut z = vec![z1];
    let mut alpha = vec![alpha1];
    for i in 2..=n {
        let xi = graph.var(Var::X(i));
        let zi = graph.sub(xi, alpha[i - 2]);
        // Cross term g_(i−1)·∂V/∂z_(i−1): r for the barrier step, z otherwise.
        let dv_prev = if i == 2 { r } else { z[i - 2] };
        let cross = graph.mul(g[i - 2], dv_prev);
        let ki = kappa(graph, i);
        let kz = graph.mul(ki, zi);
        let alpha_dot = lie.apply(graph, alpha[i - 2]);
        let a = graph.sub(alpha_dot, f[i - 1]);
        let a = graph.sub(a, cross);
        let a = graph.sub(a, kz);
        let ai = graph.div(a, g[i - 1]);
        z.push(zi);
        alpha.push(ai);
    }

    // Vn, accurately: V1 = ka·φ(z1/ka) + kb·φ(−z1/kb).
    let v1 = {
        let pa = graph.div(z1, ka);
        let pa = graph.call(Func::Phi, pa);
        let ta = graph.mul(ka, pa);
        let nz = graph.neg(z1);
        let pb = graph.div(nz, kb);
        let pb = graph.call(Func::Phi, pb);
        let tb = graph.mul(kb, pb);
        graph.add(ta, tb)
    };
    let half = graph.num(0.5);
    let mut v = v1;
    let r2 = graph.powi(r, 2);
    let w1 = graph.mul(k1kt, r2);
    let mut v_dot = graph.neg(w1);
    for (i, &zi) in z.iter().enumerate().skip(1) {
        let zi2 = graph.powi(zi, 2);
        let q = graph.mul(half, zi2);
        v = graph.add(v, q);
        let ki = kappa(graph, i + 1);
        let w = graph.mul(ki, zi2);
        v_dot = graph.sub(v_dot, w);
    }
    Law {
        f: f.to_vec(),
        z,
        alpha,
        g: g.to_vec(),
        r,
        v,
        v_dot,
    }
}
