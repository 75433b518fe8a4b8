//! Adaptive laws in closed loop: the plant's state x and the law's
//! estimate θ̂ integrated together, ẋ = F(x, u), θ̂′ = Γτ, by the same
//! integrators (and the same switch handling) as the static laws.

use core::fmt;

use super::rig::{Measurement, Rig, Sampled, run_held, sample};
use super::step_control::{Pressed, Stage, at_instant};
use super::{Loop, Recorder, Settings, SimError, V, integrator};
use crate::error_kinds::ControlError;
use crate::law::{AdaptiveController, AdaptiveOutput, AugmentedState, Output, StrictFeedback};
use crate::reference::Reference;
use crate::signal::Signal;
use crate::trajectory::Trajectory;

/// Samples of an adaptive run: the [`Trajectory`] of the plant (state,
/// reference, the law's u, z, α, V₁ + Σzᵢ²/2 and V̇) and, at each sample,
/// the estimate θ̂ and its rate θ̂′.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AdaptiveTrajectory<const N: usize, const Q: usize> {
    trajectory: Trajectory<N>,
    theta_hat: Vec<[f64; Q]>,
    theta_hat_dot: Vec<[f64; Q]>,
}

impl<const N: usize, const Q: usize> AdaptiveTrajectory<N, Q> {
    /// The plant's samples (for metrics, CSV and plots).
    pub fn trajectory(&self) -> &Trajectory<N> {
        &self.trajectory
    }

    /// θ̂ at each sample, in the order of `adapt(...)`.
    pub fn theta_hat(&self) -> &[[f64; Q]] {
        &self.theta_hat
    }

    /// θ̂′ = Γτ at each sample.
    pub fn theta_hat_dot(&self) -> &[[f64; Q]] {
        &self.theta_hat_dot
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.theta_hat.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.theta_hat.is_empty()
    }

    fn push(
        &mut self,
        t: f64,
        x: [f64; N],
        theta_hat: [f64; Q],
        r: Reference<N>,
        out: AdaptiveOutput<N, Q>,
    ) {
        let AdaptiveOutput {
            u,
            z,
            alpha,
            v,
            v_dot,
            theta_hat_dot,
        } = out;
        self.trajectory.push(
            t,
            x,
            r,
            Output {
                u,
                z,
                alpha,
                v,
                v_dot,
            },
        );
        self.theta_hat.push(theta_hat);
        self.theta_hat_dot.push(theta_hat_dot);
    }
}

/// An adaptive run that stopped early: the error and everything sampled
/// before it.
#[derive(Clone, PartialEq)]
pub struct AdaptiveFailure<const N: usize, const Q: usize> {
    /// Why the run stopped.
    pub error: SimError,
    /// The samples up to the failure.
    pub trajectory: AdaptiveTrajectory<N, Q>,
}

impl<const N: usize, const Q: usize> fmt::Debug for AdaptiveFailure<N, Q> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("AdaptiveFailure")
            .field("error", &self.error)
            .field("samples", &self.trajectory.len())
            .finish()
    }
}

impl<const N: usize, const Q: usize> fmt::Display for AdaptiveFailure<N, Q> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({} samples kept)", self.error, self.trajectory.len())
    }
}

impl<const N: usize, const Q: usize> std::error::Error for AdaptiveFailure<N, Q> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.error)
    }
}

/// The loop [ẋ; θ̂′] = [F(x, u(x, θ̂, y_d(t))); Γτ(x, θ̂, y_d(t))], or on a
/// rig between two samples [ẋ; θ̂′] = [F(x, u) + d(t, x); 0] with u held
/// (θ̂ steps at the samples).
struct AdaptiveLoop<'a, P, C, S, const N: usize, const Q: usize> {
    plant: &'a P,
    law: &'a C,
    reference: &'a S,
    rig: Option<&'a Rig<N>>,
    held: Option<f64>,
}

impl<P, C, S, const N: usize, const Q: usize> AdaptiveLoop<'_, P, C, S, N, Q>
where
    C: AdaptiveController<N, Q>,
    S: Signal,
{
    fn split<const M: usize>(y: &V<M>) -> ([f64; N], [f64; Q]) {
        (
            core::array::from_fn(|i| y[i]),
            core::array::from_fn(|q| y[N + q]),
        )
    }

    fn output<const M: usize>(
        &self,
        t: f64,
        y: &V<M>,
    ) -> Result<(Reference<N>, AdaptiveOutput<N, Q>), ControlError> {
        let r = self.reference.at::<N>(t);
        let (x, theta_hat) = Self::split(y);
        self.law.control(&x, &theta_hat, &r).map(|out| (r, out))
    }
}

impl<P, C, S, const N: usize, const Q: usize, const M: usize> Loop<M>
    for AdaptiveLoop<'_, P, C, S, N, Q>
where
    P: StrictFeedback<N>,
    C: AdaptiveController<N, Q>,
    S: Signal,
{
    type Record = AdaptiveTrajectory<N, Q>;

    fn rhs(&self, t: f64, y: &V<M>) -> Result<V<M>, Stage> {
        let (x, _) = Self::split(y);
        let (u, rate) = match self.held {
            Some(u) => (u, [0.0; Q]),
            None => {
                let (_, out) = self.output(t, y)?;
                (out.u, out.theta_hat_dot)
            }
        };
        let mut dx = self.plant.vector_field(&x, u);
        if let Some(d) = self.rig.and_then(|r| r.disturbance.as_ref()) {
            for (dx, d) in dx.iter_mut().zip(d(t, &x)) {
                *dx += d;
            }
        }
        let dy = V::<M>::from_fn(|i, _| if i < N { dx[i] } else { rate[i - N] });
        if dy.iter().all(|v| v.is_finite()) {
            Ok(dy)
        } else {
            Err(Stage::Law(ControlError::NonFiniteResult {
                quantity: "dx/dt",
            }))
        }
    }

    fn switching(&self, t: f64, y: &V<M>) -> Option<f64> {
        if self.held.is_some() {
            return None;
        }
        let (x, _) = Self::split(y);
        self.law.switching_function(&x, &self.reference.at::<N>(t))
    }

    /// The law's outputs at the true state and estimate, with the u acting
    /// on the plant on a rig (and θ̂′ the law's rate there).
    fn write(
        &self,
        t: f64,
        y: &V<M>,
        record: &mut AdaptiveTrajectory<N, Q>,
    ) -> Result<(), ControlError> {
        let (r, mut out) = self.output(t, y)?;
        if let Some(u) = self.held {
            out.u = u;
        }
        let (x, theta_hat) = Self::split(y);
        record.push(t, x, theta_hat, r, out);
        Ok(())
    }

    fn pressed(&self, t: f64, y: &V<M>) -> Option<Pressed> {
        let (r, out) = self.output(t, y).ok()?;
        let u = self.held.unwrap_or(out.u);
        Pressed::nearest(&out.z, &self.law.barriers(&r), u, self.held.is_none())
    }
}

/// Simulates an adaptive law in closed loop from x(0) = `x0` and
/// θ̂(0) = `theta_hat0`, integrating [x; θ̂] together (continuous control,
/// no actuator limits). `plant` carries the true parameters; the law never
/// reads the unknown ones. M = N + Q is inferred from the law.
///
/// ```
/// use blf_runtime::prelude::*;
/// use blf_runtime::signal::constant;
/// use blf_runtime::sim::{Settings, simulate_adaptive};
///
/// // ẋ1 = x2, ẋ2 = d + u with an unknown constant load d.
/// #[blf_controller(adapt(d))]
/// pub mod cart {
///     pub struct Params { pub d: f64 }
///     pub fn f1(_x1: f64, _p: &Params) -> f64 { 0.0 }
///     pub fn g1(_x1: f64, _p: &Params) -> f64 { 1.0 }
///     pub fn f2(_x1: f64, _x2: f64, p: &Params) -> f64 { p.d }
///     pub fn g2(_x1: f64, _x2: f64, _p: &Params) -> f64 { 1.0 }
/// }
///
/// let truth = cart::Params { d: 2.0 };
/// let law = cart::Unified::new(Gains::new([1.0, 2.0])?, Bounds::new(0.5, 0.5)?, truth, Adaptation::new([4.0])?);
/// let run = simulate_adaptive(&cart::Plant::new(truth), &law, &constant(0.1), [0.0, 0.0], [0.0], &Settings::new(30.0, 0.1)?)?;
/// let d_hat = run.theta_hat().last().unwrap()[0];
/// assert!((d_hat - 2.0).abs() < 1e-3, "{d_hat}");
/// assert!(run.trajectory().z1().all(|z| z.abs() < 0.5));
/// # Ok::<(), blf_runtime::Error>(())
/// ```
pub fn simulate_adaptive<const N: usize, const Q: usize, const M: usize, P, C, S>(
    plant: &P,
    law: &C,
    reference: &S,
    x0: [f64; N],
    theta_hat0: [f64; Q],
    settings: &Settings,
) -> Result<AdaptiveTrajectory<N, Q>, Box<AdaptiveFailure<N, Q>>>
where
    P: StrictFeedback<N>,
    C: AdaptiveController<N, Q> + AugmentedState<M>,
    S: Signal,
{
    const { assert!(M == N + Q, "AugmentedState<M> needs M = N + Q") };
    let sys = AdaptiveLoop {
        plant,
        law,
        reference,
        rig: None,
        held: None,
    };
    run_continuous::<N, Q, M, P, C, S>(&sys, x0, theta_hat0, settings)
}

/// An empty record for the run's samples.
fn record<const N: usize, const Q: usize>(settings: &Settings) -> AdaptiveTrajectory<N, Q> {
    let n = settings.sample_times().count();
    AdaptiveTrajectory {
        trajectory: Trajectory::with_capacity(n),
        theta_hat: Vec::with_capacity(n),
        theta_hat_dot: Vec::with_capacity(n),
    }
}

/// [x(0); θ̂(0)], or the initial state's error.
fn initial<const N: usize, const Q: usize, const M: usize>(
    x0: [f64; N],
    theta_hat0: [f64; Q],
) -> Result<V<M>, SimError> {
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        let e = ControlError::NonFiniteState {
            index: i + 1,
            value: x0[i],
        };
        return Err(SimError::InitialState(e));
    }
    Ok(V::<M>::from_fn(|i, _| {
        if i < N { x0[i] } else { theta_hat0[i - N] }
    }))
}

/// Simulates an adaptive law through `rig` as firmware runs it: at each
/// sample t_k the law sees the (noisy) state and its estimate θ̂_k, its
/// (rate-limited, saturated) u is held from t_k + delay on, and the
/// estimate steps once, θ̂_(k+1) = θ̂_k + ts·θ̂′_k (the law's
/// [`adaptation_step`](AdaptiveController::adaptation_step): the
/// generated laws' `Adaptation::step`, clamped into its box), held until
/// the next sample. Disturbances act on the plant as in
/// [`simulate_on`](super::simulate_on); a measurement outside a barrier
/// the plant is inside follows the rig's
/// [`MeasurementPolicy`](super::MeasurementPolicy) (`HoldLast` also
/// holds the estimate). Without [`Rig::zoh`] it is
/// [`simulate_adaptive`] with the rig's disturbance; saturation and noise
/// need a hold. M = N + Q is inferred from the law.
///
/// The recorded θ̂ at a sample is the estimate the law used there; the
/// recorded θ̂′ is the law's rate at the true state.
///
/// ```
/// use blf_runtime::prelude::*;
/// use blf_runtime::signal::constant;
/// use blf_runtime::sim::{Rig, Settings, simulate_adaptive_on};
///
/// // ẋ1 = x2, ẋ2 = d + u with an unknown constant load d, at 1 kHz, |u| ≤ 5.
/// #[blf_controller(adapt(d))]
/// pub mod cart {
///     pub struct Params { pub d: f64 }
///     pub fn f1(_x1: f64, _p: &Params) -> f64 { 0.0 }
///     pub fn g1(_x1: f64, _p: &Params) -> f64 { 1.0 }
///     pub fn f2(_x1: f64, _x2: f64, p: &Params) -> f64 { p.d }
///     pub fn g2(_x1: f64, _x2: f64, _p: &Params) -> f64 { 1.0 }
/// }
///
/// let truth = cart::Params { d: 2.0 };
/// let law = cart::Unified::new(Gains::new([1.0, 2.0])?, Bounds::new(0.5, 0.5)?, truth, Adaptation::new([4.0])?);
/// let rig = Rig::new().zoh(1e-3, 0.0)?.saturation(5.0)?;
/// let run = simulate_adaptive_on(&cart::Plant::new(truth), &law, &constant(0.1), [0.0, 0.0], [0.0], &Settings::new(30.0, 0.1)?, &rig)?;
/// let d_hat = run.theta_hat().last().unwrap()[0];
/// assert!((d_hat - 2.0).abs() < 1e-2, "{d_hat}");
/// assert!(run.trajectory().z1().all(|z| z.abs() < 0.5));
/// # Ok::<(), blf_runtime::Error>(())
/// ```
pub fn simulate_adaptive_on<const N: usize, const Q: usize, const M: usize, P, C, S>(
    plant: &P,
    law: &C,
    reference: &S,
    x0: [f64; N],
    theta_hat0: [f64; Q],
    settings: &Settings,
    rig: &Rig<N>,
) -> Result<AdaptiveTrajectory<N, Q>, Box<AdaptiveFailure<N, Q>>>
where
    P: StrictFeedback<N>,
    C: AdaptiveController<N, Q> + AugmentedState<M>,
    S: Signal,
{
    const { assert!(M == N + Q, "AugmentedState<M> needs M = N + Q") };
    let Some(hold) = rig.hold else {
        if let Some(u_max) = rig.u_max() {
            let rule = "an adaptive law on a rig with saturation needs zoh(ts, delay)";
            let error = SimError::OutOfRange {
                name: "u_max",
                value: u_max,
                rule,
            };
            return Err(Box::new(AdaptiveFailure {
                error,
                trajectory: AdaptiveTrajectory::default(),
            }));
        }
        // Continuous control: the loop of `simulate_adaptive`, disturbed.
        let sys = AdaptiveLoop {
            plant,
            law,
            reference,
            rig: Some(rig),
            held: None,
        };
        return run_continuous::<N, Q, M, P, C, S>(&sys, x0, theta_hat0, settings);
    };
    let sys = |held| AdaptiveLoop {
        plant,
        law,
        reference,
        rig: Some(rig),
        held,
    };
    let mut traj = record::<N, Q>(settings);
    let fail = |error, trajectory| Err(Box::new(AdaptiveFailure { error, trajectory }));
    let y0 = match rig
        .validate(settings)
        .and_then(|()| initial::<N, Q, M>(x0, theta_hat0))
    {
        Ok(y0) => y0,
        Err(e) => return fail(e, traj),
    };
    let mut noise = Measurement::new(rig);
    // The estimate for the next hold, set by each sample.
    let next = core::cell::Cell::new(theta_hat0);
    let command = |tk: f64, y: &V<M>, previous: f64| -> Result<f64, SimError> {
        let (truth, theta_hat) = AdaptiveLoop::<P, C, S, N, Q>::split(y);
        let measured = noise.measure(truth);
        let r = reference.at::<N>(tk);
        let eval = |m: &[f64; N]| law.control(m, &theta_hat, &r);
        Ok(match sample(rig, tk, (truth, measured), eval)? {
            Sampled::Fresh(out) => {
                let stepped = law
                    .adaptation_step(&theta_hat, &out.theta_hat_dot, hold.ts)
                    .map_err(|_| {
                        at_instant(
                            tk,
                            ControlError::NonFiniteResult {
                                quantity: "theta_hat",
                            },
                        )
                    })?;
                next.set(stepped);
                rig.actuate(out.u, previous, hold.ts)
            }
            Sampled::Hold => {
                next.set(theta_hat);
                previous
            }
        })
    };
    let after_hold = |y: &mut V<M>| {
        for (q, v) in next.get().into_iter().enumerate() {
            y[N + q] = v;
        }
    };
    let mut rec = Recorder {
        times: settings.sample_times().collect(),
        next: 0,
        traj: &mut traj,
    };
    match run_held(
        hold,
        settings,
        y0,
        &mut rec,
        command,
        |u| sys(Some(u)),
        after_hold,
    ) {
        Ok(()) => Ok(traj),
        Err(error) => fail(error, traj),
    }
}

/// The continuous run of `sys` from [x(0); θ̂(0)] (`simulate_adaptive`,
/// and `simulate_adaptive_on` without a hold).
fn run_continuous<const N: usize, const Q: usize, const M: usize, P, C, S>(
    sys: &AdaptiveLoop<'_, P, C, S, N, Q>,
    x0: [f64; N],
    theta_hat0: [f64; Q],
    settings: &Settings,
) -> Result<AdaptiveTrajectory<N, Q>, Box<AdaptiveFailure<N, Q>>>
where
    P: StrictFeedback<N>,
    C: AdaptiveController<N, Q>,
    S: Signal,
{
    let mut traj = record::<N, Q>(settings);
    let fail = |error, trajectory| Err(Box::new(AdaptiveFailure { error, trajectory }));
    let y0 = match initial::<N, Q, M>(x0, theta_hat0) {
        Ok(y0) => y0,
        Err(e) => return fail(e, traj),
    };
    if let Err(e) = Loop::<M>::write(sys, 0.0, &y0, &mut traj) {
        return fail(SimError::InitialState(e), traj);
    }
    let mut rec = Recorder {
        times: settings.sample_times().skip(1).collect(),
        next: 0,
        traj: &mut traj,
    };
    match integrator::continuous(sys, y0, settings, &mut rec) {
        Ok(()) => Ok(traj),
        Err(error) => fail(error, traj),
    }
}
