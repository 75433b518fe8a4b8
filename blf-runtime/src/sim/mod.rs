//! Closed-loop simulation: a [`StrictFeedback`] plant driven by a
//! [`Controller`] tracking a [`Signal`], integrated with fixed-step RK4 or
//! adaptive Dormand–Prince 5(4) (FSAL, PI step control, dense output).
//!
//! * A step whose evaluation of the law fails (a stage outside the barrier,
//!   a singular g_i, an overflow) is rejected and retried smaller; when the
//!   step size collapses the run stops with a typed [`SimError`] and the
//!   trajectory up to that point ([`SimFailure`]).
//! * A switched law (one whose [`Controller::switching_function`] is
//!   `Some`) is integrated up to each switch exactly: the crossing is located
//!   on the dense output and the step is shortened to land on it.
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

use crate::error::ControlError;
use crate::law::{Controller, Output, StrictFeedback};
use crate::reference::Reference;
use crate::scalar::Scalar;
use crate::signal::Signal;
use crate::trajectory::Trajectory;

mod rig;
mod sweep;
pub use rig::{Disturbance, Rig};
pub use sweep::{Case, Sweep, grid};

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classical 4th-order Runge–Kutta with a fixed step (shortened so that
    /// it divides the sample interval, or under a hold the hold interval;
    /// in continuous control halved locally where the law fails).
    Rk4 {
        /// The step size.
        step: f64,
    },
    /// Dormand–Prince 5(4) with PI step-size control and dense output.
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
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::InvalidSetting { name, value })
    }
}

impl Settings {
    /// Simulate 0 ≤ t ≤ `t_end`, sampled every `sample_dt`, with
    /// Dormand–Prince at rtol = 1e-9, atol = 1e-12.
    pub fn new(t_end: f64, sample_dt: f64) -> Result<Self, SimError> {
        let t_end = positive("t_end", t_end)?;
        let sample_dt = positive("sample_dt", sample_dt)?;
        if sample_dt > t_end {
            return Err(SimError::InvalidSetting {
                name: "sample_dt (> t_end)",
                value: sample_dt,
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
                write!(f, "the barrier was crossed after t = {t}: z1 = {z1}")
            }
            SimError::NonFiniteState { t } => {
                write!(f, "the state became non-finite after t = {t}")
            }
            SimError::StepSizeCollapse { t, h, cause } => {
                write!(f, "step size collapsed to {h:e} at t = {t}: {cause}")
            }
            SimError::LawFailed { t, cause } => write!(f, "at t = {t}: {cause}"),
            SimError::TooManySteps {
                t,
                h,
                recent_rejections,
                cause,
            } => {
                write!(
                    f,
                    "too many steps; stopped at t = {t} with steps of {h:e} s, "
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
            .field("last_t", &self.trajectory.t.last())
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

/// Internal marker: a stage left the branch it must stay on (never returned to users).
const OFF_SIDE: ControlError = ControlError::NonFiniteResult {
    quantity: "stage across a switch",
};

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

    fn switching_function(&self, x: &[f64; N], r: &Reference<N>) -> Option<f64> {
        self.law
            .switching_function(&x.map(L::from_f64), &r.cast())
            .map(L::to_f64)
    }
}

/// The closed loop ẋ = F(x, u(x, y_d(t))).
struct ClosedLoop<'a, P, C, S, const N: usize> {
    plant: &'a P,
    law: &'a C,
    reference: &'a S,
    rig: &'a Rig<N>,
}

impl<P, C, S, const N: usize> ClosedLoop<'_, P, C, S, N> {
    fn output(&self, t: f64, x: &V<N>) -> Result<(Reference<N>, Output<N>), ControlError>
    where
        C: Controller<N>,
        S: Signal,
    {
        let r = self.reference.at::<N>(t);
        let x: [f64; N] = (*x).into();
        self.law.control(&x, &r).map(|out| (r, out))
    }

    fn rhs(&self, t: f64, x: &V<N>) -> Result<V<N>, ControlError>
    where
        P: StrictFeedback<N>,
        C: Controller<N>,
        S: Signal,
    {
        let (_, out) = self.output(t, x)?;
        self.field(t, x, self.rig.saturate(out.u))
    }

    /// ẋ = F(x, u) + d(t, x) for a given u.
    fn field(&self, t: f64, x: &V<N>, u: f64) -> Result<V<N>, ControlError>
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
            Err(ControlError::NonFiniteResult { quantity: "dx/dt" })
        }
    }

    /// The right-hand side, refused (`OFF_SIDE`) where the switching
    /// function is not on `side` (true: negative): keeps every stage of a
    /// step on one branch of a switched law.
    fn rhs_on(&self, t: f64, x: &V<N>, side: Option<bool>) -> Result<V<N>, ControlError>
    where
        P: StrictFeedback<N>,
        C: Controller<N>,
        S: Signal,
    {
        if let Some(negative) = side
            && let Some(v) = self.switching(t, x)
            && (v == 0.0 || (v < 0.0) != negative)
        {
            return Err(OFF_SIDE);
        }
        self.rhs(t, x)
    }

    fn switching(&self, t: f64, x: &V<N>) -> Option<f64>
    where
        C: Controller<N>,
        S: Signal,
    {
        let r = self.reference.at::<N>(t);
        let x: [f64; N] = (*x).into();
        self.law.switching_function(&x, &r)
    }
}

/// Counts steps against `Settings::max_steps` and remembers the last 64
/// outcomes, so that running out of steps can say why.
struct StepLog {
    max: usize,
    taken: usize,
    /// Bit k set: the (k+1)-th last step was rejected.
    rejected: u64,
    cause: Option<ControlError>,
}

impl StepLog {
    fn new(settings: &Settings) -> Self {
        StepLog {
            max: settings.max_steps,
            taken: 0,
            rejected: 0,
            cause: None,
        }
    }

    /// One more step of size `h` from `t`, if the budget allows.
    fn attempt(&mut self, t: f64, h: f64) -> Result<(), SimError> {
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

    fn accept(&mut self) {
        self.rejected <<= 1;
    }

    /// Rejected by the law (`Some`) or by the error control (`None`).
    fn reject(&mut self, cause: Option<ControlError>) {
        self.rejected = (self.rejected << 1) | 1;
        if cause.is_some() {
            self.cause = cause;
        }
    }
}

/// Maps a failure of the law (or the plant) at one instant, with no step
/// size involved (a sample, a hold instant), to the run's error.
fn at_instant(t: f64, cause: ControlError) -> SimError {
    match cause {
        ControlError::OutsideBarrier { z1, .. } => SimError::BarrierCrossed { t, z1 },
        ControlError::NonFiniteState { .. } => SimError::NonFiniteState { t },
        cause => SimError::LawFailed { t, cause },
    }
}

/// Maps a law failure at the minimum step to the run's error.
fn collapse(t: f64, h: f64, cause: ControlError) -> SimError {
    match cause {
        ControlError::OutsideBarrier { z1, .. } => SimError::BarrierCrossed { t, z1 },
        ControlError::NonFiniteState { .. } => SimError::NonFiniteState { t },
        cause => SimError::StepSizeCollapse { t, h, cause },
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
/// (model mismatch: pass the `Plant` of a second module with other
/// constants).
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
    let law = InF64 {
        law,
        scalar: PhantomData,
    };
    let sys = ClosedLoop {
        plant,
        law: &law,
        reference,
        rig,
    };
    let mut traj = Trajectory::new();
    let capacity = settings.sample_times().count();
    traj.t.reserve(capacity);
    traj.x.reserve(capacity);
    traj.reference.reserve(capacity);
    traj.out.reserve(capacity);
    let fail = |error, trajectory| Err(Box::new(SimFailure { error, trajectory }));
    if let Err(e) = rig.validate() {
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
        u_held: None,
    };
    let result = match (rig.hold, settings.method) {
        (Some(hold), _) => rig::run(&sys, x0v, hold, settings, &mut rec),
        (None, Method::Rk4 { step }) => rk4(&sys, x0v, step, settings, &mut rec),
        (None, Method::DormandPrince { rtol, atol, h_max }) => {
            dopri(&sys, x0v, rtol, atol, h_max, settings, &mut rec)
        }
    };
    match result {
        Ok(()) => Ok(traj),
        Err(error) => fail(error, traj),
    }
}

/// The sample times still to be written and the trajectory they go to.
struct Recorder<'a, const N: usize> {
    times: Vec<f64>,
    next: usize,
    traj: &'a mut Trajectory<N>,
    /// Under a hold: the u acting on the plant (else the law's, saturated).
    u_held: Option<f64>,
}

impl<const N: usize> Recorder<'_, N> {
    /// The next sample time to write.
    fn peek(&self) -> Option<f64> {
        self.times.get(self.next).copied()
    }

    /// Writes the sample at `t` with state `x`; a failure of the law there
    /// ends the run.
    fn record<P, C, S>(
        &mut self,
        sys: &ClosedLoop<'_, P, C, S, N>,
        t: f64,
        x: &V<N>,
    ) -> Result<(), SimError>
    where
        C: Controller<N>,
        S: Signal,
    {
        if !x.iter().all(|v| v.is_finite()) {
            return Err(SimError::NonFiniteState { t });
        }
        let (r, mut out) = sys.output(t, x).map_err(|e| at_instant(t, e))?;
        out.u = match self.u_held {
            Some(u) => u,
            None => sys.rig.saturate(out.u),
        };
        self.traj.push(t, (*x).into(), r, out);
        self.next += 1;
        Ok(())
    }

    /// Writes every pending sample up to `t_end` (inclusive), each with the
    /// state `state(ts)` of the segment that covers it: every sample is the
    /// solution at its own time, never a neighbour's.
    fn record_through<P, C, S>(
        &mut self,
        sys: &ClosedLoop<'_, P, C, S, N>,
        t_end: f64,
        state: impl FnMut(f64) -> Result<V<N>, SimError>,
    ) -> Result<(), SimError>
    where
        C: Controller<N>,
        S: Signal,
    {
        self.record_until(sys, t_end, true, state)
    }

    /// [`record_through`](Self::record_through), with `t_end` itself
    /// written only if `inclusive`.
    fn record_until<P, C, S>(
        &mut self,
        sys: &ClosedLoop<'_, P, C, S, N>,
        t_end: f64,
        inclusive: bool,
        mut state: impl FnMut(f64) -> Result<V<N>, SimError>,
    ) -> Result<(), SimError>
    where
        C: Controller<N>,
        S: Signal,
    {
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

fn rk4_step<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    t: f64,
    x: &V<N>,
    h: f64,
) -> Result<V<N>, ControlError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    rk4_field(&|t, x| sys.rhs(t, x), t, x, h)
}

fn rk4_step_on<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    t: f64,
    x: &V<N>,
    h: f64,
    side: Option<bool>,
) -> Result<V<N>, ControlError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    let next = rk4_field(&|t, x| sys.rhs_on(t, x, side), t, x, h)?;
    if side.is_some() && sys.rhs_on(t + h, &next, side).is_err() {
        return Err(OFF_SIDE);
    }
    Ok(next)
}

/// One classical RK4 step of ẋ = `field`(t, x).
fn rk4_field<const N: usize>(
    field: &impl Fn(f64, &V<N>) -> Result<V<N>, ControlError>,
    t: f64,
    x: &V<N>,
    h: f64,
) -> Result<V<N>, ControlError> {
    let k1 = field(t, x)?;
    let k2 = field(t + 0.5 * h, &(x + k1 * (0.5 * h)))?;
    let k3 = field(t + 0.5 * h, &(x + k2 * (0.5 * h)))?;
    let k4 = field(t + h, &(x + k3 * h))?;
    let next = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    if next.iter().all(|v| v.is_finite()) {
        Ok(next)
    } else {
        Err(ControlError::NonFiniteState {
            index: 0,
            value: f64::NAN,
        })
    }
}

/// Sign change of the switching function strictly inside a step.
fn crosses(s0: Option<f64>, s1: Option<f64>) -> bool {
    matches!((s0, s1), (Some(a), Some(b)) if a != 0.0 && b != 0.0 && (a < 0.0) != (b < 0.0))
}

/// Integrates up to a switching surface from the old side (`negative`:
/// the switching function is negative there) with RK4 steps whose every
/// stage stays on the old side: the longest such step (bisection within
/// `room`) leaves a gap of O(h²) to the surface, the next one O(h⁴), and
/// so on until the gap is negligible. The samples it passes are
/// re-integrated from the start of their step.
fn approach<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    mut t: f64,
    mut x: V<N>,
    negative: bool,
    mut room: f64,
    rec: &mut Recorder<'_, N>,
    log: &mut StepLog,
) -> Result<(f64, V<N>), SimError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    for _ in 0..8 {
        let (mut lo, mut hi) = (0.0, room);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            log.attempt(t, mid)?;
            if rk4_step_on(sys, t, &x, mid, Some(negative)).is_ok() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        match rk4_step_on(sys, t, &x, lo, Some(negative)) {
            Ok(next) if lo > 0.0 => {
                let t_next = t + lo;
                rec.record_through(sys, t_next, |ts| {
                    if ts >= t_next {
                        return Ok(next);
                    }
                    // A shorter step from the same start stays on the old
                    // side in practice; if not, the plain step is as accurate.
                    rk4_step_on(sys, t, &x, ts - t, Some(negative))
                        .or_else(|_| rk4_step(sys, t, &x, ts - t))
                        .map_err(|e| collapse(t, ts - t, e))
                })?;
                x = next;
                t = t_next;
                room = (2.0 * lo).min(room - lo);
                if lo <= 1e-13 * t.abs().max(1.0) {
                    break;
                }
            }
            _ => break,
        }
    }
    Ok((t, x))
}

/// Steps across a switching surface from a point just before it: explicit
/// Euler steps of growing length ε until the switching function changes
/// sign. The error is ε·|jump of ẋ|, with ε about the distance to the
/// surface over its approach speed (1e-12 or less in practice). ε is capped
/// at 1e-9·max(1, t): a trajectory that only grazes the surface (or creeps
/// along it) is not crossed, and `None` tells the caller to step on.
#[allow(clippy::too_many_arguments)]
fn cross<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    t: f64,
    x: V<N>,
    sign0: bool,
    room: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, N>,
    log: &mut StepLog,
) -> Result<Option<(f64, V<N>)>, SimError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    let dx = sys.rhs(t, &x).map_err(|e| collapse(t, 0.0, e))?;
    let cap = room.min(1e-9 * t.abs().max(1.0));
    let mut eps = settings.h_min.max(1e-15 * t.abs().max(1.0));
    while eps <= cap {
        log.attempt(t, eps)?;
        let xe = x + dx * eps;
        let past = match sys.switching(t + eps, &xe) {
            Some(v) => v == 0.0 || (v < 0.0) != sign0,
            None => true,
        };
        if past {
            // The Euler step is the path: samples on it are exact for it.
            rec.record_through(sys, t + eps, |ts| Ok(x + dx * (ts - t)))?;
            return Ok(Some((t + eps, xe)));
        }
        eps *= 2.0;
    }
    Ok(None)
}

/// A switch ahead within `room`: approach it on the old branch, then cross
/// it (at most up to `horizon`). Returns where the new segment starts and
/// whether the surface was only grazed (then the next step is taken as it
/// comes). Every sample passed on the way is written.
#[allow(clippy::too_many_arguments)]
fn switch_over<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    t: f64,
    x: V<N>,
    negative: bool,
    room: f64,
    horizon: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, N>,
    log: &mut StepLog,
) -> Result<(f64, V<N>, bool), SimError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    let (ta, xa) = approach(sys, t, x, negative, room, rec, log)?;
    Ok(
        match cross(sys, ta, xa, negative, horizon - ta, settings, rec, log)? {
            Some((tc, xc)) => (tc, xc, false),
            None => (ta, xa, true),
        },
    )
}

fn rk4<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    mut x: V<N>,
    step: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, N>,
) -> Result<(), SimError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    let mut t = 0.0;
    let mut log = StepLog::new(settings);
    let mut graze = false;
    while let Some(t_sample) = rec.peek() {
        // Steps that divide the interval exactly, so samples fall on steps.
        let n_sub = ((t_sample - t) / step).ceil().max(1.0);
        let h_nominal = (t_sample - t) / n_sub;
        while t < t_sample {
            let mut h = h_nominal.min(t_sample - t);
            let target = t + h;
            // Shrink locally while the law fails inside the step.
            let next = loop {
                log.attempt(t, h)?;
                match rk4_step(sys, t, &x, h) {
                    Ok(next) => break next,
                    Err(e) if h / 2.0 < settings.h_min => return Err(collapse(t, h, e)),
                    Err(e) => {
                        log.reject(Some(e));
                        h /= 2.0;
                    }
                }
            };
            log.accept();
            let s0 = sys.switching(t, &x);
            let s1 = sys.switching(t + h, &next);
            if crosses(s0, s1) && !graze {
                // Up to the switch with every stage on the old side, then across it.
                let negative = s0.unwrap_or(0.0) < 0.0;
                (t, x, graze) =
                    switch_over(sys, t, x, negative, h, t_sample, settings, rec, &mut log)?;
                continue;
            }
            graze = false;
            x = next;
            t = if h == target - t { target } else { t + h };
        }
        t = t_sample;
        // Unless a switch landed exactly on it and wrote it already.
        if rec.peek() == Some(t_sample) {
            rec.record(sys, t_sample, &x)?;
        }
    }
    Ok(())
}

// Dormand–Prince 5(4) coefficients.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's continuous extension of order 4).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// One accepted Dormand–Prince step and its dense output.
struct Dense<const N: usize> {
    t: f64,
    h: f64,
    r: [V<N>; 5],
}

impl<const N: usize> Dense<N> {
    fn at(&self, t: f64) -> V<N> {
        let th = (t - self.t) / self.h;
        let th1 = 1.0 - th;
        let [r1, r2, r3, r4, r5] = &self.r;
        r1 + (r2 + (r3 + (r4 + r5 * th1) * th) * th1) * th
    }
}

struct DpStep<const N: usize> {
    y: V<N>,
    k7: V<N>,
    err: f64,
    dense: Dense<N>,
}

/// One Dormand–Prince step of ẋ = `field`(t, x) from (t, y) with ẋ(t) = k1.
fn dp_step<const N: usize>(
    field: &impl Fn(f64, &V<N>) -> Result<V<N>, ControlError>,
    t: f64,
    y: &V<N>,
    k1: &V<N>,
    h: f64,
    (rtol, atol): (f64, f64),
) -> Result<DpStep<N>, ControlError> {
    let k2 = field(t + C2 * h, &(y + k1 * (h * A21)))?;
    let k3 = field(t + C3 * h, &(y + (k1 * A31 + k2 * A32) * h))?;
    let k4 = field(t + C4 * h, &(y + (k1 * A41 + k2 * A42 + k3 * A43) * h))?;
    let k5 = field(
        t + C5 * h,
        &(y + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
    )?;
    let k6 = field(
        t + h,
        &(y + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
    )?;
    let y1 = y + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
    if !y1.iter().all(|v| v.is_finite()) {
        return Err(ControlError::NonFiniteState {
            index: 0,
            value: f64::NAN,
        });
    }
    let k7 = field(t + h, &y1)?;
    let e = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    let mut sum = 0.0;
    for i in 0..N {
        let sk = atol + rtol * y[i].abs().max(y1[i].abs());
        sum += (e[i] / sk).powi(2);
    }
    let err = (sum / N as f64).sqrt();
    let ydiff = y1 - y;
    let bspl = k1 * h - ydiff;
    let dense = Dense {
        t,
        h,
        r: [
            *y,
            ydiff,
            bspl,
            ydiff - k7 * h - bspl,
            (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h,
        ],
    };
    Ok(DpStep {
        y: y1,
        k7,
        err,
        dense,
    })
}

fn dopri<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    mut y: V<N>,
    rtol: f64,
    atol: f64,
    h_max: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, N>,
) -> Result<(), SimError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    const SAFE: f64 = 0.9;
    const BETA: f64 = 0.04;
    const EXPO1: f64 = 0.2 - BETA * 0.75;
    let t_end = settings.t_end;
    let mut t = 0.0;
    let mut k1 = sys.rhs(t, &y).map_err(SimError::InitialState)?;
    // Initial step: Hairer's heuristic, h ~ 0.01·|y|/|y'|.
    let scale = |v: &V<N>, y: &V<N>| {
        let mut s = 0.0;
        for i in 0..N {
            s += (v[i] / (atol + rtol * y[i].abs())).powi(2);
        }
        (s / N as f64).sqrt()
    };
    let (d0, d1) = (scale(&y, &y), scale(&k1, &y));
    let mut h = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h = h.min(h_max).min(t_end).max(settings.h_min);
    let mut facold = 1e-4f64;
    let mut log = StepLog::new(settings);
    let mut last_error: Option<ControlError> = None;
    // After a surface was grazed (not crossed), the next step is taken as is.
    let mut graze = false;
    while t < t_end {
        log.attempt(t, h)?;
        if h < settings.h_min {
            return Err(match last_error {
                Some(e) => collapse(t, h, e),
                None => SimError::StepSizeCollapse {
                    t,
                    h,
                    cause: ControlError::NonFiniteResult {
                        quantity: "local error",
                    },
                },
            });
        }
        let h_try = if t + 1.01 * h >= t_end { t_end - t } else { h };
        let step = match dp_step(&|t, x| sys.rhs(t, x), t, &y, &k1, h_try, (rtol, atol)) {
            Ok(s) if s.err.is_finite() => s,
            Ok(_) => {
                log.reject(None);
                h = h_try / 4.0;
                continue;
            }
            Err(e) => {
                // The law failed at a stage: retry smaller.
                log.reject(Some(e));
                last_error = Some(e);
                h = h_try / 4.0;
                continue;
            }
        };
        let fac11 = step.err.powf(EXPO1);
        if step.err > 1.0 {
            log.reject(None);
            h = h_try / (1.0 / 0.2f64).min(fac11 / SAFE);
            continue;
        }
        log.accept();
        // Accepted. A switch inside the step: stop just before it with
        // every stage on the old branch, approach and cross it, restart.
        let s0 = sys.switching(t, &y);
        let s1 = sys.switching(t + h_try, &step.y);
        let mut switch = None;
        let graze_now = std::mem::replace(&mut graze, false);
        let step = if crosses(s0, s1) && !graze_now {
            let negative = s0.unwrap_or(0.0) < 0.0;
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                let tm = t + mid * h_try;
                match sys.switching(tm, &step.dense.at(tm)) {
                    Some(s) if s != 0.0 && (s < 0.0) == negative => lo = mid,
                    _ => hi = mid,
                }
            }
            switch = Some(negative);
            let mut landed = None;
            let mut shrink = 1e-6;
            for _ in 0..20 {
                let h_event = lo * h_try * (1.0 - shrink);
                log.attempt(t, h_event)?;
                if h_event <= settings.h_min {
                    break;
                }
                if let Ok(s) = dp_step(
                    &|t, x| sys.rhs_on(t, x, Some(negative)),
                    t,
                    &y,
                    &k1,
                    h_event,
                    (rtol, atol),
                ) && s.err.is_finite()
                {
                    landed = Some(s);
                    break;
                }
                shrink *= 2.0;
            }
            match landed {
                Some(s) => s,
                None => {
                    // The switch is right at the start: approach and cross it from here.
                    (t, y, graze) =
                        switch_over(sys, t, y, negative, h_try, t_end, settings, rec, &mut log)?;
                    k1 = sys.rhs(t, &y).map_err(|e| collapse(t, h, e))?;
                    continue;
                }
            }
        } else {
            step
        };
        let t_new = if step.dense.h == t_end - t {
            t_end
        } else {
            t + step.dense.h
        };
        rec.record_through(sys, t_new, |ts| {
            Ok(if ts == t_new {
                step.y
            } else {
                step.dense.at(ts)
            })
        })?;
        last_error = None;
        y = step.y;
        k1 = step.k7;
        t = t_new;
        if let Some(negative) = switch
            && t < t_end
        {
            let room = (h_try - step.dense.h).max(settings.h_min);
            (t, y, graze) = switch_over(sys, t, y, negative, room, t_end, settings, rec, &mut log)?;
            // FSAL's k7 is on the old branch: start the new segment afresh.
            k1 = sys.rhs(t, &y).map_err(|e| collapse(t, h, e))?;
        }
        let fac = (fac11 / facold.powf(BETA)).clamp(1.0 / 10.0, 1.0 / 0.2) / SAFE;
        facold = step.err.max(1e-4);
        h = (step.dense.h / fac).min(h_max);
    }
    // Any sample left (rounding at t_end) is taken at the final state.
    while let Some(ts) = rec.peek() {
        rec.record(sys, ts, &y)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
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

    struct Zero;
    impl Signal for Zero {
        fn derivative(&self, _t: f64, _k: usize) -> f64 {
            0.0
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
            for (t, x) in run.t.iter().zip(&run.x) {
                let e = exact(*t);
                assert!(
                    (x[0] - e[0]).abs() < tol && (x[1] - e[1]).abs() < tol,
                    "{settings:?} t = {t}: {x:?} vs {e:?}"
                );
            }
            assert_eq!(*run.t.last().unwrap(), 5.0);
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
            .t
            .iter()
            .zip(&run.x)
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
        for ((a, b), c) in dp.x.iter().zip(&rk.x).zip(&rk_fine.x) {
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
            let x = run.x.last().unwrap();
            assert!(
                (x[0] - exact[0]).abs() < 1e-11 && (x[1] - exact[1]).abs() < 1e-11,
                "{settings:?}: {x:?} vs {exact:?}"
            );
        }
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
            assert!(f.trajectory.len() >= 10 && f.trajectory.t.iter().all(|&t| t <= 1.0));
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
        assert!(matches!(
            Settings::new(1.0, 2.0),
            Err(SimError::InvalidSetting { .. })
        ));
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
