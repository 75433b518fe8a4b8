//! Validated controller parameters: gains κ_i, barrier bounds ka, kb and
//! adaptation gains γ_q.

use crate::error::ParamError;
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
    /// Vn for the unified law (Theorem 2 of the paper). The rate a run shows
    /// is `metrics::fitted_decay_rate`.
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
    if !value.is_finite() {
        Err(ParamError::NonFinite {
            name,
            value: value.to_f64(),
        })
    } else if value <= S::ZERO {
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
}

/// The adaptation gains Γ = diag(γ₁, …, γ_Q) of an adaptive law
/// (`#[blf_controller(adapt(...))]`), one per unknown parameter in the order
/// of `adapt(...)`, each finite and > 0. The estimate follows θ̂′ = Γ·τ.
///
/// ```
/// use blf_runtime::prelude::*;
/// let gamma = Adaptation::new([2.0, 0.5])?;
/// assert_eq!(gamma.as_array(), &[2.0, 0.5]);
/// assert!(matches!(
///     Adaptation::new([1.0, -1.0]),
///     Err(ParamError::NotPositive { name: "gamma", .. })
/// ));
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adaptation<const Q: usize, S: Scalar = f64> {
    gamma: [S; Q],
}

impl<const Q: usize, S: Scalar> Adaptation<Q, S> {
    /// Checks that every γ_q is finite and > 0.
    pub fn new(gamma: [S; Q]) -> Result<Self, ParamError> {
        for &g in &gamma {
            positive("gamma", g)?;
        }
        Ok(Adaptation { gamma })
    }

    /// γ₁..γ_Q.
    pub const fn as_array(&self) -> &[S; Q] {
        &self.gamma
    }
}
