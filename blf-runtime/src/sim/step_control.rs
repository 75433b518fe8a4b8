//! What the integrators share: the PI step-size controller of
//! Dormand–Prince, the step budget and its diagnosis, and how a failure of
//! the law becomes the run's error.

use super::{Loop, Settings, SimError, V};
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

/// Within this fraction of its width (a + b) of a bound, a state is
/// pressed against the barrier.
const PRESSED: f64 = 1e-2;

/// The barrier of a law that a state is nearest to, relative to its
/// width, and the u acting there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Pressed {
    step: usize,
    z: f64,
    ka: f64,
    kb: f64,
    u: f64,
    /// The law's u acts as it is: continuous control, not saturated (a
    /// held or saturated u cannot stiffen the loop against the barrier).
    free: bool,
}

impl Pressed {
    /// Of the law's `barriers` (as `Controller::barriers` gives them), the
    /// one its errors `z` are nearest to.
    pub(super) fn nearest<const N: usize>(
        z: &[f64; N],
        barriers: &[Option<(f64, f64)>; N],
        u: f64,
        free: bool,
    ) -> Option<Pressed> {
        (0..N)
            .filter_map(|i| {
                barriers[i].map(|(ka, kb)| Pressed {
                    step: i + 1,
                    z: z[i],
                    ka,
                    kb,
                    u,
                    free,
                })
            })
            .min_by(|a, b| a.relative().total_cmp(&b.relative()))
    }

    /// The distance to the nearer bound (> 0 inside).
    fn margin(&self) -> f64 {
        (self.z + self.ka).min(self.kb - self.z)
    }

    fn relative(&self) -> f64 {
        self.margin() / (self.ka + self.kb)
    }
}

/// Counts steps against `Settings::max_steps` and remembers the last 64
/// outcomes, so that running out of steps can say why; watches the pace
/// of the run, so that a run that cannot finish is told early.
pub(super) struct StepLog {
    max: usize,
    taken: usize,
    /// Bit k set: the (k+1)-th last step was rejected.
    rejected: u64,
    cause: Option<ControlError>,
    t_end: f64,
    /// Steps a window of the pace spans.
    window: usize,
    /// Where the current window began: steps taken and t.
    since: (usize, f64),
}

impl StepLog {
    pub(super) fn new(settings: &Settings) -> Self {
        StepLog {
            max: settings.max_steps,
            taken: 0,
            rejected: 0,
            cause: None,
            t_end: settings.t_end,
            // 1 % of the budget: long enough that a burst of small steps
            // (a fast transient) is not taken for the pace of the run,
            // short enough to tell within a fraction of a second.
            window: (settings.max_steps / 100).clamp(1000, 100_000),
            since: (0, 0.0),
        }
    }

    /// Whether a window of steps has just closed at `t` at a pace that
    /// cannot reach t_end within the steps left.
    fn hopeless(&mut self, t: f64) -> bool {
        let (start, t0) = self.since;
        let done = self.taken - start;
        if done < self.window {
            return false;
        }
        self.since = (self.taken, t);
        let left = self.max.saturating_sub(self.taken) as f64;
        (t - t0) * left < done as f64 * (self.t_end - t)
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

/// One more step of size `h` from (t, `x`), if the budget allows and the
/// run is not stalled against a barrier: out of steps, or a window of
/// steps too slow to finish, with the state pressed against one
/// ([`SimError::StalledAtBarrier`]).
pub(super) fn attempt<const M: usize, L: Loop<M>>(
    log: &mut StepLog,
    sys: &L,
    t: f64,
    h: f64,
    x: &V<M>,
) -> Result<(), SimError> {
    match log.attempt(t, h) {
        Err(e) => Err(stalled(sys, t, h, x).unwrap_or(e)),
        Ok(()) if log.hopeless(t) => stalled(sys, t, h, x).map_or(Ok(()), Err),
        Ok(()) => Ok(()),
    }
}

/// [`SimError::StalledAtBarrier`] if the state at (t, `x`) is pressed
/// against a barrier of the law, for a run whose steps of size `h` cannot
/// go on.
pub(super) fn stalled<const M: usize, L: Loop<M>>(
    sys: &L,
    t: f64,
    h: f64,
    x: &V<M>,
) -> Option<SimError> {
    let p = sys
        .pressed(t, x)
        .filter(|p| p.free && p.relative() < PRESSED)?;
    Some(SimError::StalledAtBarrier {
        t,
        step: p.step,
        z: p.z,
        ka: p.ka,
        kb: p.kb,
        margin: p.margin(),
        u: p.u,
        h,
    })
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

/// The run's error where the steps collapsed below the minimum at
/// (t, `x`), the last stage failing with `cause` (`None`: the error
/// estimate overflowed): a stall where the law, acting freely, holds the
/// state pressed against a barrier (it pushes back ever harder there: the
/// loop grew too stiff to step); otherwise the failure as it is.
pub(super) fn collapsed<const M: usize, L: Loop<M>>(
    sys: &L,
    t: f64,
    h: f64,
    x: &V<M>,
    cause: Option<Stage>,
) -> SimError {
    let at_barrier = matches!(
        cause,
        None | Some(
            Stage::NonFinite
                | Stage::Law(
                    ControlError::OutsideBarrier { .. } | ControlError::OutsideStepBarrier { .. }
                )
        )
    );
    if at_barrier && let Some(e) = stalled(sys, t, h, x) {
        return e;
    }
    match cause {
        Some(e) => collapse(t, h, e),
        None => SimError::StepSizeCollapse {
            t,
            h,
            cause: ControlError::NonFiniteResult {
                quantity: "local error",
            },
        },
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `steps` attempts of size `h` from `t`; whether any closed a
    /// hopeless window.
    fn steps(log: &mut StepLog, t: &mut f64, h: f64, steps: usize) -> bool {
        let mut hopeless = false;
        for _ in 0..steps {
            log.attempt(*t, h).unwrap();
            *t += h;
            hopeless |= log.hopeless(*t);
        }
        hopeless
    }

    #[test]
    fn the_pace_is_judged_over_windows_of_one_percent_of_the_budget() {
        // 10 s in at most 200 000 steps: windows of 2000.
        let s = Settings::new(10.0, 0.1)
            .unwrap()
            .max_steps(200_000)
            .unwrap();
        let mut log = StepLog::new(&s);
        let mut t = 0.0;
        // 1 ms steps reach 10 s in 10 000 steps.
        assert!(!steps(&mut log, &mut t, 1e-3, 4000));
        // A short burst of tiny steps inside a window is not the pace.
        assert!(!steps(&mut log, &mut t, 1e-9, 500));
        assert!(!steps(&mut log, &mut t, 1e-3, 1500));
        // A whole window of 1 µs steps would need ~10⁷ more.
        assert!(steps(&mut log, &mut t, 1e-6, 2000));
        // A pace that just fits is not hopeless: 150 000 steps to the end
        // of a budget of 200 000.
        let mut log = StepLog::new(&s);
        let mut t = 0.0;
        assert!(!steps(&mut log, &mut t, 10.0 / 150_000.0, 10_000));
    }

    #[test]
    fn the_nearest_barrier_is_the_nearest_relative_to_its_width() {
        // z1 is 0.01 from a barrier of width 2 (0.5 %), z3 0.04 from one of
        // width 10 (0.4 %).
        let p = Pressed::nearest(
            &[0.99, 5.0, -4.96],
            &[Some((1.0, 1.0)), None, Some((5.0, 5.0))],
            3.0,
            true,
        )
        .unwrap();
        assert_eq!(p.step, 3);
        assert!((p.margin() - 0.04).abs() < 1e-15 && (p.relative() - 0.004).abs() < 1e-15);
        assert_eq!(Pressed::nearest(&[0.5], &[None], 0.0, true), None);
    }
}
