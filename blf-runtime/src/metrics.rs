//! What a run achieved ([`Metrics`]) and what the theory guarantees before
//! it starts ([`Certificate`]), plus the a-posteriori check that
//! Vn(t)·e^(k̃t) never grew ([`decay_check`]).
//!
//! ```
//! use blf_runtime::prelude::*;
//! use blf_runtime::metrics::{Certificate, GuaranteeError};
//!
//! #[blf_controller(laws(unified, tan))]
//! pub mod ex1 {
//!     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
//!     pub fn g1(_x1: f64) -> f64 { 1.0 }
//!     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
//!     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
//! }
//!
//! // The paper's example 1 bounds, Vn(0) of z1(0) = -0.30, z_i(0) = 0.
//! let (gains, bounds) = (Gains::new([1.0, 1.0])?, Bounds::new(0.46, 0.06)?);
//! let v0 = blf_runtime::barrier::unified_v1(-0.30, 0.46, 0.06);
//! let c = Certificate::new(&ex1::Unified::new(gains, bounds), v0)?;
//! assert!(c.lower > 0.30 && c.lower < 0.46); // −Ka ≤ z1(t), and z1(0) itself is inside
//! assert!((c.lower - 0.3075).abs() < 5e-4 && !c.is_vacuous());
//! // The tan law's design proves something else: no certificate of this form.
//! let tan = ex1::Tan::new(gains, bounds);
//! assert_eq!(Certificate::new(&tan, v0), Err(GuaranteeError::NotOffered));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::law::{Controller, Guarantee};
use crate::params::Bounds;
use crate::scalar::Scalar;
use crate::trajectory::Trajectory;

/// Performance figures of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// max |u| over the samples.
    pub peak_abs_u: f64,
    /// When it occurred.
    pub t_peak_u: f64,
    /// min (z1 + ka): distance to the lower barrier.
    pub min_margin_lower: f64,
    /// min (kb − z1): distance to the upper barrier.
    pub min_margin_upper: f64,
    /// max |y| = max |x1|.
    pub max_abs_y: f64,
    /// The fitted exponential decay rate of |z1| (see [`fitted_decay_rate`]).
    pub fitted_decay_rate: Option<f64>,
    /// IAE = ∫|z1| dt (trapezoidal rule over the samples).
    pub iae: f64,
    /// ISE = ∫z1² dt.
    pub ise: f64,
    /// RMS of z1 over the run: √(ISE / duration).
    pub rms_z1: f64,
    /// The largest excursion of z1 to the other side of 0 from where it
    /// started (0 if it never crosses); max |z1| when z1(0) = 0.
    pub overshoot: f64,
    /// max |Δu/Δt| between consecutive samples (a held u jumps once per
    /// hold: this is the slew the actuator must follow at this sampling).
    pub peak_abs_du: f64,
    /// Control energy ∫u² dt.
    pub energy: f64,
}

/// ∫ f(sample) dt by the trapezoidal rule over the samples.
fn integral<const N: usize>(traj: &Trajectory<N>, f: impl Fn(usize) -> f64) -> f64 {
    (1..traj.len())
        .map(|k| 0.5 * (traj.t()[k] - traj.t()[k - 1]) * (f(k) + f(k - 1)))
        .sum()
}

/// The fraction of the run's time with |u| at the limit `u_max` (each
/// sample stands for the interval up to the next one). A saturated BLF law
/// has no guarantee; this says how much of the run was spent so.
pub fn saturation_fraction<const N: usize>(traj: &Trajectory<N>, u_max: f64) -> f64 {
    let duration = match (traj.t().first(), traj.t().last()) {
        (Some(a), Some(b)) if b > a => b - a,
        _ => return 0.0,
    };
    let saturated = (1..traj.len())
        .filter(|&k| traj.out()[k - 1].u.abs() >= u_max * (1.0 - 1e-12))
        .map(|k| traj.t()[k] - traj.t()[k - 1])
        .fold(0.0, |a, b| a + b);
    saturated / duration
}

impl Metrics {
    /// The figures of `traj` against `bounds` (or, for a law with
    /// `time_varying_bounds`, against the bounds each sample's reference
    /// carries); `None` for an empty trajectory.
    pub fn of<const N: usize>(traj: &Trajectory<N>, bounds: &Bounds) -> Option<Metrics> {
        if traj.is_empty() {
            return None;
        }
        let (mut peak, mut t_peak) = (0.0f64, traj.t()[0]);
        for (t, o) in traj.t().iter().zip(traj.out()) {
            if o.u.abs() > peak {
                peak = o.u.abs();
                t_peak = *t;
            }
        }
        // Against the bounds each sample carries when they move.
        let (min_margin_lower, min_margin_upper) = z1_margins(traj, Some(bounds))?;
        let max_abs_y = traj.y().map(f64::abs).fold(0.0, f64::max);
        let z1 = |k: usize| traj.out()[k].z[0];
        let iae = integral(traj, |k| z1(k).abs());
        let ise = integral(traj, |k| z1(k) * z1(k));
        let duration = traj.t()[traj.len() - 1] - traj.t()[0];
        let z0 = z1(0);
        let overshoot = traj
            .z1()
            .map(|z| {
                if z0 < 0.0 {
                    z
                } else if z0 > 0.0 {
                    -z
                } else {
                    z.abs()
                }
            })
            .fold(0.0, f64::max);
        let peak_abs_du = (1..traj.len())
            .map(|k| {
                ((traj.out()[k].u - traj.out()[k - 1].u) / (traj.t()[k] - traj.t()[k - 1])).abs()
            })
            .fold(0.0, f64::max);
        Some(Metrics {
            peak_abs_u: peak,
            t_peak_u: t_peak,
            min_margin_lower,
            min_margin_upper,
            max_abs_y,
            fitted_decay_rate: fitted_decay_rate(traj),
            iae,
            ise,
            rms_z1: if duration > 0.0 {
                (ise / duration).sqrt()
            } else {
                z0.abs()
            },
            overshoot,
            peak_abs_du,
            energy: integral(traj, |k| traj.out()[k].u * traj.out()[k].u),
        })
    }

    /// Whether |y| < ky held at every sample.
    pub fn constraint_held(&self, ky: f64) -> bool {
        self.max_abs_y < ky
    }

    /// Whether z1 stayed strictly inside (−ka, kb) at every sample.
    pub fn inside_barrier(&self) -> bool {
        self.min_margin_lower > 0.0 && self.min_margin_upper > 0.0
    }
}

/// min (z1 + ka) and min (kb − z1) over the samples, with each sample's
/// moving bounds where its reference carries them, else `fixed`; `None`
/// if a sample has neither.
fn z1_margins<const N: usize>(traj: &Trajectory<N>, fixed: Option<&Bounds>) -> Option<(f64, f64)> {
    let mut margins = (f64::INFINITY, f64::INFINITY);
    for (out, r) in traj.out().iter().zip(traj.reference()) {
        let (ka, kb) = match (r.moving_bounds(), fixed) {
            (Some(m), _) => (m.ka(), m.kb()),
            (None, Some(b)) => (b.ka(), b.kb()),
            // A sample without bounds of its own, and none given.
            (None, None) => return None,
        };
        margins.0 = margins.0.min(out.z[0] + ka);
        margins.1 = margins.1.min(kb - out.z[0]);
    }
    Some(margins)
}

/// The smallest distance of one error z_i to each side of its barrier
/// (−aᵢ, bᵢ) over a run (see [`barrier_margins`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierMargin {
    /// The step i of z_i (1-based).
    pub step: usize,
    /// min (z_i + a_i).
    pub lower: f64,
    /// min (b_i − z_i).
    pub upper: f64,
}

impl BarrierMargin {
    /// Whether z_i stayed strictly inside its barrier at every sample.
    pub fn inside(&self) -> bool {
        self.lower > 0.0 && self.upper > 0.0
    }
}

/// Each barrier step's smallest margin over a run, in the order of
/// `steps`: `(i, bounds)` for z_i with fixed bounds, z1's being replaced by
/// the moving bounds of each sample whose reference carries them (a law
/// with `time_varying_bounds`, whose z1 needs no entry: it comes first
/// then). `None` for an empty run, a step outside 1..=N, or (z1 without
/// an entry) a sample without the moving bounds the first one carries.
///
/// The barriers bound the errors z_i, not the states x_i = z_i + α_(i−1);
/// [`peak_abs_state`] reports what the states did.
///
/// ```
/// use blf_runtime::prelude::*;
/// use blf_runtime::metrics::barrier_margins;
/// use blf_runtime::sim::{Settings, simulate};
/// use blf_runtime::signal::constant;
/// #[blf_controller(barrier(z2))]
/// pub mod ex1 {
///     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
///     pub fn g1(_x1: f64) -> f64 { 1.0 }
///     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
///     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
/// }
/// let (b1, b2) = (Bounds::new(0.46, 0.06)?, Bounds::new(2.0, 1.5)?);
/// let law = ex1::Unified::new(Gains::new([1.0, 1.0])?, [b1, b2]);
/// // z1(0) = −0.01 and z2(0) = 0 − α1(0) ≈ −0.58: inside both barriers.
/// let run = simulate(&ex1::Plant, &law, &constant(0.2), [0.19, 0.0], &Settings::new(5.0, 0.01)?)?;
/// let m = barrier_margins(&run, &[(1, b1), (2, b2)]).unwrap();
/// assert_eq!((m[0].step, m[1].step), (1, 2));
/// assert!(m.iter().all(|m| m.inside()));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn barrier_margins<const N: usize>(
    traj: &Trajectory<N>,
    steps: &[(usize, Bounds)],
) -> Option<Vec<BarrierMargin>> {
    if traj.is_empty() || steps.iter().any(|&(i, _)| i == 0 || i > N) {
        return None;
    }
    let moving = traj.reference()[0].moving_bounds().is_some();
    let mut margins = Vec::with_capacity(steps.len() + 1);
    if moving && !steps.iter().any(|&(i, _)| i == 1) {
        // Every sample must carry z1's bounds: none are given for it.
        let (lower, upper) = z1_margins(traj, None)?;
        margins.push(BarrierMargin {
            step: 1,
            lower,
            upper,
        });
    }
    for &(i, bounds) in steps {
        let (lower, upper) = if i == 1 {
            z1_margins(traj, Some(&bounds))?
        } else {
            traj.out()
                .iter()
                .fold((f64::INFINITY, f64::INFINITY), |(lo, hi), o| {
                    (
                        lo.min(o.z[i - 1] + bounds.ka()),
                        hi.min(bounds.kb() - o.z[i - 1]),
                    )
                })
        };
        margins.push(BarrierMargin {
            step: i,
            lower,
            upper,
        });
    }
    Some(margins)
}

/// max |x_i| over the samples, for each state: what the physical states
/// did (the barriers bound the errors z_i); `None` for an empty run.
pub fn peak_abs_state<const N: usize>(traj: &Trajectory<N>) -> Option<[f64; N]> {
    if traj.is_empty() {
        return None;
    }
    let mut peak = [0.0f64; N];
    for x in traj.x() {
        for (p, v) in peak.iter_mut().zip(x) {
            *p = p.max(v.abs());
        }
    }
    Some(peak)
}

/// The scale that [`settling_time`] measures |z1| against: |z1(0)|, or
/// max |z1| over the run when z1(0) = 0 (a run that starts on the
/// reference and is pushed off it). `None` for an empty run.
pub fn settling_scale<const N: usize>(traj: &Trajectory<N>) -> Option<f64> {
    let z0 = traj.z1().next()?.abs();
    Some(if z0 > 0.0 {
        z0
    } else {
        traj.z1().map(f64::abs).fold(0.0, f64::max)
    })
}

/// The first time after which |z1| stays below `fraction`·Z, with Z =
/// [`settling_scale`] (|z1(0)|, or max |z1| when z1(0) = 0), the crossing
/// interpolated linearly between samples; `None` if |z1| is still above it
/// at the last sample. A run with z1 = 0 at every sample settles at once.
///
/// ```
/// use blf_runtime::{Output, Reference, Trajectory};
/// use blf_runtime::metrics::settling_time;
/// let mut run = Trajectory::<1>::new();
/// for k in 0..=100 {
///     let t = k as f64 * 0.1;
///     let z = 0.5 * (-t).exp();
///     let out = Output { u: 0.0, z: [z], alpha: [0.0], v: 0.0, v_dot: 0.0 };
///     run.push(t, [z], Reference::new(0.0, [0.0]), out);
/// }
/// // |z1| = 0.5·e^(−t) falls below 1e-2·0.5 at t = ln 100 = 4.605…
/// assert!((settling_time(&run, 1e-2).unwrap() - 100f64.ln()).abs() < 1e-2);
/// ```
pub fn settling_time<const N: usize>(traj: &Trajectory<N>, fraction: f64) -> Option<f64> {
    settling_time_within(traj, fraction * settling_scale(traj)?)
}

/// The first time after which |z1| ≤ `band` (an absolute band, in the
/// units of y), the crossing interpolated linearly between samples; `None`
/// if |z1| is still above it at the last sample or the run is empty.
pub fn settling_time_within<const N: usize>(traj: &Trajectory<N>, band: f64) -> Option<f64> {
    let z: Vec<f64> = traj.z1().map(f64::abs).collect();
    let t0 = *traj.t().first()?;
    match z.iter().rposition(|&v| v > band) {
        None => Some(t0),
        Some(k) if k + 1 == z.len() => None,
        Some(k) => {
            let (t0, t1, z0, z1) = (traj.t()[k], traj.t()[k + 1], z[k], z[k + 1]);
            Some(t0 + (t1 - t0) * (z0 - band) / (z0 - z1))
        }
    }
}

/// The largest |z1| over the samples at t ≥ `from`: the error left once a
/// transient is over (an offset under an unmodelled load, say); `None` if
/// no sample is that late.
///
/// ```
/// use blf_runtime::metrics::max_abs_z1_from;
/// use blf_runtime::{Output, Reference, Trajectory};
/// let mut run = Trajectory::<1>::new();
/// for (t, z) in [(0.0, -0.5), (1.0, 0.2), (2.0, -0.03), (3.0, 0.01)] {
///     let out = Output { u: 0.0, z: [z], alpha: [0.0], v: 0.0, v_dot: 0.0 };
///     run.push(t, [z], Reference::new(0.0, [0.0]), out);
/// }
/// assert_eq!(max_abs_z1_from(&run, 2.0), Some(0.03));
/// assert_eq!(max_abs_z1_from(&run, 4.0), None);
/// ```
pub fn max_abs_z1_from<const N: usize>(traj: &Trajectory<N>, from: f64) -> Option<f64> {
    z1_from(traj, from).map(f64::abs).reduce(f64::max)
}

/// z1 at the samples at t ≥ `from`.
fn z1_from<const N: usize>(traj: &Trajectory<N>, from: f64) -> impl Iterator<Item = f64> + '_ {
    traj.t()
        .iter()
        .zip(traj.z1())
        .filter(move |(t, _)| **t >= from)
        .map(|(_, z)| z)
}

/// The mean of z1 over the samples at t ≥ `from`, with its sign: the
/// steady offset an unmodelled load leaves (an oscillation about it
/// averages out; the samples are weighted alike, so sample uniformly);
/// `None` if no sample is that late.
///
/// ```
/// use blf_runtime::metrics::mean_z1_from;
/// use blf_runtime::{Output, Reference, Trajectory};
/// let mut run = Trajectory::<1>::new();
/// for (t, z) in [(0.0, -0.5), (1.0, -0.02), (2.0, -0.04), (3.0, -0.03)] {
///     let out = Output { u: 0.0, z: [z], alpha: [0.0], v: 0.0, v_dot: 0.0 };
///     run.push(t, [z], Reference::new(0.0, [0.0]), out);
/// }
/// assert_eq!(mean_z1_from(&run, 1.0), Some(-0.03));
/// assert_eq!(mean_z1_from(&run, 4.0), None);
/// ```
pub fn mean_z1_from<const N: usize>(traj: &Trajectory<N>, from: f64) -> Option<f64> {
    let (sum, count) = z1_from(traj, from).fold((0.0, 0usize), |(s, n), z| (s + z, n + 1));
    (count > 0).then(|| sum / count as f64)
}

/// The exponential decay rate λ of |z1|: the least-squares slope of
/// −ln E(t), where E(t) = max over s ≥ t of |z1(s)| is the envelope (so
/// oscillation and zero crossings do not matter), over the samples where E
/// is above 1e-9·E(0) (below that, solver tolerances dominate). `None`
/// without at least three such samples spanning a positive time.
pub fn fitted_decay_rate<const N: usize>(traj: &Trajectory<N>) -> Option<f64> {
    let z: Vec<f64> = traj.z1().map(f64::abs).collect();
    let mut envelope = vec![0.0; z.len()];
    let mut m = 0.0f64;
    for k in (0..z.len()).rev() {
        m = m.max(z[k]);
        envelope[k] = m;
    }
    let e0 = *envelope.first()?;
    if e0 <= 0.0 {
        return None;
    }
    let points: Vec<(f64, f64)> = traj
        .t()
        .iter()
        .zip(&envelope)
        .filter(|&(_, &e)| e > 1e-9 * e0)
        .map(|(&t, &e)| (t, e.ln()))
        .collect();
    if points.len() < 3 {
        return None;
    }
    let n = points.len() as f64;
    let (st, sl) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, l)| (a + t, b + l));
    let (mt, ml) = (st / n, sl / n);
    let (mut num, mut den) = (0.0, 0.0);
    for &(t, l) in &points {
        num += (t - mt) * (l - ml);
        den += (t - mt) * (t - mt);
    }
    (den > 0.0).then(|| -num / den)
}

/// Why a check of the unified law's guarantee cannot be made.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum GuaranteeError {
    /// The law's design does not prove Vn(t) ≤ Vn(0)·e^(−k̃t) and Theorem 3's
    /// bounds (see [`Controller::guarantee`]): checking them against it
    /// would report a violation of a promise it never made.
    NotOffered,
    /// The run is empty, or Vn(0) is zero or not finite: nothing to check.
    NothingToCheck,
}

impl core::fmt::Display for GuaranteeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            GuaranteeError::NotOffered => f.write_str(
                "this law's design gives no exponential decay of Vn nor a-priori bounds of that form (only the unified law does)",
            ),
            GuaranteeError::NothingToCheck => {
                f.write_str("nothing to check: empty run, or Vn(0) is 0 or not finite")
            }
        }
    }
}

impl std::error::Error for GuaranteeError {}

/// The a-priori guarantees of the unified law (Theorems 2 and 3 of the
/// paper, with the bases of γa and γb corrected): from Vn(0) alone,
/// Vn(t) ≤ Vn(0)·e^(−k̃t) and −Ka ≤ z1(t) ≤ Kb for all t ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate {
    /// k̃ of the law's [`Guarantee`]: min(κ1, 2κ2, …, 2κn), κ1 scaled by
    /// 4κ̃1/(ka + kb) for a κ̃1 below (ka + kb)/4; with `barrier(...)` a
    /// barrier step i counts κi (scaled the same way), not 2κi.
    pub k_tilde: f64,
    /// Vn(0).
    pub v0: f64,
    /// Ka: z1(t) ≥ −Ka.
    pub lower: f64,
    /// Kb: z1(t) ≤ Kb.
    pub upper: f64,
    ka: f64,
    kb: f64,
}

impl Certificate {
    /// The certificate of `law` for a run that starts at Vn(0) = `v0`;
    /// refused for a law whose design does not give it.
    ///
    /// γa = (kb/(ka+kb))^kb·e^(−V0), Ka = ka·(1 − γa^(1/ka));
    /// γb = (ka/(ka+kb))^ka·e^(−V0), Kb = kb·(1 − γb^(1/kb)).
    pub fn new<const N: usize, L: Scalar>(
        law: &impl Controller<N, L>,
        v0: f64,
    ) -> Result<Certificate, GuaranteeError> {
        let g = law.guarantee().ok_or(GuaranteeError::NotOffered)?;
        if !(v0.is_finite() && v0 >= 0.0) {
            return Err(GuaranteeError::NothingToCheck);
        }
        Ok(Certificate::from_guarantee(&g, v0))
    }

    fn from_guarantee(g: &Guarantee, v0: f64) -> Certificate {
        let (ka, kb) = (g.ka, g.kb);
        let s = ka + kb;
        // In logs: γ^(1/k) = exp((kb·ln(kb/s) − V0)/ka) without underflow trouble.
        let lower = ka * -(((kb * (kb / s).ln()) - v0) / ka).exp_m1();
        let upper = kb * -(((ka * (ka / s).ln()) - v0) / kb).exp_m1();
        Certificate {
            k_tilde: g.k_tilde,
            v0,
            lower,
            upper,
            ka,
            kb,
        }
    }

    /// Whether the bounds say no more than the barrier itself (Ka = ka or
    /// Kb = kb to within 1e-9 relative): Vn(0) is too large for Theorem 3
    /// to tighten anything, and the certificate is vacuous.
    pub fn is_vacuous(&self) -> bool {
        self.lower >= self.ka * (1.0 - 1e-9) || self.upper >= self.kb * (1.0 - 1e-9)
    }

    /// Whether z1 stays within [−Ka, Kb] at every sample of `traj`.
    pub fn holds_for<const N: usize>(&self, traj: &Trajectory<N>) -> bool {
        traj.z1().all(|z| -self.lower <= z && z <= self.upper)
    }
}

/// Result of the a-posteriori decay check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayCheck {
    /// The largest relative growth of W(t) = Vn(t)·e^(k̃t) from one sample
    /// to the next, max over k of (W_(k+1) − W_k)/W_k (≤ 0 when W never grew).
    pub max_relative_increase: f64,
    /// W at the last checked sample over W(0) (≤ 1 by the theory).
    pub final_ratio: f64,
    /// The last sample time checked: samples count while Vn ≥ 1e-12·Vn(0);
    /// below that Vn is dominated by the solver's absolute error, which
    /// e^(k̃t) amplifies without bound.
    pub t_checked: f64,
}

impl DecayCheck {
    /// Whether W never grew by more than `tolerance` (relative) between samples.
    pub fn holds(&self, tolerance: f64) -> bool {
        self.max_relative_increase <= tolerance
    }
}

/// Checks Vn(t)·e^(k̃t) along `traj`, a run of `law` (see [`DecayCheck`]),
/// with the k̃ of the law's [`Guarantee`]; refused for a law that has none.
pub fn decay_check<const N: usize, L: Scalar>(
    law: &impl Controller<N, L>,
    traj: &Trajectory<N>,
) -> Result<DecayCheck, GuaranteeError> {
    let g = law.guarantee().ok_or(GuaranteeError::NotOffered)?;
    decay_check_at(traj, g.k_tilde).ok_or(GuaranteeError::NothingToCheck)
}

fn decay_check_at<const N: usize>(traj: &Trajectory<N>, k_tilde: f64) -> Option<DecayCheck> {
    let v0 = traj.out().first()?.v;
    if v0 <= 0.0 || !v0.is_finite() {
        return None;
    }
    let floor = 1e-12 * v0;
    let w: Vec<(f64, f64)> = traj
        .t()
        .iter()
        .zip(traj.out())
        .take_while(|(_, o)| o.v >= floor)
        .map(|(t, o)| (*t, o.v * (k_tilde * t).exp()))
        .collect();
    let max_relative_increase = w
        .windows(2)
        .map(|p| (p[1].1 - p[0].1) / p[0].1)
        .fold(f64::NEG_INFINITY, f64::max);
    let (t_checked, w_last) = *w.last()?;
    Some(DecayCheck {
        max_relative_increase,
        final_ratio: w_last / w[0].1,
        t_checked,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::Output;
    use crate::reference::Reference;

    fn traj(
        ts: &[f64],
        z1: impl Fn(f64) -> f64,
        u: impl Fn(f64) -> f64,
        v: impl Fn(f64) -> f64,
    ) -> Trajectory<1> {
        let mut tr = Trajectory::new();
        for &t in ts {
            let z = z1(t);
            tr.push(
                t,
                [z + 0.1],
                Reference::new(0.1, [0.0]),
                Output {
                    u: u(t),
                    z: [z],
                    alpha: [u(t)],
                    v: v(t),
                    v_dot: 0.0,
                },
            );
        }
        tr
    }

    /// A run of dimension N with Vn = v(t) (everything else zero).
    fn traj_n<const N: usize>(ts: &[f64], v: impl Fn(f64) -> f64) -> Trajectory<N> {
        let mut tr = Trajectory::new();
        for &t in ts {
            let out = Output {
                u: 0.0,
                z: [0.0; N],
                alpha: [0.0; N],
                v: v(t),
                v_dot: 0.0,
            };
            tr.push(t, [0.0; N], Reference::new(0.0, [0.0; N]), out);
        }
        tr
    }

    fn grid(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 * dt).collect()
    }

    #[test]
    fn metrics_of_a_known_run() {
        let ts = grid(1001, 0.01);
        let tr = traj(
            &ts,
            |t| -0.2 * (-2.0 * t).exp(),
            |t| 5.0 * (t - 1.0) * (-(t - 1.0).powi(2)).exp(),
            |_| 1.0,
        );
        let b = Bounds::new(0.46, 0.06).unwrap();
        let m = Metrics::of(&tr, &b).unwrap();
        // |u| peaks at |t − 1| = 1/√2.
        assert!((m.peak_abs_u - 5.0 * (0.5f64).sqrt() * (-0.5f64).exp()).abs() < 1e-3);
        assert!((m.t_peak_u - (1.0 - 0.5f64.sqrt())).abs() < 0.011);
        assert!((m.min_margin_lower - 0.26).abs() < 1e-12);
        assert!((m.min_margin_upper - 0.06).abs() < 1e-4);
        assert!((m.max_abs_y - 0.1).abs() < 1e-12);
        assert!(m.inside_barrier() && m.constraint_held(0.56) && !m.constraint_held(0.1));
        assert!((m.fitted_decay_rate.unwrap() - 2.0).abs() < 1e-9);
        // z1 = −0.2e^(−2t): IAE = 0.1(1 − e^(−20)), ISE = 0.01(1 − e^(−40)),
        // no crossing of 0.
        assert!(
            (m.iae - 0.1 * (1.0 - (-20.0f64).exp())).abs() < 1e-5,
            "{}",
            m.iae
        );
        assert!((m.ise - 0.01).abs() < 1e-5, "{}", m.ise);
        assert!((m.rms_z1 - (0.01f64 / 10.0).sqrt()).abs() < 1e-5);
        assert_eq!(m.overshoot, 0.0);
        // u = 5(t − 1)e^(−(t−1)²): u' peaks at t = 1 with 5; ∫u² over
        // [0, 10] by a fine midpoint rule of the closed form (6.80918).
        assert!((m.peak_abs_du - 5.0).abs() < 1e-3, "{}", m.peak_abs_du);
        let energy: f64 = (0..1_000_000)
            .map(|k| {
                let s = (k as f64 + 0.5) * 1e-5 - 1.0;
                25.0 * s * s * (-2.0 * s * s).exp() * 1e-5
            })
            .sum();
        assert!(
            (m.energy - energy).abs() < 1e-4 * energy,
            "{} vs {energy}",
            m.energy
        );
        // |u| ≥ 1 where |(t − 1)e^(−(t−1)²)| ≥ 0.2.
        let f = saturation_fraction(&tr, 1.0);
        let exact = ts
            .iter()
            .filter(|&&t| (5.0 * (t - 1.0) * (-(t - 1.0).powi(2)).exp()).abs() >= 1.0)
            .count() as f64
            / 1000.0;
        assert!((f - exact).abs() < 2e-3, "{f} vs {exact}");
        assert_eq!(saturation_fraction(&tr, 100.0), 0.0);
    }

    #[test]
    fn overshoot_is_the_excursion_past_zero() {
        let ts = grid(1001, 0.01);
        // z1 = −0.3 e^(−t) cos 2t crosses 0 upward first.
        let tr = traj(
            &ts,
            |t| -0.3 * (-t).exp() * (2.0 * t).cos(),
            |_| 0.0,
            |_| 1.0,
        );
        let m = Metrics::of(&tr, &Bounds::new(0.46, 0.06).unwrap()).unwrap();
        let exact = ts
            .iter()
            .map(|&t| -0.3 * (-t).exp() * (2.0 * t).cos())
            .fold(0.0, f64::max);
        assert!(exact > 0.05 && m.overshoot == exact, "{}", m.overshoot);
    }

    #[test]
    fn settling_times_and_oscillating_decay() {
        let ts = grid(2001, 0.005);
        // |z1| = 0.3·e^(−t)·|cos 5t|: settles to 1e-2 where the envelope passes it.
        let tr = traj(
            &ts,
            |t| 0.3 * (-t).exp() * (5.0 * t).cos(),
            |_| 0.0,
            |_| 1.0,
        );
        let s = settling_time(&tr, 1e-2).unwrap();
        // The last peak above 3e-3 lies before −ln(1e-2) = 4.605.
        assert!(s < 4.61 && s > 4.0, "{s}");
        assert!((fitted_decay_rate(&tr).unwrap() - 1.0).abs() < 0.05);
        assert_eq!(settling_time(&tr, 1e-9), None, "not reached within 10 s");
        assert_eq!(settling_time(&tr, 2.0), Some(0.0));
        // The absolute band: 0.3·e^(−t) ≤ 3e-3 from t = ln 100 on.
        let b = settling_time_within(&tr, 3e-3).unwrap();
        assert!((b - s).abs() < 1e-12, "{b} vs {s}");
        assert_eq!(settling_time_within(&tr, 1e-12), None);
    }

    #[test]
    fn settling_from_z1_zero_uses_the_peak() {
        // z1(0) = 0, pushed off to a peak of 0.1·e^(−1) at t = 1, then decays.
        let ts = grid(3001, 0.005);
        let tr = traj(&ts, |t| 0.1 * t * (-t).exp(), |_| 0.0, |_| 1.0);
        let peak = 0.1 * (-1.0f64).exp();
        assert!((settling_scale(&tr).unwrap() - peak).abs() < 1e-9);
        let s = settling_time(&tr, 1e-2).unwrap();
        // t·e^(−t) = 1e-2·e^(−1) at t ≈ 7.62 (after the peak).
        assert!(
            (s * (-s).exp() - 1e-2 * (-1.0f64).exp()).abs() < 1e-6,
            "{s}"
        );
        // Exactly zero throughout: settled at the start.
        let flat = traj(&ts, |_| 0.0, |_| 0.0, |_| 1.0);
        assert_eq!(settling_time(&flat, 1e-3), Some(0.0));
    }

    /// A law that claims (or not) the unified law's guarantee.
    struct Claims(Option<Guarantee>);
    impl Controller<2> for Claims {
        fn control(
            &self,
            _x: &[f64; 2],
            _r: &Reference<2>,
        ) -> Result<Output<2>, crate::error_kinds::ControlError> {
            Err(crate::error_kinds::ControlError::NonFiniteResult { quantity: "u" })
        }
        fn guarantee(&self) -> Option<Guarantee> {
            self.0
        }
    }

    #[test]
    fn certificate_uses_the_corrected_gammas() {
        let law = Claims(Some(Guarantee {
            k_tilde: 1.0,
            ka: 0.46,
            kb: 0.06,
        }));
        let v0 = crate::barrier::unified_v1(-0.30, 0.46, 0.06);
        let c = Certificate::new(&law, v0).unwrap();
        // docs/method.md: the corrected form gives Ka = 0.3075 (the printed one 0.261 < 0.30).
        assert!((c.lower - 0.3075).abs() < 5e-4, "{}", c.lower);
        assert!(c.lower < 0.46 && c.upper < 0.06 && c.upper > 0.0);
        assert_eq!(c.k_tilde, 1.0);
        // Both bounds grow with V0 and reach the barriers as V0 → ∞.
        let c2 = Certificate::new(&law, 50.0).unwrap();
        assert!(c2.lower > c.lower && (0.46 - c2.lower) < 1e-12 && (0.06 - c2.upper) < 1e-12);
        assert!(c2.is_vacuous() && !c.is_vacuous());
        // No guarantee claimed, or no V0: refused.
        assert_eq!(
            Certificate::new(&Claims(None), v0),
            Err(GuaranteeError::NotOffered)
        );
        assert_eq!(
            Certificate::new(&law, f64::NAN),
            Err(GuaranteeError::NothingToCheck)
        );
        // For V0 = V1(z) the bound contains z itself, on both sides.
        for z in [-0.45, -0.3, -0.1, 0.01, 0.03, 0.059] {
            let c = Certificate::new(&law, crate::barrier::unified_v1(z, 0.46, 0.06)).unwrap();
            assert!(
                -c.lower <= z && z <= c.upper,
                "z = {z}: [{}, {}]",
                -c.lower,
                c.upper
            );
        }
    }

    #[test]
    fn decay_check_detects_growth() {
        let ts = grid(101, 0.1);
        let ok = traj(&ts, |_| 0.0, |_| 0.0, |t| (-2.0 * t).exp());
        let d = decay_check_at(&ok, 1.5).unwrap();
        assert!(d.holds(0.0) && d.final_ratio < 1.0);
        assert!((d.t_checked - 10.0).abs() < 1e-12);
        // Below 1e-12·V(0) samples are not checked.
        let fast = traj(
            &ts,
            |_| 0.0,
            |_| 0.0,
            |t| {
                if t < 5.0 {
                    (-10.0 * t).exp()
                } else {
                    1e-30 * (t - 4.0)
                }
            },
        );
        let d = decay_check_at(&fast, 1.5).unwrap();
        assert!(d.holds(0.0) && d.t_checked < 2.8, "{d:?}");
        let bad = traj(&ts, |_| 0.0, |_| 0.0, |t| (-t).exp());
        let d = decay_check_at(&bad, 1.5).unwrap();
        assert!(!d.holds(1e-3) && d.final_ratio > 1.0);
        // Through a law: its k̃, or a refusal.
        let two = traj_n::<2>(&ts, |t| (-2.0 * t).exp());
        let law = Claims(Some(Guarantee {
            k_tilde: 1.5,
            ka: 1.0,
            kb: 1.0,
        }));
        assert!(decay_check(&law, &two).unwrap().holds(0.0));
        assert_eq!(
            decay_check(&Claims(None), &two),
            Err(GuaranteeError::NotOffered)
        );
        assert_eq!(
            decay_check(&law, &Trajectory::new()),
            Err(GuaranteeError::NothingToCheck)
        );
    }
}
