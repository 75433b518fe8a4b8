//! Design: backstepping with a barrier on z1, and on every z_i of
//! `barrier(...)` (the paper's Section IV, the comparison laws, and state
//! constraints on the errors), built as IR nodes.
//!
//! Each step i carries a Lyapunov term V_i(z_i): a barrier (the law's) for
//! z1 and the steps of `barrier(...)`, z_i²/2 otherwise. With its slope
//! r_i = ∂V_i/∂z_i, q_i = z_i/r_i (smooth, 1 for a quadratic step) and a
//! damping d_i with r_i·d_i = W_i ≥ 0:
//!
//! ```text
//! z1 = x1 − yd,                α1 = (−f1 + yd′ − d1) / g1
//! αi = (−fi − g(i−1)·r(i−1)·qi − di + α̇(i−1)) / gi,   u = αn
//! Vn = Σ Vi,                   V̇n = −Σ Wi
//! ```
//!
//! (ż_i = f_i + g_i·(z_(i+1) + α_i) − α̇_(i−1), so r_i·ż_i leaves
//! r_i·g_i·z_(i+1), which step i + 1's −g_i·r_i·q_(i+1) cancels, since
//! r_(i+1)·q_(i+1) = z_(i+1).) A quadratic step has d_i = κ_i·z_i and
//! W_i = κ_i·z_i²; only the unified law and those with a smooth q_i
//! (`sblf`, `universal`) carry barriers beyond z1.
//!
//! α̇ is the Lie derivative along the plant, D(x_j) = f_j + g_j·x_(j+1),
//! D(y_d^(m)) = y_d^(m+1): one memoized pass, shared by every step and law.

use crate::attr::LawKind;
use crate::diff::{Derivation, Partial, partial_in};
use crate::ir::{Func, Graph, Id, Var};

/// The nodes of a designed law.
#[derive(Clone, Debug)]
pub struct Law {
    /// f_1..f_n as lowered (the tests compare them with the source).
    #[cfg(test)]
    pub f: Vec<Id>,
    pub z: Vec<Id>,
    pub alpha: Vec<Id>,
    /// α̇1..α̇(n−1), the Lie derivatives that α2..αn use (for an adaptive
    /// law with θ̂ held constant, plus the tuning-function terms).
    pub alpha_dot: Vec<Id>,
    /// g_1..g_n, which the law divides by (checked at run time).
    pub g: Vec<Id>,
    /// ∂V1/∂z1 (r(z1) for the unified law).
    pub r: Id,
    /// r_i = ∂V_i/∂z_i of every step (z_i on a quadratic step).
    pub slopes: Vec<Id>,
    /// The steps with a barrier on z_i (1-based, in order, 1 first).
    pub barriers: Vec<usize>,
    /// Whether z1's bounds move (`time_varying_bounds`): inputs of each
    /// call rather than fixed values.
    pub moving: bool,
    pub v: Id,
    pub v_dot: Id,
    /// The adaptation law θ̂′_q = γ_q·τ_(n,q) of an adaptive law (empty otherwise).
    pub theta_hat_dot: Vec<Id>,
}

impl Law {
    /// The barrier steps whose bounds are fixed values of the law (all of
    /// them, or all but z1's when its bounds move), in step order.
    pub fn constant_barriers(&self) -> &[usize] {
        if self.moving {
            &self.barriers[1..]
        } else {
            &self.barriers
        }
    }
}

/// The tuning functions of an adaptive law (Krstić, Kanellakopoulos &
/// Kokotović), with the barrier's slope in step 1 (Tee, Ge & Tay 2009,
/// Sec. 4). The plant's f_i hold the estimates θ̂ where θ stands, so f_i(θ̂)
/// = f_i⁰ + φ_iᵀθ̂ and the Lie derivative with θ̂ held constant is the known
/// part plus Σ ∂α/∂x_j·φ_jᵀθ̂; what remains to add to α_i's numerator is
///
/// ```text
/// ∂α_(i−1)/∂θ̂·Γτ_i + Σ_(k=2..i−1) r_k·∂α_(k−1)/∂θ̂·Γw_i,
/// w_i = φ_i − Σ_(j<i) ∂α_(i−1)/∂x_j·φ_j,   τ_1 = r_1·φ_1,   τ_i = τ_(i−1) + r_i·w_i,
/// ```
///
/// with r_k = ∂V_k/∂z_k the slope of step k (z_k for a quadratic step).
struct Tuning {
    /// φ_i,q = ∂f_i/∂θ_q.
    phi: Vec<Vec<Id>>,
    gamma: Vec<Id>,
    tau: Vec<Id>,
    /// Per unknown q, the derivative along the regressor field φ_q:
    /// D_q(x_j) = φ_j,q, so that D_q(α) = Σ_j ∂α/∂x_j·φ_j,q in one pass.
    along_phi: Vec<Partial>,
    /// ∂/∂θ̂_q.
    dtheta: Vec<Partial>,
    /// ∂α_(k−1)/∂θ̂·Γ (one entry per q) for k = 2..i, kept for the later steps.
    alpha_theta: Vec<Vec<Id>>,
}

impl Tuning {
    fn new(graph: &mut Graph, f: &[Id], unknowns: usize, r: Id) -> Tuning {
        let n = f.len();
        let mut dtheta: Vec<Partial> = (1..=unknowns)
            .map(|q| partial_in(Var::ThetaHat(q)))
            .collect();
        let phi: Vec<Vec<Id>> = f
            .iter()
            .map(|&fi| dtheta.iter_mut().map(|d| d.apply(graph, fi)).collect())
            .collect();
        let gamma: Vec<Id> = (1..=unknowns).map(|q| graph.var(Var::Gamma(q))).collect();
        let tau = phi[0].iter().map(|&p| graph.mul(r, p)).collect();
        // One directional derivative per unknown instead of n − 1 partials:
        // the mixed partials of the α_i are what makes the design grow.
        let along_phi = (0..unknowns)
            .map(|q| {
                let column: Vec<Id> = phi.iter().map(|row| row[q]).collect();
                let seed = move |g: &mut Graph, v: Var| match v {
                    Var::X(j) if j < n => column[j - 1],
                    _ => g.num(0.0),
                };
                Derivation::new(Box::new(seed) as Box<dyn FnMut(&mut Graph, Var) -> Id>)
            })
            .collect();
        Tuning {
            phi,
            gamma,
            tau,
            along_phi,
            dtheta,
            alpha_theta: Vec::new(),
        }
    }

    /// The extra term of α_i's numerator (i ≥ 2, 1-based), given α_(i−1),
    /// the slopes r_1..r_(i−1) and r_i; advances τ to τ_i.
    fn step(&mut self, graph: &mut Graph, i: usize, alpha_prev: Id, r: &[Id], ri: Id) -> Id {
        let q = self.gamma.len();
        // w_i = φ_i − Σ_(j<i) ∂α_(i−1)/∂x_j·φ_j (α_(i−1) reads x_1..x_(i−1) only).
        let w: Vec<Id> = (0..q)
            .map(|m| {
                let d = self.along_phi[m].apply(graph, alpha_prev);
                graph.sub(self.phi[i - 1][m], d)
            })
            .collect();
        for (tau, &wm) in self.tau.iter_mut().zip(&w) {
            let t = graph.mul(ri, wm);
            *tau = graph.add(*tau, t);
        }
        // ∂α_(i−1)/∂θ̂_m·γ_m, for this step and every later one.
        let da_dtheta: Vec<Id> = (0..q)
            .map(|m| {
                let d = self.dtheta[m].apply(graph, alpha_prev);
                graph.mul(d, self.gamma[m])
            })
            .collect();
        self.alpha_theta.push(da_dtheta);
        let dot = |graph: &mut Graph, a: &[Id], b: &[Id]| {
            let mut s = graph.num(0.0);
            for (&x, &y) in a.iter().zip(b) {
                let t = graph.mul(x, y);
                s = graph.add(s, t);
            }
            s
        };
        let mut extra = dot(graph, &self.alpha_theta[i - 2], &self.tau);
        // Σ_(k=2..i−1) r_k·∂α_(k−1)/∂θ̂·Γ·w_i.
        for k in 2..i {
            let s = dot(graph, &self.alpha_theta[k - 2], &w);
            let t = graph.mul(r[k - 1], s);
            extra = graph.add(extra, t);
        }
        extra
    }

    /// θ̂′ = Γ·τ_n.
    fn theta_hat_dot(&self, graph: &mut Graph) -> Vec<Id> {
        self.gamma
            .iter()
            .zip(&self.tau)
            .map(|(&g, &t)| graph.mul(g, t))
            .collect()
    }
}

/// One barrier step: V_i, its slope r_i = ∂V_i/∂z_i, the damping d_i,
/// W_i = r_i·d_i, and (for i ≥ 2) q_i = z_i/r_i in closed form.
struct Step {
    v: Id,
    dv: Id,
    damping: Id,
    w: Id,
    q: Option<Id>,
}

/// The seed of the Lie derivative: D(variable).
type Seed = Box<dyn FnMut(&mut Graph, Var) -> Id>;

/// The Lie derivative along a plant, memoized across steps and laws.
pub struct Lie {
    derivation: Derivation<Seed>,
}

impl Lie {
    /// D for the plant with drift `f` and input gains `g`.
    pub fn new(graph: &mut Graph, f: &[Id], g: &[Id]) -> Lie {
        let n = f.len();
        // D(x_j) = f_j + g_j·x_(j+1), needed for j < n only (α_(n−1) depends on x_1..x_(n−1)).
        let mut dx = Vec::with_capacity(n.saturating_sub(1));
        for j in 1..n {
            let next = graph.var(Var::X(j + 1));
            let gx = graph.mul(g[j - 1], next);
            dx.push(graph.add(f[j - 1], gx));
        }
        let seed = move |graph: &mut Graph, v: Var| match v {
            Var::X(j) if j < n => dx[j - 1],
            Var::X(_) => unreachable!("α_(n−1) does not depend on x_n"),
            Var::Yd(m) => graph.var(Var::Yd(m + 1)),
            Var::MovingKa(m) => graph.var(Var::MovingKa(m + 1)),
            Var::MovingKb(m) => graph.var(Var::MovingKb(m + 1)),
            // Gains, fixed bounds, consts and the switched bound are constant in time.
            _ => graph.num(0.0),
        };
        Lie {
            derivation: Derivation::new(Box::new(seed)),
        }
    }

    fn apply(&mut self, graph: &mut Graph, id: Id) -> Id {
        self.derivation.apply(graph, id)
    }
}

/// The barrier of `kind` on z_i (step `i`, bounds a_i = `Var::Ka(i)`,
/// b_i = `Var::Kb(i)`), with q_i when `with_q` (steps i ≥ 2, whose cross
/// term reads it; only laws with a smooth q_i get there).
///
/// With `moving` (`time_varying_bounds`) z1's bounds are inputs with their
/// derivatives, every κ̃ᵢ is (aᵢ + bᵢ)/4, and step 1's damping carries
/// T₁ = (∂V₁/∂ka·ka′ + ∂V₁/∂kb·kb′)/r₁, which cancels what the moving
/// bounds add to V̇₁ (only `unified` gets there).
fn barrier(graph: &mut Graph, kind: LawKind, i: usize, z: Id, with_q: bool, moving: bool) -> Step {
    let (ka, kb) = if moving && i == 1 {
        (graph.var(Var::MovingKa(0)), graph.var(Var::MovingKb(0)))
    } else {
        (graph.var(Var::Ka(i)), graph.var(Var::Kb(i)))
    };
    let k1 = graph.var(Var::Kappa(i));
    let half = graph.num(0.5);
    match kind {
        LawKind::Unified(_) => {
            // r = (ka + kb)·z / ((ka + z)(kb − z)); V1 = ka·φ(z/ka) + kb·φ(−z/kb).
            let sum = graph.add(ka, kb);
            let num = graph.mul(sum, z);
            let lo = graph.add(ka, z);
            let hi = graph.sub(kb, z);
            let den = graph.mul(lo, hi);
            let r = graph.div(num, den);
            let pa = graph.div(z, ka);
            let nz = graph.neg(z);
            let pb = graph.div(nz, kb);
            // Adjacent, so that emit can evaluate them as one pair.
            let pa = graph.call(Func::Phi, pa);
            let pb = graph.call(Func::Phi, pb);
            let ta = graph.mul(ka, pa);
            let tb = graph.mul(kb, pb);
            let v1 = graph.add(ta, tb);
            let kt = if moving {
                let quarter = graph.num(0.25);
                graph.mul(quarter, sum)
            } else {
                graph.var(Var::KappaTilde(i))
            };
            let k1kt = graph.mul(k1, kt);
            let mut damping = graph.mul(k1kt, r);
            let r2 = graph.powi(r, 2);
            let w1 = graph.mul(k1kt, r2);
            // q = (ka + z)(kb − z)/(ka + kb).
            let q = with_q.then(|| graph.div(den, sum));
            if moving && i == 1 {
                let t = moving_term(graph, z, (lo, hi, sum));
                damping = graph.add(damping, t);
            }
            Step {
                v: v1,
                dv: r,
                damping,
                w: w1,
                q,
            }
        }
        LawKind::Tee2009 { p, .. } => {
            // kq = kb for z > 0, ka otherwise (piecewise constant: D(kq) = 0).
            debug_assert!(i == 1 && !with_q, "tee2009 has a barrier on z only");
            let p = i32::try_from(p).unwrap_or(i32::MAX);
            let kq = graph.var(Var::KSwitch);
            log_barrier(graph, kq, p, z, k1)
        }
        // The symmetric log barrier is Tee's with p = 2 and k = min(ka, kb).
        LawKind::Sblf => {
            let k = graph.var(Var::KMin(i));
            let mut step = log_barrier(graph, k, 2, z, k1);
            // q = k² − z².
            if with_q {
                let zp = graph.powi(z, 2);
                let kp = graph.powi(k, 2);
                step.q = Some(graph.sub(kp, zp));
            }
            step
        }
        LawKind::Quadratic => {
            let z2 = graph.powi(z, 2);
            let v1 = graph.mul(half, z2);
            let damping = graph.mul(k1, z);
            let w1 = graph.mul(k1, z2);
            Step {
                v: v1,
                dv: z,
                damping,
                w: w1,
                q: with_q.then(|| graph.num(1.0)),
            }
        }
        LawKind::Tan => {
            // θ = π·z²/(2k²), V1 = (k²/π)·tan θ, ∂V1/∂z = z/cos²θ, d1 = κ1·z·cos²θ.
            debug_assert!(i == 1 && !with_q, "tan has a barrier on z only");
            let k = graph.var(Var::KSwitch);
            let z2 = graph.powi(z, 2);
            let k2 = graph.powi(k, 2);
            let q = graph.div(z2, k2);
            let c = graph.num(std::f64::consts::FRAC_PI_2);
            let theta = graph.mul(c, q);
            let tan = graph.call(Func::Tan, theta);
            let cos = graph.call(Func::Cos, theta);
            let cos2 = graph.powi(cos, 2);
            let inv_pi = graph.num(std::f64::consts::FRAC_1_PI);
            let k2pi = graph.mul(inv_pi, k2);
            let v1 = graph.mul(k2pi, tan);
            let dv1 = graph.div(z, cos2);
            let zc = graph.mul(z, cos2);
            let damping = graph.mul(k1, zc);
            let w1 = graph.mul(k1, z2);
            Step {
                v: v1,
                dv: dv1,
                damping,
                w: w1,
                q: None,
            }
        }
        LawKind::Universal => {
            // s = ka·kb·z/((ka + z)(kb − z)), s′ = ka·kb·(ka·kb + z²)/((ka + z)²(kb − z)²).
            let kakb = graph.mul(ka, kb);
            let lo = graph.add(ka, z);
            let hi = graph.sub(kb, z);
            let den = graph.mul(lo, hi);
            let num = graph.mul(kakb, z);
            let s = graph.div(num, den);
            let z2 = graph.powi(z, 2);
            let t = graph.add(kakb, z2);
            let tn = graph.mul(kakb, t);
            let den2 = graph.powi(den, 2);
            let ds = graph.div(tn, den2);
            let s2 = graph.powi(s, 2);
            let v1 = graph.mul(half, s2);
            let dv1 = graph.mul(s, ds);
            let sd = graph.div(s, ds);
            let damping = graph.mul(k1, sd);
            let w1 = graph.mul(k1, s2);
            // q = z/(s·s′) = ((ka + z)(kb − z))³/((ka·kb)²·(ka·kb + z²)).
            let q = with_q.then(|| {
                let den3 = graph.powi(den, 3);
                let kakb2 = graph.powi(kakb, 2);
                let d = graph.mul(kakb2, t);
                graph.div(den3, d)
            });
            Step {
                v: v1,
                dv: dv1,
                damping,
                w: w1,
                q,
            }
        }
    }
}

/// T₁ of the unified barrier with moving bounds. With ∂V₁/∂ka =
/// −φ(−z/(ka + z)), ∂V₁/∂kb = −φ(z/(kb − z)), φ(w) = −w²·R₂(w), lo = ka + z
/// and hi = kb − z, T₁ = z·(ka′·A + kb′·B)/(ka + kb) with A = hi·R₂(wa)/lo,
/// B = lo·R₂(wb)/hi, wa = −z/lo, wb = z/hi. Written as
///
/// ```text
/// ka′·A + kb′·B = ((ka′ + kb′)·P + (ka′ − kb′)·M) / (2·lo·hi)
/// P = hi²·R₂(wa) + lo²·R₂(wb)
/// M = hi²·R₂(wa) − lo²·R₂(wb) = −(kb − ka − 2z)(ka + kb)/2 − z·(hi²·R₃(wa)/lo + lo²·R₃(wb)/hi)
/// ```
///
/// (R₂ = w·R₃ − 1/2): P sums two negative terms, and at ka = kb M's two
/// terms are 2·ka·z and about −(2/3)·ka·z, so neither cancels, where the
/// plain sum does when ka = kb and ka′ = −kb′ (A ≈ B there, and T₁ is
/// O(z²)). O(z), no 0/0 at z = 0
/// (R₂(0) = −1/2, R₃(0) = 1/3); `lo`, `hi`, `sum` are ka + z, kb − z and
/// ka + kb.
fn moving_term(graph: &mut Graph, z: Id, (lo, hi, sum): (Id, Id, Id)) -> Id {
    let ka = graph.var(Var::MovingKa(0));
    let kb = graph.var(Var::MovingKb(0));
    let dka = graph.var(Var::MovingKa(1));
    let dkb = graph.var(Var::MovingKb(1));
    let nz = graph.neg(z);
    let wa = graph.div(nz, lo);
    let wb = graph.div(z, hi);
    let (hi2, lo2) = (graph.powi(hi, 2), graph.powi(lo, 2));
    let r2a = graph.call(Func::LnRem(2), wa);
    let r2b = graph.call(Func::LnRem(2), wb);
    let pa = graph.mul(hi2, r2a);
    let pb = graph.mul(lo2, r2b);
    let p = graph.add(pa, pb);
    // M without the cancellation of hi²·R₂(wa) − lo²·R₂(wb).
    let r3a = graph.call(Func::LnRem(3), wa);
    let r3b = graph.call(Func::LnRem(3), wb);
    let ma = graph.mul(hi2, r3a);
    let ma = graph.div(ma, lo);
    let mb = graph.mul(lo2, r3b);
    let mb = graph.div(mb, hi);
    let mab = graph.add(ma, mb);
    let zm = graph.mul(z, mab);
    let two = graph.num(2.0);
    let z2 = graph.mul(two, z);
    let gap = graph.sub(kb, ka);
    let gap = graph.sub(gap, z2);
    let half = graph.num(0.5);
    let lin = graph.mul(gap, sum);
    let lin = graph.mul(half, lin);
    let m = graph.add(lin, zm);
    let m = graph.neg(m);
    let plus = graph.add(dka, dkb);
    let minus = graph.sub(dka, dkb);
    let sp = graph.mul(plus, p);
    let dm = graph.mul(minus, m);
    let num = graph.add(sp, dm);
    let t = graph.mul(z, num);
    let den = graph.mul(lo, hi);
    let den = graph.mul(two, den);
    let den = graph.mul(den, sum);
    graph.div(t, den)
}

/// The log barrier of order p with bound k (switched for Tee 2009, min(ka, kb)
/// for the symmetric one): V1 = (1/p)·ln(k^p/(k^p − z^p)) = −ln(1 − (z/k)^p)/p,
/// ∂V1/∂z = z^(p−1)/(k^p − z^p), d1 = κ1·(k^p − z^p)·z^(p−1), W1 = κ1·z^(2p−2).
fn log_barrier(graph: &mut Graph, k: Id, p: i32, z: Id, k1: Id) -> Step {
    let zp = graph.powi(z, p);
    let kp = graph.powi(k, p);
    let den = graph.sub(kp, zp);
    let zpm1 = graph.powi(z, p - 1);
    let ratio = graph.div(zp, kp);
    let nratio = graph.neg(ratio);
    let l = graph.call(Func::Ln1p, nratio);
    let c = graph.num(-1.0 / f64::from(p));
    let v1 = graph.mul(c, l);
    let dv1 = graph.div(zpm1, den);
    let dz = graph.mul(den, zpm1);
    let damping = graph.mul(k1, dz);
    let z2p = graph.powi(z, 2 * p - 2);
    let w1 = graph.mul(k1, z2p);
    Step {
        v: v1,
        dv: dv1,
        damping,
        w: w1,
        q: None,
    }
}

/// The law `kind` for the plant with drift `f` and input gains `g`, with a
/// barrier on z_i for each step of `barriers` (1-based, in order, 1 first)
/// and z1's bounds `moving` (given with each call) or not; adaptive in the
/// estimates θ̂_1..θ̂_`unknowns` that `f` reads, if any.
pub fn backstep(
    graph: &mut Graph,
    lie: &mut Lie,
    kind: LawKind,
    (f, g): (&[Id], &[Id]),
    (barriers, moving): (&[usize], bool),
    unknowns: usize,
) -> Law {
    let n = f.len();
    assert!(n >= 1 && g.len() == n, "plant of order 0");
    debug_assert!(
        barriers.first() == Some(&1),
        "z1 always carries the barrier"
    );
    let x1 = graph.var(Var::X(1));
    let yd = graph.var(Var::Yd(0));
    let z1 = graph.sub(x1, yd);
    let step1 = barrier(graph, kind, 1, z1, false, moving);

    let yd1 = graph.var(Var::Yd(1));
    let a = graph.sub(yd1, f[0]);
    let a = graph.sub(a, step1.damping);
    let alpha1 = graph.div(a, g[0]);

    let mut tuning = (unknowns > 0).then(|| Tuning::new(graph, f, unknowns, step1.dv));
    let mut z = vec![z1];
    let mut alpha = vec![alpha1];
    let mut alpha_dots = Vec::new();
    // The slope r_i of every step, and the barrier steps' own terms.
    let (v1, w1) = (step1.v, step1.w);
    let mut slopes = vec![step1.dv];
    let mut steps: Vec<Option<Step>> = Vec::new();
    for i in 2..=n {
        let xi = graph.var(Var::X(i));
        let zi = graph.sub(xi, alpha[i - 2]);
        let step = barriers
            .contains(&i)
            .then(|| barrier(graph, kind, i, zi, true, moving));
        // Cross term g_(i−1)·r_(i−1)·q_i (q_i = 1 on a quadratic step).
        let mut cross = graph.mul(g[i - 2], slopes[i - 2]);
        if let Some(q) = step.as_ref().and_then(|s| s.q) {
            cross = graph.mul(cross, q);
        }
        let damping = match &step {
            Some(s) => s.damping,
            None => {
                let ki = graph.var(Var::Kappa(i));
                graph.mul(ki, zi)
            }
        };
        let ri = step.as_ref().map_or(zi, |s| s.dv);
        let mut alpha_dot = lie.apply(graph, alpha[i - 2]);
        if let Some(t) = &mut tuning {
            let extra = t.step(graph, i, alpha[i - 2], &slopes, ri);
            alpha_dot = graph.add(alpha_dot, extra);
        }
        let a = graph.sub(alpha_dot, f[i - 1]);
        let a = graph.sub(a, cross);
        let a = graph.sub(a, damping);
        let ai = graph.div(a, g[i - 1]);
        z.push(zi);
        alpha.push(ai);
        alpha_dots.push(alpha_dot);
        slopes.push(ri);
        steps.push(step);
    }

    let half = graph.num(0.5);
    let mut v = v1;
    let mut v_dot = graph.neg(w1);
    for (i, (&zi, step)) in (1..).zip(z[1..].iter().zip(&steps)) {
        match step {
            Some(s) => {
                v = graph.add(v, s.v);
                v_dot = graph.sub(v_dot, s.w);
            }
            None => {
                let zi2 = graph.powi(zi, 2);
                let q = graph.mul(half, zi2);
                v = graph.add(v, q);
                let ki = graph.var(Var::Kappa(i + 1));
                let w = graph.mul(ki, zi2);
                v_dot = graph.sub(v_dot, w);
            }
        }
    }
    Law {
        #[cfg(test)]
        f: f.to_vec(),
        z,
        alpha,
        alpha_dot: alpha_dots,
        g: g.to_vec(),
        r: slopes[0],
        slopes,
        barriers: barriers.to_vec(),
        moving,
        v,
        v_dot,
        theta_hat_dot: tuning.map_or(Vec::new(), |t| t.theta_hat_dot(graph)),
    }
}
