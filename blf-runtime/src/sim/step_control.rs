//! What the integrators share: the PI step-size controller of
//! Dormand–Prince, the step budget and its diagnosis, and how a failure of
//! the law becomes the run's error.

use super::{Settings, SimError, V};
use crate::error_kinds::ControlError;

/// Why a stage of a step could not be evaluated. Internal: it becomes a
/// [`SimError`] through [`collapse`] or [`at_instant`], never reaches users
/// as it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stage {
    /// The law (or the plant's vector field) failed there.
    Law(ControlError),
    /// The state became NaN or infinite.
    NonFinite,
    /// The stage left the branch of a switched law its step must stay on.
    OffSide,
}

impl From<ControlError> for Stage {
    fn from(e: ControlError) -> Self {
        Stage::Law(e)
    }
}

/// Counts steps against `Settings::max_steps` and remembers the last 64
/// outcomes, so that running out of steps can say why.
pub(super) struct StepLog {
    max: usize,
    taken: usize,
    /// Bit k set: the (k+1)-th last step was rejected.
    rejected: u64,
    cause: Option<ControlError>,
}

impl StepLog {
    pub(super) fn new(settings: &Settings) -> Self {
        StepLog {
            max: settings.max_steps,
            taken: 0,
            rejected: 0,
            cause: None,
        }
    }

    /// One more step of size `h` from `t`, if the budget allows.
    pub(super) fn attempt(&mut self, t: f64, h: f64) -> Result<(), SimError> {
        self.taken += 1;
        if self.taken > self.max {
            return Err(SimError::TooManySteps {
                t,
                h,
                recent_rejections: self.rejected.count_ones(),
                cause: self.cause,
            });
        }
        Ok(())
    }

    pub(super) fn accept(&mut self) {
        self.rejected <<= 1;
    }

    /// Rejected by a failed stage (`Some`) or by the error control (`None`).
    pub(super) fn reject(&mut self, cause: Option<Stage>) {
        self.rejected = (self.rejected << 1) | 1;
        if let Some(Stage::Law(e)) = cause {
            self.cause = Some(e);
        }
    }
}

/// The PI step-size controller of Dormand–Prince, as in Hairer's DOPRI5
/// code: the error exponent 0.2 − 0.75·β, β = 0.04 on the last accepted
/// error. It carries its proposal from one span to the next:
/// a held run restarts the integrator at every hold instant, not the step
/// size.
pub(super) struct PiControl {
    /// The step to try next; `None` until the first span has chosen one.
    h: Option<f64>,
    /// The scaled error of the last accepted step (at least 1e-4).
    err_old: f64,
}

const SAFE: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;

impl PiControl {
    pub(super) fn new() -> Self {
        PiControl {
            h: None,
            err_old: 1e-4,
        }
    }

    /// The step to start a span with: the carried proposal, or `first()`
    /// in the first span.
    pub(super) fn start(&mut self, first: impl FnOnce() -> f64) -> f64 {
        *self.h.get_or_insert_with(first)
    }

    /// The step after an accepted one of size `h` with scaled error `err`
    /// (≤ 1), at most `h_max`.
    pub(super) fn accept(&mut self, h: f64, err: f64, h_max: f64) -> f64 {
        let fac = (err.powf(EXPO1) / self.err_old.powf(BETA)).clamp(1.0 / 10.0, 1.0 / 0.2) / SAFE;
        self.err_old = err.max(1e-4);
        self.propose((h / fac).min(h_max))
    }

    /// The retry after a step of size `h` rejected by the error control
    /// (`err` > 1).
    pub(super) fn reject(&mut self, h: f64, err: f64) -> f64 {
        self.propose(h / (1.0 / 0.2f64).min(err.powf(EXPO1) / SAFE))
    }

    /// The retry after a step of size `h` whose stage failed or whose error
    /// is not finite: the estimate says nothing, so a fixed cut.
    pub(super) fn fail(&mut self, h: f64) -> f64 {
        self.propose(h / 4.0)
    }

    fn propose(&mut self, h: f64) -> f64 {
        self.h = Some(h);
        h
    }
}

/// Hairer's first step: h ≈ 0.01·‖y‖/‖ẏ‖ in the norm of the tolerances
/// (1e-6 where either is negligible).
pub(super) fn first_step<const N: usize>(y: &V<N>, dy: &V<N>, rtol: f64, atol: f64) -> f64 {
    let scale = |v: &V<N>| {
        let mut s = 0.0;
        for i in 0..N {
            s += (v[i] / (atol + rtol * y[i].abs())).powi(2);
        }
        (s / N as f64).sqrt()
    };
    let (d0, d1) = (scale(y), scale(dy));
    if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
}

/// Maps a failure of the law (or the plant) at one instant, with no step
/// size involved (a sample, a hold instant, the start of a span), to the
/// run's error; at t = 0 the law's failure is the initial state's.
pub(super) fn at_instant(t: f64, cause: impl Into<Stage>) -> SimError {
    match cause.into() {
        Stage::Law(e) if t == 0.0 => SimError::InitialState(e),
        cause => classify(t, cause, |cause| SimError::LawFailed { t, cause }),
    }
}

/// Maps a stage failure at the minimum step to the run's error.
pub(super) fn collapse(t: f64, h: f64, cause: impl Into<Stage>) -> SimError {
    classify(t, cause.into(), |cause| SimError::StepSizeCollapse {
        t,
        h,
        cause,
    })
}

/// The run's error for a failure at `t`; `other` maps a failure of the law
/// that is neither the barrier nor a non-finite state.
fn classify(t: f64, cause: Stage, other: impl FnOnce(ControlError) -> SimError) -> SimError {
    match cause {
        Stage::Law(ControlError::OutsideBarrier { z1, .. }) => SimError::BarrierCrossed { t, z1 },
        Stage::Law(ControlError::OutsideStepBarrier { step, z, .. }) => {
            SimError::StepBarrierCrossed { t, step, z }
        }
        Stage::Law(ControlError::NonFiniteState { .. }) | Stage::NonFinite => {
            SimError::NonFiniteState { t }
        }
        Stage::Law(cause) => other(cause),
        Stage::OffSide => SimError::SwitchNotCrossed { t },
    }
}
