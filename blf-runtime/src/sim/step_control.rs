//! What the step-size loops share: the step budget and its diagnosis, and
//! how a failure of the law becomes the run's error.

use super::{Settings, SimError};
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

/// Maps a failure of the law (or the plant) at one instant, with no step
/// size involved (a sample, a hold instant), to the run's error.
pub(super) fn at_instant(t: f64, cause: impl Into<Stage>) -> SimError {
    match cause.into() {
        Stage::Law(ControlError::OutsideBarrier { z1, .. }) => SimError::BarrierCrossed { t, z1 },
        Stage::Law(ControlError::NonFiniteState { .. }) | Stage::NonFinite => {
            SimError::NonFiniteState { t }
        }
        Stage::Law(cause) => SimError::LawFailed { t, cause },
        Stage::OffSide => SimError::SwitchNotCrossed { t },
    }
}

/// Maps a stage failure at the minimum step to the run's error.
pub(super) fn collapse(t: f64, h: f64, cause: impl Into<Stage>) -> SimError {
    match cause.into() {
        Stage::Law(ControlError::OutsideBarrier { z1, .. }) => SimError::BarrierCrossed { t, z1 },
        Stage::Law(ControlError::NonFiniteState { .. }) | Stage::NonFinite => {
            SimError::NonFiniteState { t }
        }
        Stage::Law(cause) => SimError::StepSizeCollapse { t, h, cause },
        Stage::OffSide => SimError::SwitchNotCrossed { t },
    }
}
