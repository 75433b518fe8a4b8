//! Adaptive laws in closed loop: the plant's state x and the law's
//! estimate θ̂ integrated together, ẋ = F(x, u), θ̂′ = Γτ, by the same
//! integrators (and the same switch handling) as the static laws.

use core::fmt;

use super::step_control::Stage;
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

/// The loop [ẋ; θ̂′] = [F(x, u(x, θ̂, y_d(t))); Γτ(x, θ̂, y_d(t))].
struct AdaptiveLoop<'a, P, C, S, const N: usize, const Q: usize> {
    plant: &'a P,
    law: &'a C,
    reference: &'a S,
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
        let (_, out) = self.output(t, y)?;
        let (x, _) = Self::split(y);
        let dx = self.plant.vector_field(&x, out.u);
        let dy = V::<M>::from_fn(|i, _| {
            if i < N {
                dx[i]
            } else {
                out.theta_hat_dot[i - N]
            }
        });
        if dy.iter().all(|v| v.is_finite()) {
            Ok(dy)
        } else {
            Err(Stage::Law(ControlError::NonFiniteResult {
                quantity: "dx/dt",
            }))
        }
    }

    fn switching(&self, t: f64, y: &V<M>) -> Option<f64> {
        let (x, _) = Self::split(y);
        self.law.switching_function(&x, &self.reference.at::<N>(t))
    }

    fn write(
        &self,
        t: f64,
        y: &V<M>,
        record: &mut AdaptiveTrajectory<N, Q>,
    ) -> Result<(), ControlError> {
        let (r, out) = self.output(t, y)?;
        let (x, theta_hat) = Self::split(y);
        record.push(t, x, theta_hat, r, out);
        Ok(())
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
    };
    let n = settings.sample_times().count();
    let mut traj = AdaptiveTrajectory {
        trajectory: Trajectory::with_capacity(n),
        theta_hat: Vec::with_capacity(n),
        theta_hat_dot: Vec::with_capacity(n),
    };
    let fail = |error, trajectory| Err(Box::new(AdaptiveFailure { error, trajectory }));
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        let e = ControlError::NonFiniteState {
            index: i + 1,
            value: x0[i],
        };
        return fail(SimError::InitialState(e), traj);
    }
    let y0 = V::<M>::from_fn(|i, _| if i < N { x0[i] } else { theta_hat0[i - N] });
    if let Err(e) = Loop::<M>::write(&sys, 0.0, &y0, &mut traj) {
        return fail(SimError::InitialState(e), traj);
    }
    let mut rec = Recorder {
        times: settings.sample_times().skip(1).collect(),
        next: 0,
        traj: &mut traj,
    };
    match integrator::continuous(&sys, y0, settings, &mut rec) {
        Ok(()) => Ok(traj),
        Err(error) => fail(error, traj),
    }
}
