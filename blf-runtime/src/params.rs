//! Validated controller parameters: gains κ_i and barrier bounds ka, kb.

use crate::error::ParamError;

/// The backstepping gains κ1..κN, each finite and > 0.
///
/// ```
/// use blf_runtime::Gains;
/// let gains = Gains::new([1.0, 2.0])?;
/// assert_eq!(gains.as_array(), &[1.0, 2.0]);
/// assert!(Gains::new([1.0, 0.0]).is_err());
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<const N: usize> {
    kappa: [f64; N],
}

impl<const N: usize> Gains<N> {
    /// Checks that every κ_i is finite and > 0.
    pub fn new(kappa: [f64; N]) -> Result<Self, ParamError> {
        for (i, &k) in kappa.iter().enumerate() {
            if !(k.is_finite() && k > 0.0) {
                return Err(ParamError::Gain {
                    index: i + 1,
                    value: k,
                });
            }
        }
        Ok(Gains { kappa })
    }

    /// The same gain for every step.
    pub fn uniform(kappa: f64) -> Result<Self, ParamError> {
        Self::new([kappa; N])
    }

    /// κ1..κN.
    pub const fn as_array(&self) -> &[f64; N] {
        &self.kappa
    }

    /// min(κ1, 2κ2, …, 2κN): the guaranteed exponential decay rate k̃ of Vn
    /// for the unified law (Theorem 2 of the paper).
    pub fn decay_rate(&self) -> f64 {
        let mut rate = f64::INFINITY;
        for (i, &k) in self.kappa.iter().enumerate() {
            let r = if i == 0 { k } else { 2.0 * k };
            if r < rate {
                rate = r;
            }
        }
        rate
    }
}

/// The barrier distances: z1 = x1 − y_d must stay in (−ka, kb).
///
/// ```
/// use blf_runtime::Bounds;
/// // |y| < 0.56 with -0.1 < y_d < 0.5 (the paper's example 1)
/// let b = Bounds::from_output(0.56, 0.1, 0.5)?;
/// assert!((b.ka() - 0.46).abs() < 1e-15 && (b.kb() - 0.06).abs() < 1e-15);
/// assert!(Bounds::new(0.46, -1.0).is_err());
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    ka: f64,
    kb: f64,
}

fn positive(name: &'static str, value: f64) -> Result<f64, ParamError> {
    if !value.is_finite() {
        Err(ParamError::NonFinite { name, value })
    } else if value <= 0.0 {
        Err(ParamError::NotPositive { name, value })
    } else {
        Ok(value)
    }
}

fn finite(name: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::NonFinite { name, value })
    }
}

impl Bounds {
    /// ka, kb directly; both finite and > 0.
    pub fn new(ka: f64, kb: f64) -> Result<Self, ParamError> {
        Ok(Bounds {
            ka: positive("ka", ka)?,
            kb: positive("kb", kb)?,
        })
    }

    /// From the output constraint |y| < ky and the reference range
    /// −y_lb < y_d < y_ub: ka = ky − y_lb, kb = ky − y_ub.
    pub fn from_output(ky: f64, y_lb: f64, y_ub: f64) -> Result<Self, ParamError> {
        let ky = positive("ky", ky)?;
        let y_lb = finite("y_lb", y_lb)?;
        let y_ub = finite("y_ub", y_ub)?;
        Ok(Bounds {
            ka: positive("ka = ky - y_lb", ky - y_lb)?,
            kb: positive("kb = ky - y_ub", ky - y_ub)?,
        })
    }

    /// Distance from 0 to the lower barrier.
    pub const fn ka(&self) -> f64 {
        self.ka
    }

    /// Distance from 0 to the upper barrier.
    pub const fn kb(&self) -> f64 {
        self.kb
    }

    /// Whether z1 lies strictly inside (−ka, kb).
    pub fn contains(&self, z1: f64) -> bool {
        -self.ka < z1 && z1 < self.kb
    }

    /// The paper's κ̃1 = max(ka, kb)² / min(ka, kb).
    pub fn kappa_tilde_paper(&self) -> f64 {
        let (lo, hi) = if self.ka < self.kb {
            (self.ka, self.kb)
        } else {
            (self.kb, self.ka)
        };
        hi * hi / lo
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
        assert_eq!(Gains::new([1.0, 3.0]).map(|g| g.decay_rate()), Ok(1.0));
        assert_eq!(Gains::new([1.0, 0.25]).map(|g| g.decay_rate()), Ok(0.5));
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
        let b = Bounds::new(0.46, 0.06).unwrap();
        assert!((b.kappa_tilde_paper() - 0.46 * 0.46 / 0.06).abs() < 1e-14);
        assert!(b.contains(0.0) && !b.contains(0.06) && !b.contains(-0.46));
    }
}
