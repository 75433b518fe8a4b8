//! Validated controller parameters: gains κ_i, barrier bounds ka, kb and
//! adaptation gains γ_q.

use crate::error_kinds::ParamError;
use crate::scalar::Scalar;

/// The backstepping gains κ1..κN, each finite and > 0 (in `f64`, or `f32`
/// for a law generated with `scalar = f32`).
///
/// ```
/// use blf_runtime::Gains;
/// let gains = Gains::new([1.0, 2.0])?;
/// assert_eq!(gains.as_array(), &[1.0, 2.0]);
/// assert!(Gains::new([1.0, 0.0]).is_err());
/// let single: Gains<2, f32> = Gains::new([1.0, 2.0])?;
/// assert_eq!(single.k_tilde(), 1.0f32);
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<const N: usize, S: Scalar = f64> {
    kappa: [S; N],
}

impl<const N: usize, S: Scalar> Gains<N, S> {
    /// Checks that every κ_i is finite and > 0. The scalar type follows
    /// the law (`f64`, or `f32` for `scalar = f32`); plain literals are
    /// `f64`.
    pub fn new(kappa: [S; N]) -> Result<Self, ParamError> {
        for (i, &k) in kappa.iter().enumerate() {
            if positive("kappa", k).is_err() {
                return Err(ParamError::Gain {
                    index: i + 1,
                    value: k.to_f64(),
                });
            }
        }
        Ok(Gains { kappa })
    }

    /// The same gain for every step.
    pub fn uniform(kappa: S) -> Result<Self, ParamError> {
        Self::new([kappa; N])
    }

    /// κ1..κN.
    pub const fn as_array(&self) -> &[S; N] {
        &self.kappa
    }

    /// k̃ = min(κ1, 2κ2, …, 2κN): the guaranteed exponential decay rate of
    /// Vn for the unified law (Theorem 2 of the paper) with κ̃1 ≥ (ka + kb)/4
    /// (both built-in forms; below it `Guarantee` scales κ1 by
    /// 4κ̃1/(ka + kb)). The rate a run shows is `metrics::fitted_decay_rate`.
    pub fn k_tilde(&self) -> S {
        let mut rate: Option<S> = None;
        for (i, &k) in self.kappa.iter().enumerate() {
            let r = if i == 0 { k } else { k + k };
            if rate.is_none_or(|m| r < m) {
                rate = Some(r);
            }
        }
        rate.unwrap_or(S::ZERO)
    }
}

/// The barrier distances: z1 = x1 − y_d must stay in (−ka, kb).
///
/// ```
/// use blf_runtime::Bounds;
/// // |y| < 0.56 with -0.1 < y_d < 0.5 (the paper's example 1). The type
/// // is usually fixed by the law that takes `b`; before that, a float method
/// // on its values needs it named (`Bounds` is `Bounds<f64>`).
/// let b: Bounds = Bounds::from_output(0.56, 0.1, 0.5)?;
/// assert!((b.ka() - 0.46).abs() < 1e-15 && (b.kb() - 0.06).abs() < 1e-15);
/// assert!(Bounds::new(0.46, -1.0).is_err());
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds<S: Scalar = f64> {
    ka: S,
    kb: S,
}

/// `value` if finite and > 0, else the matching error naming `name`: the
/// one check behind every positive parameter (gains, bounds, a law's κ̃1
/// and g₀, the simulator's settings).
pub fn positive<S: Scalar>(name: &'static str, value: S) -> Result<S, ParamError> {
    let value = finite(name, value)?;
    if value <= S::ZERO {
        Err(ParamError::NotPositive {
            name,
            value: value.to_f64(),
        })
    } else {
        Ok(value)
    }
}

fn finite<S: Scalar>(name: &'static str, value: S) -> Result<S, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::NonFinite {
            name,
            value: value.to_f64(),
        })
    }
}

impl<S: Scalar> Bounds<S> {
    /// ka, kb directly; both finite and > 0 (in the law's scalar type).
    pub fn new(ka: S, kb: S) -> Result<Self, ParamError> {
        Ok(Bounds {
            ka: positive("ka", ka)?,
            kb: positive("kb", kb)?,
        })
    }

    /// From the output constraint |y| < ky and the reference range
    /// −y_lb < y_d < y_ub: ka = ky − y_lb, kb = ky − y_ub.
    pub fn from_output(ky: S, y_lb: S, y_ub: S) -> Result<Self, ParamError> {
        let ky = positive("ky", ky)?;
        let y_lb = finite("y_lb", y_lb)?;
        let y_ub = finite("y_ub", y_ub)?;
        Ok(Bounds {
            ka: positive("ka = ky - y_lb", ky - y_lb)?,
            kb: positive("kb = ky - y_ub", ky - y_ub)?,
        })
    }

    /// Distance from 0 to the lower barrier.
    pub const fn ka(&self) -> S {
        self.ka
    }

    /// Distance from 0 to the upper barrier.
    pub const fn kb(&self) -> S {
        self.kb
    }

    /// Whether z1 lies strictly inside (−ka, kb).
    pub fn contains(&self, z1: S) -> bool {
        -self.ka < z1 && z1 < self.kb
    }

    /// The paper's κ̃1 = max(ka, kb)² / min(ka, kb).
    pub fn kappa_tilde_paper(&self) -> S {
        let (lo, hi) = if self.ka < self.kb {
            (self.ka, self.kb)
        } else {
            (self.kb, self.ka)
        };
        hi * hi / lo
    }

    /// min(ka, kb): the bound of the symmetric barrier.
    pub fn k_min(&self) -> S {
        if self.ka < self.kb { self.ka } else { self.kb }
    }
}

/// The adaptation gains Γ = diag(γ₁, …, γ_Q) of an adaptive law
/// (`#[blf_controller(adapt(...))]`), one per unknown parameter in the order
/// of `adapt(...)`, each finite and > 0, and optionally a box the estimate
/// is kept in. The estimate follows θ̂′ = Γ·τ, projected onto the box when
/// one is set ([`with_box`](Self::with_box)).
///
/// ```
/// use blf_runtime::prelude::*;
/// let gamma = Adaptation::new([2.0, 0.5])?;
/// assert_eq!(gamma.as_array(), &[2.0, 0.5]);
/// assert!(matches!(
///     Adaptation::new([1.0, -1.0]),
///     Err(ParamError::NotPositive { name: "gamma", .. })
/// ));
///
/// // θ̂₁ in [0, 10], θ̂₂ in [−1, 1], each with a boundary layer of 5 % of its width.
/// let boxed = gamma.with_box([0.0, -1.0], [10.0, 1.0], 0.05)?;
/// // Inside the box the rate is Γτ as the law computes it; on the upper
/// // face a rate pushing outward is stopped, one pointing inward is kept.
/// assert_eq!(boxed.project(&[5.0, 0.0], [3.0, -2.0]), [3.0, -2.0]);
/// assert_eq!(boxed.project(&[10.0, 0.0], [3.0, -2.0]), [0.0, -2.0]);
/// assert_eq!(boxed.project(&[10.0, 0.0], [-3.0, -2.0]), [-3.0, -2.0]);
///
/// // A firmware loop at 1 kHz advances θ̂ with the law's rate.
/// let next = boxed.step([5.0, 0.0], [3.0, -2.0], 1e-3)?;
/// assert_eq!(next, [5.003, -0.002]);
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptation<const Q: usize, S: Scalar = f64> {
    gamma: [S; Q],
    /// (θ_min, θ_max, boundary-layer width per component).
    bounds: Option<([S; Q], [S; Q], [S; Q])>,
}

impl<const Q: usize, S: Scalar> Adaptation<Q, S> {
    /// Checks that every γ_q is finite and > 0.
    pub fn new(gamma: [S; Q]) -> Result<Self, ParamError> {
        for &g in &gamma {
            positive("gamma", g)?;
        }
        Ok(Adaptation {
            gamma,
            bounds: None,
        })
    }

    /// γ₁..γ_Q.
    pub const fn as_array(&self) -> &[S; Q] {
        &self.gamma
    }

    /// Keeps θ̂ in the box [`min`, `max`] by projection: within a boundary
    /// layer of `layer` times the box's width inside each face, the
    /// component of θ̂′ that points outward is scaled down linearly, to 0
    /// on the face (Lipschitz-continuous in θ̂ and τ). An estimate that
    /// starts in the box never leaves it.
    ///
    /// What it keeps: with the true θ inside the box shrunk by the layer,
    /// the projection only lowers V̇ (θ̃ᵀ(τ − Γ⁻¹·Proj(Γτ)) ≤ 0), so
    /// V̇ ≤ −W₁ − Σ κᵢ·zᵢ² whenever the virtual controls α₁..αₙ₋₁ do not read
    /// θ̂ (the unknowns enter fₙ only); where they do, the tuning functions
    /// cancel Γτ and not its projection, and the bound holds while the
    /// projection is inactive.
    ///
    /// Refuses non-finite bounds, `min ≥ max` and a `layer` outside (0, 0.5].
    pub fn with_box(mut self, min: [S; Q], max: [S; Q], layer: S) -> Result<Self, ParamError> {
        let layer = positive("layer", layer)?;
        if layer.to_f64() > 0.5 {
            return Err(ParamError::NotPositive {
                name: "0.5 - layer",
                value: 0.5 - layer.to_f64(),
            });
        }
        let mut width = [S::ZERO; Q];
        for q in 0..Q {
            let (lo, hi) = (finite("theta_min", min[q])?, finite("theta_max", max[q])?);
            width[q] = positive("theta_max - theta_min", hi - lo)? * layer;
        }
        self.bounds = Some((min, max, width));
        Ok(self)
    }

    /// The box and its boundary-layer widths, if one is set.
    pub fn bounds(&self) -> Option<&([S; Q], [S; Q], [S; Q])> {
        self.bounds.as_ref()
    }

    /// The rate Γτ = `rate` projected for the estimate `theta_hat` (the
    /// identity without a box). The generated laws return
    /// `theta_hat_dot` through it.
    pub fn project(&self, theta_hat: &[S; Q], mut rate: [S; Q]) -> [S; Q] {
        let Some((min, max, layer)) = &self.bounds else {
            return rate;
        };
        for q in 0..Q {
            let (th, r) = (theta_hat[q], rate[q]);
            let scale = if r > S::ZERO && th > max[q] - layer[q] {
                (max[q] - th) / layer[q]
            } else if r < S::ZERO && th < min[q] + layer[q] {
                (th - min[q]) / layer[q]
            } else {
                continue;
            };
            // 0 on and beyond the face: nothing pushes θ̂ further out.
            rate[q] = if scale > S::ZERO { r * scale } else { S::ZERO };
        }
        rate
    }

    /// One step of a fixed-rate loop (firmware): θ̂ + `dt`·`theta_hat_dot`,
    /// with the rate the law returned at this sample (explicit Euler), and
    /// with a box set clamped into it (a step can overshoot the layer).
    /// Refuses a `dt` that is not finite and > 0, a non-finite estimate or
    /// rate, and a step that overflows (`ParamError::NonFinite` naming
    /// `theta_hat`, `theta_hat_dot` or `theta_hat + dt * theta_hat_dot`).
    pub fn step(
        &self,
        theta_hat: [S; Q],
        theta_hat_dot: [S; Q],
        dt: S,
    ) -> Result<[S; Q], ParamError> {
        let clamp = self.bounds.as_ref().map(|(min, max, _)| (min, max));
        euler_step(&theta_hat, &theta_hat_dot, dt, clamp)
    }
}

/// θ̂ + `dt`·`theta_hat_dot`, every value checked finite, clamped into
/// `[min, max]` when given: [`Adaptation::step`], and the default of
/// `AdaptiveController::adaptation_step` (no box).
pub(crate) fn euler_step<S: Scalar, const Q: usize>(
    theta_hat: &[S; Q],
    theta_hat_dot: &[S; Q],
    dt: S,
    clamp: Option<(&[S; Q], &[S; Q])>,
) -> Result<[S; Q], ParamError> {
    let dt = positive("dt", dt)?;
    let mut next = *theta_hat;
    for q in 0..Q {
        let (th, rate) = (
            finite("theta_hat", theta_hat[q])?,
            finite("theta_hat_dot", theta_hat_dot[q])?,
        );
        next[q] = finite("theta_hat + dt * theta_hat_dot", th + dt * rate)?;
        if let Some((min, max)) = clamp {
            if next[q] > max[q] {
                next[q] = max[q];
            } else if next[q] < min[q] {
                next[q] = min[q];
            }
        }
    }
    Ok(next)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_reject_each_bad_value_by_index() {
        assert!(matches!(
            Gains::new([1.0, f64::NAN]),
            Err(ParamError::Gain { index: 2, value }) if value.is_nan()
        ));
        assert!(matches!(
            Gains::new([1.0, -2.0]),
            Err(ParamError::Gain { index: 2, value }) if value == -2.0
        ));
        assert!(matches!(
            Gains::new([f64::INFINITY]),
            Err(ParamError::Gain { index: 1, .. })
        ));
        assert!(matches!(
            Gains::new([0.0, 1.0]),
            Err(ParamError::Gain { index: 1, .. })
        ));
        assert_eq!(Gains::new([1.0, 3.0]).map(|g| g.k_tilde()), Ok(1.0));
        assert_eq!(Gains::new([1.0, 0.25]).map(|g| g.k_tilde()), Ok(0.5));
    }

    #[test]
    fn f32_constructors_validate_too() {
        assert!(matches!(
            Gains::new([1.0, f32::NAN]),
            Err(ParamError::Gain { index: 2, .. })
        ));
        assert!(
            matches!(Bounds::new(0.5, -1.0), Err(ParamError::NotPositive { name: "kb", value }) if value == -1.0)
        );
        assert!(matches!(
            Bounds::from_output(1.0, 1.5, 0.0),
            Err(ParamError::NotPositive {
                name: "ka = ky - y_lb",
                ..
            })
        ));
        let b = Bounds::new(0.46, 0.06).unwrap();
        assert!((b.kappa_tilde_paper() - 0.46f32 * 0.46 / 0.06).abs() < 1e-5);
        assert_eq!(
            Gains::uniform(2.0).map(|g: Gains<3, f32>| g.k_tilde()),
            Ok(2.0)
        );
    }

    #[test]
    fn bounds_validate_and_derive() {
        assert!(matches!(
            Bounds::new(f64::NAN, 1.0),
            Err(ParamError::NonFinite { name: "ka", .. })
        ));
        assert!(matches!(
            Bounds::new(1.0, 0.0),
            Err(ParamError::NotPositive { name: "kb", .. })
        ));
        assert!(matches!(
            Bounds::from_output(0.5, 0.6, 0.1),
            Err(ParamError::NotPositive {
                name: "ka = ky - y_lb",
                ..
            })
        ));
        assert!(matches!(
            Bounds::from_output(-1.0, 0.0, 0.0),
            Err(ParamError::NotPositive { name: "ky", .. })
        ));
        assert!(matches!(
            Bounds::from_output(1.0, f64::INFINITY, 0.0),
            Err(ParamError::NonFinite { name: "y_lb", .. })
        ));
        let b: Bounds = Bounds::new(0.46, 0.06).unwrap();
        assert!((b.kappa_tilde_paper() - 0.46 * 0.46 / 0.06).abs() < 1e-14);
        assert!(b.contains(0.0) && !b.contains(0.06) && !b.contains(-0.46));
    }

    #[test]
    fn adaptation_rejects_bad_gains_boxes_and_steps() {
        let a = Adaptation::new([1.0, 2.0]).unwrap();
        assert!(matches!(
            Adaptation::new([f64::NAN]),
            Err(ParamError::NonFinite { name: "gamma", .. })
        ));
        assert!(matches!(
            a.with_box([0.0, 1.0], [1.0, 1.0], 0.1),
            Err(ParamError::NotPositive {
                name: "theta_max - theta_min",
                ..
            })
        ));
        assert!(matches!(
            a.with_box([0.0, f64::NEG_INFINITY], [1.0, 1.0], 0.1),
            Err(ParamError::NonFinite {
                name: "theta_min",
                ..
            })
        ));
        assert!(a.with_box([0.0, 0.0], [1.0, 1.0], 0.0).is_err());
        assert!(matches!(
            a.with_box([0.0, 0.0], [1.0, 1.0], 0.6),
            Err(ParamError::NotPositive {
                name: "0.5 - layer",
                ..
            })
        ));
        assert!(matches!(
            a.step([0.0; 2], [1.0; 2], 0.0),
            Err(ParamError::NotPositive { name: "dt", .. })
        ));
        assert!(matches!(
            a.step([f64::NAN, 0.0], [1.0; 2], 1.0),
            Err(ParamError::NonFinite {
                name: "theta_hat",
                ..
            })
        ));
        assert!(matches!(
            a.step([0.0; 2], [1.0, f64::INFINITY], 1.0),
            Err(ParamError::NonFinite {
                name: "theta_hat_dot",
                ..
            })
        ));
        assert!(a.step([f64::MAX; 2], [f64::MAX; 2], 1.0).is_err());
        // Without a box, projection is the identity and steps are not clamped.
        assert_eq!(a.project(&[1e9, -1e9], [5.0, -5.0]), [5.0, -5.0]);
        assert_eq!(a.step([0.0, 0.0], [5.0, -5.0], 1.0).unwrap(), [5.0, -5.0]);
        // Within a layer the outward rate scales linearly; a step clamps.
        let b = a.with_box([0.0, 0.0], [1.0, 1.0], 0.1).unwrap();
        let p = b.project(&[0.95, 0.05], [2.0, -2.0]);
        assert!(
            (p[0] - 1.0).abs() < 1e-12 && (p[1] + 1.0).abs() < 1e-12,
            "{p:?}"
        );
        assert_eq!(b.project(&[1.5, -0.5], [2.0, -2.0]), [0.0, 0.0]);
        assert_eq!(b.step([0.9, 0.1], [5.0, -5.0], 1.0).unwrap(), [1.0, 0.0]);
        let f: Adaptation<1, f32> = Adaptation::new([1.0f32]).unwrap();
        assert_eq!(f.step([0.0], [2.0], 0.5).unwrap(), [1.0f32]);
    }
}
