//! Closed-loop simulation: a [`StrictFeedback`] plant driven by a
//! [`Controller`] tracking a [`Signal`], integrated with fixed-step RK4 or
//! adaptive Dormand–Prince 5(4) (FSAL, PI step control, dense output).
//!
//! * Both integrate over a span [t0, t1] and never step across its end:
//!   the whole horizon in continuous control, each interval of constant u
//!   under a zero-order hold.
//! * A step whose evaluation of the law fails (a stage outside the barrier,
//!   a singular g_i, an overflow) is rejected and retried smaller; when the
//!   step size collapses the run stops with a typed [`SimError`] and the
//!   trajectory up to that point ([`SimFailure`]).
//! * A run pressed against a barrier (a zᵢ within 1 % of its width of a
//!   bound, the law's u acting unsaturated) whose steps shrink until the
//!   run cannot finish stops early with [`SimError::StalledAtBarrier`],
//!   the barriers read from [`Controller::barriers`].
//! * A switched law (one whose [`Controller::switching_function`] is
//!   `Some`) is integrated up to each switch with every stage on the old
//!   branch (Dormand–Prince locates the crossing on its dense output and
//!   shortens the step to land just before it; both methods then close the
//!   gap with RK4 steps found by bisection), then crossed with one Euler
//!   step of at most 1e-9·max(1, t). Every sample is the solution at its
//!   own time, also inside that approach.
//! * [`simulate_on`] runs the loop through a [`Rig`] (zero-order hold,
//!   saturation, disturbances, noise); [`Sweep`] runs many in parallel.
//! * The initial state is validated before anything else.
//!
//! ```
//! use blf_runtime::prelude::*;
//! use blf_runtime::signal::{constant, sine};
//! use blf_runtime::sim::{Settings, simulate};
//!
//! #[blf_controller]
//! pub mod ex1 {
//!     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
//!     pub fn g1(_x1: f64) -> f64 { 1.0 }
//!     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
//!     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
//! }
//!
//! let law = ex1::Unified::new(Gains::new([1.0, 1.0])?, Bounds::new(0.46, 0.06)?);
//! let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
//! let run = simulate(&ex1::Plant, &law, &yd, [-0.14, 1.5], &Settings::new(5.0, 0.01)?)
//!     .map_err(|f| f.error)?;
//! assert_eq!(run.len(), 501);
//! assert!(run.z1().all(|z| -0.46 < z && z < 0.06));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use core::fmt;
use core::marker::PhantomData;

use nalgebra::SVector;

use crate::error_kinds::ControlError;
use crate::law::{Controller, Output, StrictFeedback};
use crate::reference::Reference;
use crate::scalar::Scalar;
use crate::signal::Signal;
use crate::trajectory::Trajectory;

mod adaptive;
mod dopri5;
mod integrator;
mod rig;
mod rk4;
mod shard;
mod step_control;
mod sweep;
mod switching;
#[cfg(test)]
mod testing;

pub use adaptive::{AdaptiveFailure, AdaptiveTrajectory, simulate_adaptive, simulate_adaptive_on};
pub use rig::{Disturbance, MeasurementPolicy, Rig};
pub use shard::{Shard, ShardError};
use step_control::{Pressed, Stage, at_instant};
pub use sweep::{AdaptiveOutcome, Case, Row, Sweep, grid, sweep, write_csv};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classical 4th-order Runge–Kutta with a fixed step (shortened so that
    /// it divides the way to each sample and, under a hold, to each hold
    /// instant; halved locally where the law or the plant fails).
    Rk4 {
        /// The step size.
        step: f64,
    },
    /// Dormand–Prince 5(4) with PI step-size control and dense output
    /// (under a hold restarted at each hold instant, the step size carried).
    DormandPrince {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
        /// Largest step.
        h_max: f64,
    },
}

/// What a simulation does: horizon, sampling and method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    t_end: f64,
    sample_dt: f64,
    method: Method,
    h_min: f64,
    max_steps: usize,
}

fn positive(name: &'static str, value: f64) -> Result<f64, SimError> {
    crate::params::positive(name, value).map_err(|_| SimError::InvalidSetting { name, value })
}

impl Settings {
    /// Simulate 0 ≤ t ≤ `t_end`, sampled every `sample_dt`, with
    /// Dormand–Prince at rtol = 1e-9, atol = 1e-12.
    pub fn new(t_end: f64, sample_dt: f64) -> Result<Self, SimError> {
        let t_end = positive("t_end", t_end)?;
        let sample_dt = positive("sample_dt", sample_dt)?;
        if sample_dt > t_end {
            return Err(SimError::OutOfRange {
                name: "sample_dt",
                value: sample_dt,
                rule: "sample_dt <= t_end: one sample interval at most the whole run",
            });
        }
        Ok(Settings {
            t_end,
            sample_dt,
            method: Method::DormandPrince {
                rtol: 1e-9,
                atol: 1e-12,
                h_max: sample_dt.max(t_end / 100.0),
            },
            h_min: 1e-14 * t_end,
            max_steps: 10_000_000,
        })
    }

    /// Dormand–Prince with these tolerances (the largest step stays the default).
    pub fn dormand_prince(mut self, rtol: f64, atol: f64) -> Result<Self, SimError> {
        let rtol = positive("rtol", rtol)?;
        let atol = positive("atol", atol)?;
        let h_max = match self.method {
            Method::DormandPrince { h_max, .. } => h_max,
            Method::Rk4 { .. } => self.sample_dt.max(self.t_end / 100.0),
        };
        self.method = Method::DormandPrince { rtol, atol, h_max };
        Ok(self)
    }

    /// Dormand–Prince with a largest step `h_max`.
    pub fn max_step(mut self, h_max: f64) -> Result<Self, SimError> {
        let h_max = positive("h_max", h_max)?;
        if let Method::DormandPrince { h_max: h, .. } = &mut self.method {
            *h = h_max;
        }
        Ok(self)
    }

    /// Fixed-step RK4.
    pub fn rk4(mut self, step: f64) -> Result<Self, SimError> {
        self.method = Method::Rk4 {
            step: positive("step", step)?,
        };
        Ok(self)
    }

    /// The step size below which a run is declared collapsed (default 1e-14·t_end).
    pub fn min_step(mut self, h_min: f64) -> Result<Self, SimError> {
        self.h_min = positive("h_min", h_min)?;
        Ok(self)
    }

    /// At most this many steps (accepted and rejected); default 10⁷.
    pub fn max_steps(mut self, max_steps: usize) -> Result<Self, SimError> {
        if max_steps == 0 {
            return Err(SimError::InvalidSetting {
                name: "max_steps",
                value: 0.0,
            });
        }
        self.max_steps = max_steps;
        Ok(self)
    }

    /// The horizon.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// The sample interval.
    pub fn sample_dt(&self) -> f64 {
        self.sample_dt
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The sample times 0, dt, 2dt, …, t_end (t_end always included).
    pub fn sample_times(&self) -> impl Iterator<Item = f64> + '_ {
        let n = (self.t_end / self.sample_dt).round() as usize;
        let n = if (n as f64) * self.sample_dt < self.t_end * (1.0 - 1e-12) {
            n + 1
        } else {
            n
        };
        (0..=n).map(move |k| {
            if k == n {
                self.t_end
            } else {
                k as f64 * self.sample_dt
            }
        })
    }
}

/// Why a simulation stopped early (or could not start).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// A setting is not finite or out of range.
    InvalidSetting {
        /// Which setting.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A setting outside its range, with the rule it breaks.
    OutOfRange {
        /// Which setting.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        rule: &'static str,
    },
    /// The law cannot be evaluated at the initial state (e.g. z1(0) outside (−ka, kb)).
    InitialState(ControlError),
    /// The trajectory reached the barrier: the law failed with z1 outside
    /// (−ka, kb) and no smaller step avoids it.
    BarrierCrossed {
        /// Time of the last good sample of the solver.
        t: f64,
        /// The offending tracking error.
        z1: f64,
    },
    /// The trajectory reached the barrier of an error z_step of
    /// `barrier(...)`: the law failed with z_step outside its bounds and no
    /// smaller step avoids it.
    StepBarrierCrossed {
        /// Time of the last good sample of the solver.
        t: f64,
        /// 1-based step i of z_i.
        step: usize,
        /// The offending error z_i.
        z: f64,
    },
    /// The run stalled against a barrier: z_step pressed against one of its
    /// bounds (within 1 % of the barrier's width), which the law resists
    /// with an ever stiffer loop, so that the steps shrank until the rest
    /// of the run would need more than `Settings::max_steps` of them (or
    /// below the smallest step). Reported as soon as the pace of the last
    /// steps says so (windows of 1 % of `max_steps`), not when the budget
    /// is spent.
    StalledAtBarrier {
        /// Time reached.
        t: f64,
        /// 1-based step i of z_i.
        step: usize,
        /// z_i there.
        z: f64,
        /// Its barrier is (−ka, kb).
        ka: f64,
        /// See `ka`.
        kb: f64,
        /// How far z_i is from the nearer bound (> 0: still inside).
        margin: f64,
        /// The u acting on the plant there.
        u: f64,
        /// The step size last tried.
        h: f64,
    },
    /// On a rig with noise, the measured state was outside the barrier of
    /// z_step while the plant was inside it, and the rig's
    /// [`MeasurementPolicy`] is `Stop`.
    MeasurementOutsideBarrier {
        /// The sample instant.
        t: f64,
        /// 1-based step i of z_i.
        step: usize,
        /// z_i of the measured state, outside its barrier.
        measured: f64,
        /// z_i of the plant's state, inside it (NaN if the law refused the
        /// true state for another reason).
        actual: f64,
    },
    /// A state became NaN or infinite.
    NonFiniteState {
        /// Time of the last good solver state.
        t: f64,
    },
    /// The law kept failing with the step already at its minimum.
    StepSizeCollapse {
        /// Time of the last good solver state.
        t: f64,
        /// The step size reached.
        h: f64,
        /// The law's last error.
        cause: ControlError,
    },
    /// The law (or the plant's vector field) failed at an instant where no
    /// smaller step helps: a sample or a hold instant.
    LawFailed {
        /// The instant.
        t: f64,
        /// The law's error.
        cause: ControlError,
    },
    /// The integrator could not keep the steps before a switch of a
    /// switched law on one branch (the law's switching function changes
    /// sign too erratically to locate).
    SwitchNotCrossed {
        /// Time of the last good solver state.
        t: f64,
    },
    /// More steps than `Settings::max_steps`, with what the last steps
    /// looked like (see the `Display` text for the diagnosis).
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The step size last tried.
        h: f64,
        /// How many of the last 64 steps were rejected.
        recent_rejections: u32,
        /// The law's error at the last rejection by the law, if it was the
        /// law and not the error control that rejected it.
        cause: Option<ControlError>,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::InvalidSetting { name, value } => {
                write!(
                    f,
                    "simulation setting {name} must be finite and > 0, got {value}"
                )
            }
            SimError::OutOfRange { name, value, rule } => {
                write!(
                    f,
                    "simulation setting {name} = {value} is out of range: {rule}"
                )
            }
            SimError::InitialState(e) => write!(f, "invalid initial state: {e}"),
            SimError::BarrierCrossed { t, z1 } => {
                let t = Time(*t);
                write!(f, "the barrier was crossed after t = {t}: z1 = {z1}")
            }
            SimError::StepBarrierCrossed { t, step, z } => {
                let t = Time(*t);
                write!(
                    f,
                    "the barrier of z{step} was crossed after t = {t}: z{step} = {z}"
                )
            }
            SimError::MeasurementOutsideBarrier {
                t,
                step,
                measured,
                actual,
            } => write!(
                f,
                "at t = {} the measured state left the barrier of z{step} (measured z{step} = {measured}) while the plant was inside it (z{step} = {actual}): measurement noise, not the plant; Rig::on_measurement_outside chooses what to do then (stop, hold the last u, or saturate the measurement)",
                Time(*t)
            ),
            SimError::StalledAtBarrier {
                t,
                step,
                z,
                ka,
                kb,
                margin,
                u,
                h,
            } => {
                let bound = if z + ka < kb - z { -ka } else { *kb };
                let t = Time(*t);
                write!(
                    f,
                    "the run stalled against the barrier of z{step} at t = {t}: z{step} = {z} is {margin:e} from its bound {bound} (the barrier is (-{ka}, {kb})), |u| = {}, and the steps have shrunk to {h:e} s, too small to finish the run. The law holds z{step} off its bound only with an ever stiffer loop: likely the plant differs from the model the law was designed on (another mass, gain or load), or the gains are too low for that difference; check the model, raise the gains, or adapt the unknown parameter (adapt(...))",
                    u.abs()
                )
            }
            SimError::NonFiniteState { t } => {
                let t = Time(*t);
                write!(f, "the state became non-finite after t = {t}")
            }
            SimError::StepSizeCollapse { t, h, cause } => {
                let t = Time(*t);
                write!(f, "step size collapsed to {h:e} at t = {t}: {cause}")
            }
            SimError::LawFailed { t, cause } => write!(f, "at t = {}: {cause}", Time(*t)),
            SimError::SwitchNotCrossed { t } => write!(
                f,
                "could not step up to a switch of the law after t = {} on one branch",
                Time(*t)
            ),
            SimError::TooManySteps {
                t,
                h,
                recent_rejections,
                cause,
            } => {
                write!(
                    f,
                    "too many steps; stopped at t = {} with steps of {h:e} s, ",
                    Time(*t)
                )?;
                match (recent_rejections, cause) {
                    (0, _) => write!(
                        f,
                        "all of the last 64 accepted: the horizon needs more steps of this size than max_steps allows (raise it, or loosen the tolerances)"
                    ),
                    (r, Some(ControlError::OutsideBarrier { z1, ka, kb })) => write!(
                        f,
                        "{r} of the last 64 rejected, the last because a stage left the barrier (z1 = {z1} outside (-{ka}, {kb})): the trajectory is pressed against the barrier"
                    ),
                    (r, Some(ControlError::OutsideStepBarrier { step, z, ka, kb })) => write!(
                        f,
                        "{r} of the last 64 rejected, the last because a stage left the barrier of z{step} (z{step} = {z} outside (-{ka}, {kb})): the trajectory is pressed against it"
                    ),
                    (r, Some(cause)) => write!(
                        f,
                        "{r} of the last 64 rejected, the last because the law failed: {cause}"
                    ),
                    (r, None) => write!(
                        f,
                        "{r} of the last 64 rejected by the error control: the dynamics are too fast or stiff for these tolerances"
                    ),
                }
            }
        }
    }
}

impl std::error::Error for SimError {}

/// A time as the messages write it: to 12 significant digits, so that
/// 3·0.006 reads 0.018, not 0.018000000000000002 (the field keeps the
/// value as it is), with an exponent below 1e-4.
struct Time(f64);

impl fmt::Display for Time {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let rounded: f64 = format!("{:.11e}", self.0).parse().unwrap_or(self.0);
        // Plain decimals where they are short, exponents where they are not.
        if rounded == 0.0 || !rounded.is_finite() || (1e-4..1e15).contains(&rounded.abs()) {
            write!(f, "{rounded}")
        } else {
            write!(f, "{rounded:e}")
        }
    }
}

/// A run that stopped early: the error and everything sampled before it.
#[derive(Clone, PartialEq)]
pub struct SimFailure<const N: usize> {
    /// Why the run stopped.
    pub error: SimError,
    /// The samples up to the failure.
    pub trajectory: Trajectory<N>,
}

/// Brief: the error and how much was kept, not every sample.
impl<const N: usize> fmt::Debug for SimFailure<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SimFailure")
            .field("error", &self.error)
            .field("samples", &self.trajectory.len())
            .field("last_t", &self.trajectory.t().last())
            .finish()
    }
}

impl<const N: usize> fmt::Display for SimFailure<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({} samples kept)", self.error, self.trajectory.len())
    }
}

impl<const N: usize> std::error::Error for SimFailure<N> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

type V<const N: usize> = SVector<f64, N>;

/// Instants closer than this to `t` are one (k·ts against a sample time or
/// t_end, a delay against 0 or ts): 0.15 and 3·0.05 = 0.15000000000000002.
fn instant(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

/// A law in f64 or f32 seen from the f64 simulator: an f32 law gets the
/// state and reference rounded to f32, as on an f32 controller board, and
/// its outputs widened (for f64 both are the identity).
struct InF64<'a, C, L> {
    law: &'a C,
    scalar: PhantomData<L>,
}

impl<const N: usize, C: Controller<N, L>, L: Scalar> Controller<N> for InF64<'_, C, L> {
    fn control(&self, x: &[f64; N], r: &Reference<N>) -> Result<Output<N>, ControlError> {
        let out = self.law.control(&x.map(L::from_f64), &r.cast())?;
        Ok(Output {
            u: out.u.to_f64(),
            z: out.z.map(L::to_f64),
            alpha: out.alpha.map(L::to_f64),
            v: out.v.to_f64(),
            v_dot: out.v_dot.to_f64(),
        })
    }

    fn control_input(&self, x: &[f64; N], r: &Reference<N>) -> Result<f64, ControlError> {
        self.law
            .control_input(&x.map(L::from_f64), &r.cast())
            .map(L::to_f64)
    }

    fn switching_function(&self, x: &[f64; N], r: &Reference<N>) -> Option<f64> {
        self.law
            .switching_function(&x.map(L::from_f64), &r.cast())
            .map(L::to_f64)
    }

    fn barriers(&self, r: &Reference<N>) -> [Option<(f64, f64)>; N] {
        self.law
            .barriers(&r.cast())
            .map(|b| b.map(|(a, b)| (a.to_f64(), b.to_f64())))
    }
}

/// The closed loop ẋ = F(x, u(x, y_d(t))), or between two hold instants
/// ẋ = F(x, u) with the held u.
struct ClosedLoop<'a, P, C, S, const N: usize> {
    plant: &'a P,
    law: &'a C,
    reference: &'a S,
    rig: &'a Rig<N>,
    /// Under a hold: the u acting on the plant (the law is not evaluated
    /// between instants, so nothing switches there).
    held: Option<f64>,
}

impl<P, C, S, const N: usize> ClosedLoop<'_, P, C, S, N> {
    fn output(&self, t: f64, x: &V<N>) -> Result<(Reference<N>, Output<N>), ControlError>
    where
        C: Controller<N>,
        S: Signal,
    {
        let (x, r) = self.point(t, x);
        self.law.control(&x, &r).map(|out| (r, out))
    }

    /// The law's arguments at (t, x): the state as an array, the reference.
    fn point(&self, t: f64, x: &V<N>) -> ([f64; N], Reference<N>)
    where
        S: Signal,
    {
        ((*x).into(), self.reference.at::<N>(t))
    }

    /// The loop between two hold instants, with `u` held.
    fn holding(&self, u: f64) -> Self {
        ClosedLoop {
            held: Some(u),
            ..*self
        }
    }

    /// ẋ = F(x, u) + d(t, x) for a given u.
    fn field(&self, t: f64, x: &V<N>, u: f64) -> Result<V<N>, Stage>
    where
        P: StrictFeedback<N>,
    {
        let xa: [f64; N] = (*x).into();
        let mut dx = V::<N>::from(self.plant.vector_field(&xa, u));
        if let Some(d) = &self.rig.disturbance {
            dx += V::<N>::from(d(t, &xa));
        }
        if dx.iter().all(|v| v.is_finite()) {
            Ok(dx)
        } else {
            Err(Stage::Law(ControlError::NonFiniteResult {
                quantity: "dx/dt",
            }))
        }
    }
}

/// What the integrators drive: a closed loop of M states, and how its
/// samples are written.
trait Loop<const M: usize> {
    /// Where the samples go.
    type Record;

    /// The right-hand side ẋ at (t, x).
    fn rhs(&self, t: f64, x: &V<M>) -> Result<V<M>, Stage>;

    /// The law's switching function at (t, x), if it switches.
    fn switching(&self, t: f64, x: &V<M>) -> Option<f64>;

    /// Writes the sample at `t`.
    fn write(&self, t: f64, x: &V<M>, record: &mut Self::Record) -> Result<(), ControlError>;

    /// The law's barrier that the state at (t, x) is nearest to, relative
    /// to its width, with the u acting there; `None` for a law without
    /// barriers or where the law fails.
    fn pressed(&self, t: f64, x: &V<M>) -> Option<Pressed>;

    /// The right-hand side, refused (`Stage::OffSide`) where the switching
    /// function is not on `side` (true: negative): keeps every stage of a
    /// step on one branch of a switched law.
    fn rhs_on(&self, t: f64, x: &V<M>, side: Option<bool>) -> Result<V<M>, Stage> {
        if let Some(negative) = side
            && let Some(v) = self.switching(t, x)
            && (v == 0.0 || (v < 0.0) != negative)
        {
            return Err(Stage::OffSide);
        }
        self.rhs(t, x)
    }
}

impl<P, C, S, const N: usize> Loop<N> for ClosedLoop<'_, P, C, S, N>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    type Record = Trajectory<N>;

    fn rhs(&self, t: f64, x: &V<N>) -> Result<V<N>, Stage> {
        let u = match self.held {
            Some(u) => u,
            // u alone: the samples compute the other outputs.
            None => {
                let (x, r) = self.point(t, x);
                self.rig.saturate(self.law.control_input(&x, &r)?)
            }
        };
        self.field(t, x, u)
    }

    fn switching(&self, t: f64, x: &V<N>) -> Option<f64> {
        if self.held.is_some() {
            return None;
        }
        let (x, r) = self.point(t, x);
        self.law.switching_function(&x, &r)
    }

    /// The law's outputs at the true state, with the u acting on the plant.
    fn write(&self, t: f64, x: &V<N>, record: &mut Trajectory<N>) -> Result<(), ControlError> {
        let (r, mut out) = self.output(t, x)?;
        out.u = self.held.unwrap_or_else(|| self.rig.saturate(out.u));
        record.push(t, (*x).into(), r, out);
        Ok(())
    }

    fn pressed(&self, t: f64, x: &V<N>) -> Option<Pressed> {
        let (r, out) = self.output(t, x).ok()?;
        let u = self.held.unwrap_or_else(|| self.rig.saturate(out.u));
        let free = self.held.is_none() && u == out.u;
        Pressed::nearest(&out.z, &self.law.barriers(&r), u, free)
    }
}

/// Simulates the closed loop from `x0` at t = 0 with continuous control and
/// no actuator limits (the ideal [`Rig`]).
///
/// Returns the samples at `settings.sample_times()`, or the error and the
/// samples taken before it (boxed: a trajectory is large to move around).
pub fn simulate<const N: usize, P, C, S, L>(
    plant: &P,
    law: &C,
    reference: &S,
    x0: [f64; N],
    settings: &Settings,
) -> Result<Trajectory<N>, Box<SimFailure<N>>>
where
    P: StrictFeedback<N>,
    C: Controller<N, L>,
    S: Signal,
    L: Scalar,
{
    simulate_on(plant, law, reference, x0, settings, &Rig::new())
}

/// Simulates the closed loop from `x0` at t = 0 through `rig`: sampled
/// with zero-order hold, saturated, disturbed, with noisy measurements, as
/// the rig says. `plant` need not be the plant the law was designed on
/// (model mismatch: `Plant::new(params)` with other values for a module
/// with `Params`, or the `Plant` of a second module with other constants).
///
/// The recorded u is what reaches the plant (held, rate-limited,
/// saturated); z, α, Vn and V̇n are the law's at the true state. A law that
/// fails at a sample instant (z1 of the measured state outside the barrier,
/// say) ends the run with the matching [`SimError`].
///
/// ```
/// use blf_runtime::prelude::*;
/// use blf_runtime::signal::{constant, sine};
/// use blf_runtime::sim::{Rig, Settings, simulate_on};
///
/// #[blf_controller]
/// pub mod ex1 {
///     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
///     pub fn g1(_x1: f64) -> f64 { 1.0 }
///     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
///     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
/// }
///
/// let law = ex1::Unified::new(Gains::new([1.0, 1.0])?, Bounds::new(0.46, 0.06)?);
/// let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
/// // 1 kHz, ±150 on u.
/// let rig = Rig::new().zoh(1e-3, 0.0)?.saturation(150.0)?;
/// let run = simulate_on(&ex1::Plant, &law, &yd, [-0.14, 1.5], &Settings::new(5.0, 0.01)?, &rig)?;
/// assert!(run.u().all(|u| u.abs() <= 150.0));
/// assert!(run.z1().all(|z| -0.46 < z && z < 0.06));
/// # Ok::<(), blf_runtime::Error>(())
/// ```
pub fn simulate_on<const N: usize, P, C, S, L>(
    plant: &P,
    law: &C,
    reference: &S,
    x0: [f64; N],
    settings: &Settings,
    rig: &Rig<N>,
) -> Result<Trajectory<N>, Box<SimFailure<N>>>
where
    P: StrictFeedback<N>,
    C: Controller<N, L>,
    S: Signal,
    L: Scalar,
{
    simulate_on_into(plant, law, reference, x0, settings, rig, Trajectory::new())
}

/// [`simulate_on`] writing into `buffer`, emptied first, whose memory the
/// run reuses (what a sweep's worker passes from run to run).
pub(crate) fn simulate_on_into<const N: usize, P, C, S, L>(
    plant: &P,
    law: &C,
    reference: &S,
    x0: [f64; N],
    settings: &Settings,
    rig: &Rig<N>,
    buffer: Trajectory<N>,
) -> Result<Trajectory<N>, Box<SimFailure<N>>>
where
    P: StrictFeedback<N>,
    C: Controller<N, L>,
    S: Signal,
    L: Scalar,
{
    let law = InF64 {
        law,
        scalar: PhantomData,
    };
    let sys = ClosedLoop {
        plant,
        law: &law,
        reference,
        rig,
        held: None,
    };
    let mut traj = buffer.reuse(settings.sample_times().count());
    let fail = |error, trajectory| Err(Box::new(SimFailure { error, trajectory }));
    if let Err(e) = rig.validate(settings) {
        return fail(e, traj);
    }
    let x0v = V::<N>::from(x0);
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return fail(
            SimError::InitialState(ControlError::NonFiniteState {
                index: i + 1,
                value: x0[i],
            }),
            traj,
        );
    }
    let mut start = match sys.output(0.0, &x0v) {
        Ok((r, out)) => Some((r, out)),
        Err(e) => return fail(SimError::InitialState(e), traj),
    };
    // Under a hold the first sample is written by the first interval.
    if rig.hold.is_none()
        && let Some((r, mut out)) = start.take()
    {
        out.u = rig.saturate(out.u);
        traj.push(0.0, x0, r, out);
    }
    let mut rec = Recorder {
        times: settings.sample_times().skip(traj.len()).collect(),
        next: 0,
        traj: &mut traj,
    };
    let result = match rig.hold {
        Some(hold) => rig::run(&sys, x0v, hold, settings, &mut rec),
        None => integrator::continuous(&sys, x0v, settings, &mut rec),
    };
    match result {
        Ok(()) => Ok(traj),
        Err(error) => fail(error, traj),
    }
}

/// The sample times still to be written and the record they go to.
struct Recorder<'a, R> {
    times: Vec<f64>,
    next: usize,
    traj: &'a mut R,
}

impl<R> Recorder<'_, R> {
    /// The next sample time to write.
    fn peek(&self) -> Option<f64> {
        self.times.get(self.next).copied()
    }

    /// Writes the sample at `t` with state `x`; a failure of the law there
    /// ends the run.
    fn record<const M: usize, L: Loop<M, Record = R>>(
        &mut self,
        sys: &L,
        t: f64,
        x: &V<M>,
    ) -> Result<(), SimError> {
        if !x.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFiniteState { t });
        }
        sys.write(t, x, self.traj).map_err(|e| at_instant(t, e))?;
        self.next += 1;
        Ok(())
    }

    /// The next sample time, if it lies before the instant of `t1` (inside
    /// a span that ends there).
    fn next_before(&self, t1: f64) -> Option<f64> {
        self.peek().filter(|&ts| ts < t1 - instant(t1))
    }

    /// Writes the samples a step to `t` passes inside a span that ends at
    /// `t1`: those up to `t`, none on t1's instant (the next span's, or the
    /// run's end).
    fn record_step<const M: usize, L: Loop<M, Record = R>>(
        &mut self,
        sys: &L,
        t: f64,
        t1: f64,
        state: impl FnMut(f64) -> Result<V<M>, SimError>,
    ) -> Result<(), SimError> {
        let end = t1 - instant(t1);
        self.record_until(sys, t.min(end), t < end, state)
    }

    /// Writes every sample left, at the run's final state `x`.
    fn finish<const M: usize, L: Loop<M, Record = R>>(
        &mut self,
        sys: &L,
        x: &V<M>,
    ) -> Result<(), SimError> {
        self.record_until(sys, f64::INFINITY, true, |_| Ok(*x))
    }

    /// Writes every pending sample up to `t_end` (inclusive), each with the
    /// state `state(ts)` of the segment that covers it: every sample is the
    /// solution at its own time, never a neighbour's.
    fn record_through<const M: usize, L: Loop<M, Record = R>>(
        &mut self,
        sys: &L,
        t_end: f64,
        state: impl FnMut(f64) -> Result<V<M>, SimError>,
    ) -> Result<(), SimError> {
        self.record_until(sys, t_end, true, state)
    }

    /// [`record_through`](Self::record_through), with `t_end` itself
    /// written only if `inclusive`.
    fn record_until<const M: usize, L: Loop<M, Record = R>>(
        &mut self,
        sys: &L,
        t_end: f64,
        inclusive: bool,
        mut state: impl FnMut(f64) -> Result<V<M>, SimError>,
    ) -> Result<(), SimError> {
        while let Some(ts) = self.peek() {
            if ts > t_end || (ts == t_end && !inclusive) {
                break;
            }
            let x = state(ts)?;
            self.record(sys, ts, &x)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::testing::Zero;
    use super::*;
    use crate::params::{Bounds, Gains};

    /// ẋ1 = x2, ẋ2 = u with u = −2x1 − 3x2 + (a switchable offset): a
    /// linear closed loop with a known solution.
    struct Linear;

    impl StrictFeedback<2> for Linear {
        fn f(&self, _x: &[f64; 2]) -> [f64; 2] {
            [0.0, 0.0]
        }
        fn g(&self, _x: &[f64; 2]) -> [f64; 2] {
            [1.0, 1.0]
        }
    }

    struct Pd {
        switched: bool,
    }

    impl Controller<2> for Pd {
        fn control(&self, x: &[f64; 2], r: &Reference<2>) -> Result<Output<2>, ControlError> {
            let z1 = x[0] - r.yd();
            if z1.abs() > 10.0 {
                return Err(ControlError::OutsideBarrier {
                    z1,
                    ka: 10.0,
                    kb: 10.0,
                });
            }
            // Switched: an extra push of −1 while z1 > 0 (a discontinuous law).
            let push = if self.switched && z1 > 0.0 { -1.0 } else { 0.0 };
            let u = -2.0 * x[0] - 3.0 * x[1] + push;
            Ok(Output {
                u,
                z: [z1, x[1]],
                alpha: [0.0, u],
                v: 0.5 * (x[0] * x[0] + x[1] * x[1]),
                v_dot: 0.0,
            })
        }

        fn switching_function(&self, x: &[f64; 2], r: &Reference<2>) -> Option<f64> {
            self.switched.then(|| x[0] - r.yd())
        }
    }

    /// x(t) for ẍ + 3ẋ + 2x = 0, x(0) = 1, ẋ(0) = 0: 2e^(−t) − e^(−2t).
    fn exact(t: f64) -> [f64; 2] {
        [
            2.0 * (-t).exp() - (-2.0 * t).exp(),
            -2.0 * (-t).exp() + 2.0 * (-2.0 * t).exp(),
        ]
    }

    #[test]
    fn both_methods_match_the_closed_form() {
        let s = Settings::new(5.0, 0.05).unwrap();
        for (settings, tol) in [
            (s.rk4(1e-3).unwrap(), 1e-12),
            (s.dormand_prince(1e-11, 1e-13).unwrap(), 1e-10),
        ] {
            let run = simulate(
                &Linear,
                &Pd { switched: false },
                &Zero,
                [1.0, 0.0],
                &settings,
            )
            .unwrap();
            assert_eq!(run.len(), 101);
            for (t, x) in run.t().iter().zip(run.x()) {
                let e = exact(*t);
                assert!(
                    (x[0] - e[0]).abs() < tol && (x[1] - e[1]).abs() < tol,
                    "{settings:?} t = {t}: {x:?} vs {e:?}"
                );
            }
            assert_eq!(*run.t().last().unwrap(), 5.0);
        }
    }

    #[test]
    fn dense_output_is_accurate_between_steps() {
        // Large steps, dense samples: the interpolant carries the accuracy.
        let s = Settings::new(4.0, 0.01)
            .unwrap()
            .dormand_prince(1e-10, 1e-12)
            .unwrap()
            .max_step(1.0)
            .unwrap();
        let run = simulate(&Linear, &Pd { switched: false }, &Zero, [1.0, 0.0], &s).unwrap();
        let worst = run
            .t()
            .iter()
            .zip(run.x())
            .map(|(t, x)| (x[0] - exact(*t)[0]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-8, "dense output error {worst:e}");
    }

    #[test]
    fn switched_law_is_integrated_to_the_switch() {
        // With the switch located, DP at tight tolerance agrees with a fine RK4.
        let s = Settings::new(3.0, 0.1).unwrap();
        let law = Pd { switched: true };
        let dp = simulate(
            &Linear,
            &law,
            &Zero,
            [1.0, 0.0],
            &s.dormand_prince(1e-11, 1e-13).unwrap(),
        )
        .unwrap();
        let rk = simulate(&Linear, &law, &Zero, [1.0, 0.0], &s.rk4(1e-4).unwrap()).unwrap();
        let rk_fine = simulate(&Linear, &law, &Zero, [1.0, 0.0], &s.rk4(2e-5).unwrap()).unwrap();
        for ((a, b), c) in dp.x().iter().zip(rk.x()).zip(rk_fine.x()) {
            assert!((b[0] - c[0]).abs() < 1e-11, "RK4 converged: {b:?} vs {c:?}");
            assert!(
                (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9,
                "{a:?} vs {b:?}"
            );
        }
        // And the switch does happen (z1 changes sign).
        assert!(dp.z1().any(|z| z < 0.0) && dp.z1().any(|z| z > 0.0));
    }

    /// The switched PD loop has a closed form: x = −1/2 + 3e^(−t) − 3/2·e^(−2t)
    /// until x = 0 at t* = −ln((3 − √6)/3), then x = v·(e^(−2τ) − e^(−τ))·… with
    /// τ = t − t*; at t = 3, x = −0.08886536613539224, ẋ = 0.05577781898045692
    /// (evaluated at 30 digits). Stepping blindly across the switch is off by
    /// about 1e-5 at these step sizes.
    #[test]
    fn switched_law_matches_its_closed_form() {
        let exact = [-0.08886536613539224, 0.05577781898045692];
        let s = Settings::new(3.0, 0.1).unwrap();
        let law = Pd { switched: true };
        for settings in [
            s.rk4(1e-3).unwrap(),
            s.rk4(1e-4).unwrap(),
            s.dormand_prince(1e-12, 1e-14).unwrap(),
        ] {
            let run = simulate(&Linear, &law, &Zero, [1.0, 0.0], &settings).unwrap();
            let x = run.x().last().unwrap();
            assert!(
                (x[0] - exact[0]).abs() < 1e-11 && (x[1] - exact[1]).abs() < 1e-11,
                "{settings:?}: {x:?} vs {exact:?}"
            );
        }
    }

    #[test]
    fn messages_write_times_to_12_digits() {
        let e = SimError::BarrierCrossed {
            t: 3.0 * 0.006,
            z1: 0.061,
        };
        assert_eq!(
            e.to_string(),
            "the barrier was crossed after t = 0.018: z1 = 0.061"
        );
        let e = SimError::LawFailed {
            t: 0.19962163819213652,
            cause: ControlError::NoMovingBounds,
        };
        assert!(e.to_string().starts_with("at t = 0.199621638192: "), "{e}");
        assert_eq!(Time(f64::INFINITY).to_string(), "inf");
        assert_eq!(Time(1e-300).to_string(), "1e-300");
    }

    #[test]
    fn initial_state_is_validated() {
        let s = Settings::new(1.0, 0.1).unwrap();
        let f = simulate(&Linear, &Pd { switched: false }, &Zero, [11.0, 0.0], &s).unwrap_err();
        assert!(matches!(
            f.error,
            SimError::InitialState(ControlError::OutsideBarrier { .. })
        ));
        assert!(f.trajectory.is_empty());
        let f = simulate(&Linear, &Pd { switched: false }, &Zero, [f64::NAN, 0.0], &s).unwrap_err();
        assert!(matches!(
            f.error,
            SimError::InitialState(ControlError::NonFiniteState { index: 1, .. })
        ));
    }

    /// ẋ1 = x1² + u·0 + x2, with u unable to hold it: escapes.
    struct Escape;
    impl StrictFeedback<2> for Escape {
        fn f(&self, x: &[f64; 2]) -> [f64; 2] {
            [x[0] * x[0], 0.0]
        }
        fn g(&self, _x: &[f64; 2]) -> [f64; 2] {
            [1.0, 1.0]
        }
    }

    struct Passive {
        bounds: Bounds,
    }
    impl Controller<2> for Passive {
        fn control(&self, x: &[f64; 2], r: &Reference<2>) -> Result<Output<2>, ControlError> {
            let z1 = x[0] - r.yd();
            if !self.bounds.contains(z1) {
                return Err(ControlError::OutsideBarrier {
                    z1,
                    ka: self.bounds.ka(),
                    kb: self.bounds.kb(),
                });
            }
            Ok(Output {
                u: 0.0,
                z: [z1, 0.0],
                alpha: [0.0; 2],
                v: 0.0,
                v_dot: 0.0,
            })
        }
    }

    #[test]
    fn barrier_crossing_stops_with_the_partial_trajectory() {
        let law = Passive {
            bounds: Bounds::new(1.0, 1.0).unwrap(),
        };
        for s in [
            Settings::new(10.0, 0.1).unwrap(),
            Settings::new(10.0, 0.1).unwrap().rk4(0.01).unwrap(),
        ] {
            let f = simulate(&Escape, &law, &Zero, [0.5, 0.0], &s).unwrap_err();
            // x1 = 0.5/(1 − 0.5t) reaches 1 at t = 1.
            assert!(
                matches!(f.error, SimError::BarrierCrossed { t, .. } if (t - 1.0).abs() < 0.11),
                "{:?}",
                f.error
            );
            assert!(f.trajectory.len() >= 10 && f.trajectory.t().iter().all(|&t| t <= 1.0));
            assert!(f.to_string().contains("barrier"));
        }
    }

    struct Blowup;
    impl StrictFeedback<2> for Blowup {
        fn f(&self, x: &[f64; 2]) -> [f64; 2] {
            [0.0, x[1] * x[1] * x[1]]
        }
        fn g(&self, _x: &[f64; 2]) -> [f64; 2] {
            [0.0, 1.0]
        }
    }

    #[test]
    fn non_finite_state_and_step_collapse() {
        let law = Passive {
            bounds: Bounds::new(1.0, 1.0).unwrap(),
        };
        // ẋ2 = x2³ blows up at t = 1/(2·x2(0)²) = 0.5: the step collapses there.
        let s = Settings::new(2.0, 0.1).unwrap();
        let f = simulate(&Blowup, &law, &Zero, [0.0, 1.0], &s).unwrap_err();
        assert!(
            matches!(f.error, SimError::StepSizeCollapse { t, .. } | SimError::NonFiniteState { t } if (t - 0.5).abs() < 0.01),
            "{:?}",
            f.error
        );
        // A fixed RK4 step overflows to a non-finite state.
        let f = simulate(&Blowup, &law, &Zero, [0.0, 1.0], &s.rk4(0.05).unwrap()).unwrap_err();
        assert!(
            matches!(
                f.error,
                SimError::NonFiniteState { .. } | SimError::StepSizeCollapse { .. }
            ),
            "{:?}",
            f.error
        );
        assert!(!f.trajectory.is_empty());
    }

    #[test]
    fn too_many_steps_says_why() {
        // A budget of 5 accepted steps cannot cover the horizon.
        let s = Settings::new(5.0, 0.5).unwrap().max_steps(5).unwrap();
        let f = simulate(&Linear, &Pd { switched: false }, &Zero, [1.0, 0.0], &s).unwrap_err();
        assert!(
            matches!(
                f.error,
                SimError::TooManySteps {
                    recent_rejections: 0,
                    cause: None,
                    ..
                }
            ),
            "{:?}",
            f.error
        );
        assert!(f.to_string().contains("max_steps"), "{f}");
        // Pressed against the barrier: the stages keep leaving it. x1 → 1
        // at t = 1 under the escape; a budget that ends in the rejections.
        let law = Passive {
            bounds: Bounds::new(1.0, 1.0).unwrap(),
        };
        let found = (20..400).find_map(|max| {
            let s = Settings::new(2.0, 0.1).unwrap().max_steps(max).unwrap();
            match simulate(&Escape, &law, &Zero, [0.5, 0.0], &s)
                .unwrap_err()
                .error
            {
                e @ SimError::TooManySteps {
                    cause: Some(ControlError::OutsideBarrier { .. }),
                    ..
                } => Some(e),
                _ => None,
            }
        });
        let e = found.expect("a run stopped while stages left the barrier");
        assert!(e.to_string().contains("pressed against the barrier"), "{e}");
    }

    #[test]
    fn settings_are_validated() {
        assert!(matches!(
            Settings::new(0.0, 0.1),
            Err(SimError::InvalidSetting { name: "t_end", .. })
        ));
        assert!(matches!(
            Settings::new(1.0, f64::NAN),
            Err(SimError::InvalidSetting {
                name: "sample_dt",
                ..
            })
        ));
        // The value and the rule, not "must be > 0" of a positive value.
        let e = Settings::new(1.0, 5.0).unwrap_err();
        assert!(
            matches!(e, SimError::OutOfRange { name: "sample_dt", value, .. } if value == 5.0),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "simulation setting sample_dt = 5 is out of range: sample_dt <= t_end: one sample interval at most the whole run"
        );
        let s = Settings::new(1.0, 0.1).unwrap();
        assert!(matches!(
            s.rk4(-1.0),
            Err(SimError::InvalidSetting { name: "step", .. })
        ));
        assert!(matches!(
            s.dormand_prince(0.0, 1e-9),
            Err(SimError::InvalidSetting { name: "rtol", .. })
        ));
        assert!(matches!(
            s.dormand_prince(1e-6, f64::INFINITY),
            Err(SimError::InvalidSetting { name: "atol", .. })
        ));
        assert!(matches!(
            s.max_step(0.0),
            Err(SimError::InvalidSetting { name: "h_max", .. })
        ));
        assert!(matches!(
            s.min_step(-1.0),
            Err(SimError::InvalidSetting { name: "h_min", .. })
        ));
        assert!(matches!(
            s.max_steps(0),
            Err(SimError::InvalidSetting {
                name: "max_steps",
                ..
            })
        ));
        let times: Vec<f64> = Settings::new(1.0, 0.3).unwrap().sample_times().collect();
        assert_eq!(times.len(), 5);
        assert_eq!(*times.last().unwrap(), 1.0);
        let _ = Gains::new([1.0]).unwrap();
    }
}
