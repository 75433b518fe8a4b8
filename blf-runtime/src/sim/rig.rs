//! What sits between the law and the plant on a real rig ([`Rig`]):
//! sampling with zero-order hold and a computation delay, actuator
//! saturation and rate limit, disturbances on the plant and noise on the
//! measured state. [`simulate_on`](super::simulate_on) runs a law through it.
//!
//! A BLF law's guarantees (the barrier holds, Vn decays) are proved for the
//! continuous, unsaturated, exactly known loop. Sampling, saturation,
//! disturbances, noise and model mismatch each void them: what the
//! simulation shows is then all there is, not a certificate.

use core::fmt;

use super::integrator::Integrator;
use super::step_control::at_instant;
use super::{ClosedLoop, Loop, Recorder, Settings, SimError, V, instant};
use crate::error_kinds::ControlError;
use crate::law::{AdaptiveOutput, Controller, Output, StrictFeedback};
use crate::signal::Signal;
use crate::trajectory::Trajectory;

/// An additive disturbance d(t, x) on the channels ẋ_1..ẋ_N.
pub type Disturbance<const N: usize> = dyn Fn(f64, &[f64; N]) -> [f64; N] + Send + Sync;

/// The loop between law and plant. [`Rig::new`] is the ideal one (what
/// [`simulate`](super::simulate) runs): continuous control, no limits, no
/// disturbance, exact measurement.
///
/// ```
/// use blf_runtime::sim::Rig;
/// // 1 kHz, 0.2 ms computation delay, ±12 V, 5 kV/s, a step load on ẋ2
/// // from t = 2 s, 1e-4 rad of noise on x1.
/// let rig = Rig::<3>::new()
///     .zoh(1e-3, 2e-4)?
///     .saturation(12.0)?
///     .rate_limit(5e3)?
///     .disturbance(|t, _x| [0.0, if t >= 2.0 { -0.5 } else { 0.0 }, 0.0])
///     .noise([1e-4, 0.0, 0.0], 7)?;
/// assert_eq!(rig.hold_interval(), Some(1e-3));
/// # Ok::<(), blf_runtime::sim::SimError>(())
/// ```
pub struct Rig<const N: usize> {
    pub(super) hold: Option<Hold>,
    u_max: Option<f64>,
    rate_max: Option<f64>,
    pub(super) disturbance: Option<Box<Disturbance<N>>>,
    noise: Option<Noise<N>>,
    outside: MeasurementPolicy,
}

/// What the rig does when the noisy measurement of a state is outside a
/// barrier the plant itself is still inside (see
/// [`Rig::on_measurement_outside`]): the choice firmware must make too.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MeasurementPolicy {
    /// Stop the run with [`SimError::MeasurementOutsideBarrier`] (the
    /// default: a law that sees its state outside the barrier has no
    /// answer, and the run says so).
    #[default]
    Stop,
    /// Keep the last output on the actuator for this sample.
    HoldLast,
    /// Move the measured error back to 0.99 of the bound it crossed (z_i
    /// into (−0.99·a_i, 0.99·b_i), by shifting the measured x_i) and
    /// compute u from that.
    Saturate,
}

/// Zero-order hold: the law runs every `ts`, its output reaches the plant
/// `delay` later.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Hold {
    pub(super) ts: f64,
    delay: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Noise<const N: usize> {
    sigma: [f64; N],
    seed: u64,
}

impl<const N: usize> Default for Rig<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> fmt::Debug for Rig<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Rig")
            .field("hold", &self.hold)
            .field("u_max", &self.u_max)
            .field("rate_max", &self.rate_max)
            .field("disturbance", &self.disturbance.as_ref().map(|_| "<fn>"))
            .field("noise", &self.noise)
            .field("outside", &self.outside)
            .finish()
    }
}

fn out_of_range(name: &'static str, value: f64, rule: &'static str) -> SimError {
    SimError::OutOfRange { name, value, rule }
}

impl<const N: usize> Rig<N> {
    /// The ideal loop: continuous control, no limits, exact measurement.
    pub fn new() -> Self {
        Rig {
            hold: None,
            u_max: None,
            rate_max: None,
            disturbance: None,
            noise: None,
            outside: MeasurementPolicy::Stop,
        }
    }

    /// Run the law every `ts` seconds with zero-order hold; its output
    /// reaches the plant `delay` (0 ≤ delay ≤ ts) after the sample it was
    /// computed from. Until the first output arrives the actuator holds 0.
    /// The plant is integrated separately over each interval where u is
    /// constant (never across a change of u).
    pub fn zoh(mut self, ts: f64, delay: f64) -> Result<Self, SimError> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(out_of_range("ts", ts, "finite and > 0"));
        }
        if !(delay.is_finite() && (0.0..=ts).contains(&delay)) {
            return Err(out_of_range("delay", delay, "0 <= delay <= ts"));
        }
        self.hold = Some(Hold { ts, delay });
        Ok(self)
    }

    /// Saturate the actuator: |u| ≤ `u_max`.
    pub fn saturation(mut self, u_max: f64) -> Result<Self, SimError> {
        if !(u_max.is_finite() && u_max > 0.0) {
            return Err(out_of_range("u_max", u_max, "finite and > 0"));
        }
        self.u_max = Some(u_max);
        Ok(self)
    }

    /// Limit the actuator's rate: |u_k − u_(k−1)| ≤ `r_max`·ts from one
    /// hold interval to the next (after [`zoh`](Rig::zoh), which it
    /// needs). Applied before the saturation.
    pub fn rate_limit(mut self, r_max: f64) -> Result<Self, SimError> {
        if !(r_max.is_finite() && r_max > 0.0) {
            return Err(out_of_range("r_max", r_max, "finite and > 0"));
        }
        if self.hold.is_none() {
            return Err(out_of_range(
                "r_max",
                r_max,
                "a rate limit acts per hold interval: call zoh(ts, delay) first",
            ));
        }
        self.rate_max = Some(r_max);
        Ok(self)
    }

    /// Add d(t, x) to the plant's ẋ (a load, a sine, a state-dependent
    /// friction the model lacks). It may jump in t (a step load):
    /// Dormand–Prince shortens its steps there, fixed-step RK4 does not
    /// (its error is then O(step) at the jump).
    pub fn disturbance(
        mut self,
        d: impl Fn(f64, &[f64; N]) -> [f64; N] + Send + Sync + 'static,
    ) -> Self {
        self.disturbance = Some(Box::new(d));
        self
    }

    /// Gaussian noise of standard deviation `sigma[i]` on each measured x_i
    /// fed to the law (not on the plant), drawn afresh at every sample
    /// instant (after [`zoh`](Rig::zoh), which it needs). Reproducible:
    /// the same seed gives the same run.
    pub fn noise(mut self, sigma: [f64; N], seed: u64) -> Result<Self, SimError> {
        if let Some(&s) = sigma.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
            return Err(out_of_range("noise sigma", s, "finite and >= 0"));
        }
        if self.hold.is_none() {
            let s = sigma.iter().copied().fold(0.0, f64::max);
            return Err(out_of_range(
                "noise sigma",
                s,
                "noise is drawn at each sample instant: call zoh(ts, delay) first",
            ));
        }
        self.noise = Some(Noise { sigma, seed });
        Ok(self)
    }

    /// What to do when a noisy measurement is outside a barrier while the
    /// plant is inside it ([`MeasurementPolicy::Stop`] by default). Which
    /// of the two left is decided at each sample by evaluating the law at
    /// the true state too; when the plant itself is outside, the run stops
    /// whatever the policy ([`SimError::BarrierCrossed`] with the plant's
    /// z1, or [`SimError::StepBarrierCrossed`]).
    ///
    /// ```
    /// use blf_runtime::sim::{MeasurementPolicy, Rig};
    /// let rig = Rig::<2>::new()
    ///     .zoh(0.1, 0.0)?
    ///     .noise([0.01, 0.0], 3)?
    ///     .on_measurement_outside(MeasurementPolicy::HoldLast);
    /// assert_eq!(rig.measurement_policy(), MeasurementPolicy::HoldLast);
    /// # Ok::<(), blf_runtime::sim::SimError>(())
    /// ```
    pub fn on_measurement_outside(mut self, policy: MeasurementPolicy) -> Self {
        self.outside = policy;
        self
    }

    /// The policy of [`on_measurement_outside`](Rig::on_measurement_outside).
    pub fn measurement_policy(&self) -> MeasurementPolicy {
        self.outside
    }

    /// The hold interval ts, if the law is sampled.
    pub fn hold_interval(&self) -> Option<f64> {
        self.hold.map(|h| h.ts)
    }

    /// The saturation limit, if any.
    pub fn u_max(&self) -> Option<f64> {
        self.u_max
    }

    /// The rig against the run's settings: a hold interval longer than
    /// the run would sample once and never again. (A rate limit or noise
    /// without a hold is refused where it is written.)
    pub(super) fn validate(&self, settings: &Settings) -> Result<(), SimError> {
        if let Some(hold) = self.hold
            && hold.ts > settings.t_end
        {
            return Err(out_of_range(
                "ts",
                hold.ts,
                "ts <= t_end: a hold interval longer than the run samples the law only at t = 0",
            ));
        }
        Ok(())
    }

    /// The saturated u.
    pub(super) fn saturate(&self, u: f64) -> f64 {
        match self.u_max {
            Some(m) => u.clamp(-m, m),
            None => u,
        }
    }

    /// What reaches the plant for a commanded u, from the previous output.
    pub(super) fn actuate(&self, command: f64, previous: f64, ts: f64) -> f64 {
        let u = match self.rate_max {
            Some(r) => command.clamp(previous - r * ts, previous + r * ts),
            None => command,
        };
        self.saturate(u)
    }
}

/// The step, error and bounds of a barrier error: (i, z_i, a_i, b_i).
fn barrier_of(e: &ControlError) -> Option<(usize, f64, f64, f64)> {
    match *e {
        ControlError::OutsideBarrier { z1, ka, kb } => Some((1, z1, ka, kb)),
        ControlError::OutsideStepBarrier { step, z, ka, kb } => Some((step, z, ka, kb)),
        _ => None,
    }
}

/// The law's output from `measured` with each error it puts outside a
/// barrier moved back to 0.99 of that bound (z_i by shifting x_i, which
/// moves z_i one for one); at most N moves, one a step.
fn saturated<const N: usize, T>(
    u_of: &impl Fn(&[f64; N]) -> Result<T, ControlError>,
    mut measured: [f64; N],
    mut error: ControlError,
) -> Result<T, ControlError> {
    for _ in 0..N {
        let Some((step, z, ka, kb)) = barrier_of(&error) else {
            return Err(error);
        };
        measured[step - 1] += z.clamp(-0.99 * ka, 0.99 * kb) - z;
        match u_of(&measured) {
            Ok(u) => return Ok(u),
            Err(e) => error = e,
        }
    }
    Err(error)
}

/// SplitMix64 (Steele, Lea, Flood 2014) and Box–Muller: a few lines, the
/// same numbers on every platform and in every version.
struct Gaussian {
    state: u64,
}

impl Gaussian {
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on (0, 1].
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn sample(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (core::f64::consts::TAU * b).cos()
    }
}

/// The noise of a rig's measurement, drawn sample by sample.
pub(super) struct Measurement<const N: usize> {
    noise: Option<([f64; N], Gaussian)>,
}

impl<const N: usize> Measurement<N> {
    pub(super) fn new(rig: &Rig<N>) -> Self {
        Measurement {
            noise: rig.noise.map(|n| (n.sigma, Gaussian { state: n.seed })),
        }
    }

    /// The true state with this sample's noise added.
    pub(super) fn measure(&mut self, truth: [f64; N]) -> [f64; N] {
        let mut measured = truth;
        if let Some((sigma, rng)) = &mut self.noise {
            for (m, s) in measured.iter_mut().zip(sigma.iter()) {
                *m += s * rng.sample();
            }
        }
        measured
    }
}

/// What the law gives at a sample: a fresh output, or (the policy
/// `HoldLast`) nothing, the actuator keeping the last one.
pub(super) enum Sampled<T> {
    Fresh(T),
    Hold,
}

/// What [`sample`] reads of a law's output, static or adaptive.
pub(super) trait SampleOutput {
    fn u(&self) -> f64;
    /// z_i (1-based i).
    fn z(&self, i: usize) -> f64;
}

impl<const N: usize> SampleOutput for Output<N> {
    fn u(&self) -> f64 {
        self.u
    }
    fn z(&self, i: usize) -> f64 {
        self.z[i - 1]
    }
}

impl<const N: usize, const Q: usize> SampleOutput for AdaptiveOutput<N, Q> {
    fn u(&self) -> f64 {
        self.u
    }
    fn z(&self, i: usize) -> f64 {
        self.z[i - 1]
    }
}

/// The output of `law` at the `measured` state at t_k, its u finite; when
/// it refuses a measurement at a barrier the `truth` is inside, the rig's
/// [`MeasurementPolicy`].
pub(super) fn sample<const N: usize, T: SampleOutput>(
    rig: &Rig<N>,
    tk: f64,
    (truth, measured): ([f64; N], [f64; N]),
    law: impl Fn(&[f64; N]) -> Result<T, ControlError>,
) -> Result<Sampled<T>, SimError> {
    let eval = |m: &[f64; N]| {
        law(m).and_then(|out| match out.u() {
            u if u.is_finite() => Ok(out),
            _ => Err(ControlError::NonFiniteResult { quantity: "u" }),
        })
    };
    let e = match eval(&measured) {
        Ok(out) => return Ok(Sampled::Fresh(out)),
        Err(e) => e,
    };
    // A noisy measurement outside a barrier: did the plant leave?
    let Some((step, z, ..)) = barrier_of(&e).filter(|_| measured != truth) else {
        return Err(at_instant(tk, e));
    };
    let plant = eval(&truth);
    if let Err(p) = &plant
        && barrier_of(p).is_some()
    {
        return Err(at_instant(tk, *p));
    }
    match rig.outside {
        MeasurementPolicy::Stop => Err(SimError::MeasurementOutsideBarrier {
            t: tk,
            step,
            measured: z,
            actual: plant.map_or(f64::NAN, |o| o.z(step)),
        }),
        MeasurementPolicy::HoldLast => Ok(Sampled::Hold),
        MeasurementPolicy::Saturate => saturated(&eval, measured, e)
            .map(Sampled::Fresh)
            .map_err(|e| at_instant(tk, e)),
    }
}

/// The sampled loop over a state `y` (x, or [x; θ̂] for an adaptive law):
/// at each t_k = k·ts `command(t_k, y, u_(k−1))` gives the (rate-limited,
/// saturated) u held from t_k + delay on; `held(u)` is the loop with u
/// held, integrated over each interval of constant u on its own, the
/// integrator restarted at each instant (never stepping across one);
/// `after_hold(y)` may change y between holds (the estimate's step).
pub(super) fn run_held<const M: usize, L: Loop<M>>(
    hold: Hold,
    settings: &Settings,
    mut y: V<M>,
    rec: &mut Recorder<'_, L::Record>,
    mut command: impl FnMut(f64, &V<M>, f64) -> Result<f64, SimError>,
    held: impl Fn(f64) -> L,
    mut after_hold: impl FnMut(&mut V<M>),
) -> Result<(), SimError> {
    let t_end = settings.t_end;
    let mut integrator = Integrator::new(settings);
    let ratio = t_end / hold.ts;
    let on_hold = (ratio.round() * hold.ts - t_end).abs() <= instant(t_end);
    let holds = if on_hold { ratio.round() } else { ratio.ceil() }.max(1.0) as usize;
    let no_delay = hold.delay <= instant(hold.ts);
    let mut u_prev = 0.0;
    let mut acting = 0.0;
    for k in 0..holds {
        let tk = k as f64 * hold.ts;
        let tk1 = if k + 1 == holds {
            t_end
        } else {
            (k + 1) as f64 * hold.ts
        };
        let u = command(tk, &y, u_prev)?;
        let mut arrival = (tk + hold.delay).min(tk1);
        if no_delay {
            arrival = tk;
        } else if tk1 - arrival <= instant(tk1) {
            // delay = ts, up to rounding.
            arrival = tk1;
        }
        for (span, u_held) in [((tk, arrival), u_prev), ((arrival, tk1), u)] {
            if span.1 > span.0 {
                y = integrator.advance(&held(u_held), span, y, rec)?;
                acting = u_held;
            }
        }
        u_prev = u;
        after_hold(&mut y);
    }
    // The last sample: on a hold instant it shows what acts right after it,
    // as every other sample on one does.
    let u = match (on_hold, no_delay) {
        (true, true) => command(t_end, &y, u_prev)?,
        (true, false) => u_prev,
        (false, _) => acting,
    };
    rec.finish(&held(u), &y)
}

/// The sampled loop of a static law: at each t_k = k·ts the law sees the
/// (noisy) state, its (rate-limited, saturated) output is held from
/// t_k + delay on (see [`run_held`]).
pub(super) fn run<const N: usize, P, C, S>(
    sys: &ClosedLoop<'_, P, C, S, N>,
    x: V<N>,
    hold: Hold,
    settings: &Settings,
    rec: &mut Recorder<'_, Trajectory<N>>,
) -> Result<(), SimError>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    let rig = sys.rig;
    let mut noise = Measurement::new(rig);
    // The law's output at t_k for the state x there, rate-limited from
    // `previous` and saturated.
    let command = |tk: f64, x: &V<N>, previous: f64| -> Result<f64, SimError> {
        let truth: [f64; N] = (*x).into();
        let measured = noise.measure(truth);
        let r = sys.reference.at::<N>(tk);
        let law = |m: &[f64; N]| sys.law.control(m, &r);
        Ok(match sample(rig, tk, (truth, measured), law)? {
            Sampled::Fresh(out) => rig.actuate(out.u, previous, hold.ts),
            Sampled::Hold => previous,
        })
    };
    run_held(hold, settings, x, rec, command, |u| sys.holding(u), |_| {})
}

#[cfg(test)]
mod tests {
    use super::super::testing::{Proportional, Scalar1, Zero};
    use super::super::{Settings, SimError, simulate_on};
    use super::*;
    use crate::law::Output;
    use crate::reference::Reference;

    /// ẋ = u under u = −x (refused for |x| ≥ 10) from x(0) = 1, on `rig`.
    fn unit_loop(
        rig: &Rig<1>,
        s: &Settings,
    ) -> Result<crate::trajectory::Trajectory<1>, Box<super::super::SimFailure<1>>> {
        let law = Proportional {
            k: 1.0,
            limit: 10.0,
        };
        simulate_on(&Scalar1 { a: 0.0 }, &law, &Zero, [1.0], s, rig)
    }

    /// The exact discretisation of ẋ = a x + u under u held: over an
    /// interval of length s, x ← e^(as)·x + (e^(as) − 1)/a·u.
    fn flow(a: f64, s: f64, x: f64, u: f64) -> f64 {
        (a * s).exp() * x + (a * s).exp_m1() / a * u
    }

    #[test]
    fn sampled_linear_loop_matches_its_exact_discretisation() {
        let (a, k, ts) = (0.5, 3.0, 0.1);
        for delay in [0.0, 0.04, 0.1] {
            for settings in [
                Settings::new(3.0, 0.1)
                    .unwrap()
                    .dormand_prince(1e-12, 1e-14)
                    .unwrap(),
                Settings::new(3.0, 0.1).unwrap().rk4(1e-3).unwrap(),
            ] {
                let rig = Rig::new().zoh(ts, delay).unwrap();
                let run = simulate_on(
                    &Scalar1 { a },
                    &Proportional { k, limit: 10.0 },
                    &Zero,
                    [1.0],
                    &settings,
                    &rig,
                )
                .unwrap();
                // x_(k+1) = flow over [t_k, t_k + τ] with u_(k−1), then over
                // the rest with u_k = −k·x_k; u_(−1) = 0.
                let (mut x, mut u_prev) = (1.0f64, 0.0f64);
                for j in 0..run.len() {
                    assert!(
                        (run.x()[j][0] - x).abs() < 1e-10 * x.abs().max(1.0),
                        "delay {delay}, {settings:?}, t = {}: {} vs {x}",
                        run.t()[j],
                        run.x()[j][0]
                    );
                    let u = -k * x;
                    // The recorded u is the one acting right after t_k.
                    let acting = if delay > 0.0 { u_prev } else { u };
                    assert!((run.out()[j].u - acting).abs() < 1e-9, "t = {}", run.t()[j]);
                    x = flow(a, ts - delay, flow(a, delay, x, u_prev), u);
                    u_prev = u;
                }
            }
        }
    }

    #[test]
    fn samples_between_holds_follow_the_plant() {
        // Samples every 10 ms, holds every 50 ms: in between, x follows the
        // flow with u held (RK4 steps onto the samples inside a hold).
        let (a, k, ts) = (-1.0, 2.0, 0.05);
        let s = Settings::new(1.0, 0.01).unwrap();
        for s in [
            s.dormand_prince(1e-12, 1e-14).unwrap(),
            s.rk4(0.004).unwrap(),
        ] {
            let rig = Rig::new().zoh(ts, 0.0).unwrap();
            let run = simulate_on(
                &Scalar1 { a },
                &Proportional { k, limit: 10.0 },
                &Zero,
                [1.0],
                &s,
                &rig,
            )
            .unwrap();
            assert_eq!(run.len(), 101);
            let mut x_hold = 1.0;
            for j in 0..run.len() {
                let t = run.t()[j];
                let kh = ((t + 1e-12) / ts).floor();
                if j > 0 && (t - kh * ts).abs() < 1e-12 {
                    x_hold = run.x()[j][0];
                }
                let u = -k * x_hold;
                let exact = flow(a, t - kh * ts, x_hold, u);
                assert!((run.x()[j][0] - exact).abs() < 1e-11, "t = {t}");
                assert!((run.out()[j].u - u).abs() < 1e-10, "t = {t}");
            }
        }
    }

    #[test]
    fn saturation_and_rate_limit_shape_u() {
        let s = Settings::new(2.0, 0.01).unwrap();
        let (plant, law) = (
            Scalar1 { a: 0.0 },
            Proportional {
                k: 2.0,
                limit: 10.0,
            },
        );
        let sat = Rig::new().saturation(0.5).unwrap();
        let run = simulate_on(&plant, &law, &Zero, [1.0], &s, &sat).unwrap();
        assert!(run.u().all(|u| u.abs() <= 0.5));
        // Saturated at −0.5 until x = 0.25 at t = 1.5, then linear decay.
        assert!((run.x()[100][0] - 0.5).abs() < 1e-9, "{}", run.x()[100][0]);
        assert!((run.u().nth(100).unwrap() + 0.5).abs() < 1e-12);
        let rate = Rig::new()
            .zoh(0.01, 0.0)
            .unwrap()
            .rate_limit(1.0)
            .unwrap()
            .saturation(5.0)
            .unwrap();
        let run = simulate_on(&plant, &law, &Zero, [1.0], &s, &rate).unwrap();
        let u: Vec<f64> = run.u().collect();
        // From 0, at most 1.0·0.01 per hold: u_k = −0.01·(k + 1) at first.
        assert!((u[0] + 0.01).abs() < 1e-15 && (u[10] + 0.11).abs() < 1e-12);
        assert!(u.windows(2).all(|w| (w[1] - w[0]).abs() <= 0.01 + 1e-15));
    }

    #[test]
    fn disturbance_enters_the_plant() {
        // ẋ = −x + d with d = 1 from t = 1: x → 1 − e^(−(t−1)) after the step.
        let s = Settings::new(4.0, 0.5)
            .unwrap()
            .dormand_prince(1e-11, 1e-13)
            .unwrap();
        let rig = Rig::new().disturbance(|t, _x| [if t >= 1.0 { 1.0 } else { 0.0 }]);
        let run = simulate_on(
            &Scalar1 { a: -1.0 },
            &Proportional {
                k: 0.0,
                limit: 10.0,
            },
            &Zero,
            [0.0],
            &s,
            &rig,
        )
        .unwrap();
        for (t, x) in run.t().iter().zip(run.x()) {
            let exact = if *t <= 1.0 { 0.0 } else { -(1.0 - t).exp_m1() };
            assert!((x[0] - exact).abs() < 1e-8, "t = {t}: {} vs {exact}", x[0]);
        }
    }

    #[test]
    fn noise_is_seeded_and_reproducible() {
        let s = Settings::new(1.0, 0.01).unwrap();
        let go = |seed| {
            let rig = Rig::new()
                .zoh(0.01, 0.0)
                .unwrap()
                .noise([0.01], seed)
                .unwrap();
            unit_loop(&rig, &s).unwrap()
        };
        let (a, b, c) = (go(1), go(1), go(2));
        assert_eq!(a, b);
        assert_ne!(a.x(), c.x());
        // u = −(x + n): the noise is visible in u − (−x), with σ ≈ 0.01.
        let n: Vec<f64> = a.x().iter().zip(a.u()).map(|(x, u)| -u - x[0]).collect();
        let rms = (n.iter().map(|v| v * v).sum::<f64>() / n.len() as f64).sqrt();
        assert!(rms > 0.005 && rms < 0.02, "{rms}");
        let mut g = Gaussian { state: 3 };
        let xs: Vec<f64> = (0..20_000).map(|_| g.sample()).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    /// A law that answers NaN: the run stops with a typed error, no panic.
    struct NanLaw;
    impl Controller<1> for NanLaw {
        fn control(&self, x: &[f64; 1], _r: &Reference<1>) -> Result<Output<1>, ControlError> {
            Ok(Output {
                u: f64::NAN,
                z: [x[0]],
                alpha: [f64::NAN],
                v: 0.0,
                v_dot: 0.0,
            })
        }
    }

    #[test]
    fn awkward_holds_do_not_break_the_run() {
        let plant = Scalar1 { a: -1.0 };
        let law = Proportional {
            k: 1.0,
            limit: 10.0,
        };
        // A delay a hair below ts: 1e-10 s spans, far below a sensible step.
        let s = Settings::new(0.05, 0.01).unwrap().min_step(1e-9).unwrap();
        let rig = Rig::new().zoh(1e-3, 1e-3 - 1e-10).unwrap();
        let run = simulate_on(&plant, &law, &Zero, [1.0], &s, &rig).unwrap();
        assert_eq!(run.len(), 6);
        // Ts not dividing t_end, Ts equal to it, sampling coarser than Ts
        // (Ts above t_end is refused: `bad_rig_settings_are_typed_errors`).
        for (t_end, dt, ts) in [(1.0, 0.1, 0.3), (0.2, 0.1, 0.2), (1.0, 0.25, 0.01)] {
            let s = Settings::new(t_end, dt).unwrap();
            let rig = Rig::new().zoh(ts, 0.0).unwrap();
            let run = simulate_on(&plant, &law, &Zero, [1.0], &s, &rig).unwrap();
            assert_eq!(run.len(), s.sample_times().count(), "{t_end} {dt} {ts}");
            assert_eq!(*run.t().last().unwrap(), t_end);
        }
        // A NaN u, rate-limited: a typed error at the first instant.
        let s = Settings::new(1.0, 0.1).unwrap();
        let rig = Rig::new().zoh(0.1, 0.1).unwrap().rate_limit(1.0).unwrap();
        let f = simulate_on(&plant, &NanLaw, &Zero, [1.0], &s, &rig).unwrap_err();
        assert!(
            matches!(
                f.error,
                SimError::InitialState(ControlError::NonFiniteResult { quantity: "u" })
            ),
            "{:?}",
            f.error
        );
    }

    #[test]
    fn bad_rig_settings_are_typed_errors() {
        let r = Rig::<1>::new();
        for (e, name) in [
            (Rig::<1>::new().zoh(0.0, 0.0).unwrap_err(), "ts"),
            (Rig::<1>::new().zoh(0.1, 0.2).unwrap_err(), "delay"),
            (Rig::<1>::new().zoh(0.1, -1.0).unwrap_err(), "delay"),
            (Rig::<1>::new().saturation(f64::NAN).unwrap_err(), "u_max"),
            (Rig::<1>::new().rate_limit(0.0).unwrap_err(), "r_max"),
            (Rig::<1>::new().noise([-1.0], 0).unwrap_err(), "noise sigma"),
        ] {
            assert!(
                matches!(e, SimError::OutOfRange { name: n, .. } if n == name),
                "{e:?}"
            );
            assert!(e.to_string().contains(name), "{e}");
        }
        drop(r);
        // Refused where written, with the value given and the rule.
        for (e, name, value) in [
            (Rig::<1>::new().rate_limit(1.0).unwrap_err(), "r_max", 1.0),
            (
                Rig::<1>::new().noise([0.01], 0).unwrap_err(),
                "noise sigma",
                0.01,
            ),
        ] {
            assert!(
                matches!(e, SimError::OutOfRange { name: n, value: v, .. } if n == name && v == value),
                "{e:?}"
            );
            assert!(e.to_string().contains("zoh(ts, delay) first"), "{e}");
        }
        assert!(
            Rig::<1>::new()
                .zoh(0.1, 0.0)
                .unwrap()
                .noise([0.01], 0)
                .is_ok()
        );
        // A hold longer than the run is refused before it starts.
        let s = Settings::new(1.0, 0.1).unwrap();
        let f = unit_loop(&Rig::new().zoh(2.0, 0.0).unwrap(), &s).unwrap_err();
        assert!(
            matches!(f.error, SimError::OutOfRange { name: "ts", value, .. } if value == 2.0),
            "{f}"
        );
        assert!(f.to_string().contains("ts <= t_end"), "{f}");
        assert!(f.trajectory.is_empty());
        // A hold as long as the run is one interval, as before.
        assert!(unit_loop(&Rig::new().zoh(1.0, 0.0).unwrap(), &s).is_ok());
    }

    /// ẋ = u under u = −x, refused for |x| ≥ 1, from 0.95 at 10 Hz with
    /// noise 0.3 (seed `seed`) on the measurement: the measurement may
    /// leave the barrier while the plant does not.
    fn noisy(
        policy: MeasurementPolicy,
        seed: u64,
    ) -> Result<crate::trajectory::Trajectory<1>, Box<super::super::SimFailure<1>>> {
        let law = Proportional { k: 1.0, limit: 1.0 };
        let rig = Rig::new()
            .zoh(0.1, 0.0)
            .unwrap()
            .noise([0.3], seed)
            .unwrap()
            .on_measurement_outside(policy);
        let s = Settings::new(3.0, 0.1).unwrap();
        simulate_on(&Scalar1 { a: 0.0 }, &law, &Zero, [0.95], &s, &rig)
    }

    #[test]
    fn a_measurement_outside_the_barrier_is_told_from_the_plant() {
        // The first seed whose noise takes the measurement out after t = 0.
        let (seed, f) = (1..100)
            .find_map(|seed| {
                let f = noisy(MeasurementPolicy::default(), seed).err()?;
                matches!(f.error, SimError::MeasurementOutsideBarrier { t, .. } if t > 0.0)
                    .then_some((seed, f))
            })
            .expect("a seed in 1..100");
        // Stop (the default): which one left, with both values.
        let SimError::MeasurementOutsideBarrier {
            t,
            step,
            measured,
            actual,
        } = f.error
        else {
            panic!("{:?}", f.error);
        };
        assert_eq!(step, 1);
        assert!(
            measured.abs() >= 1.0 && actual.abs() < 1.0,
            "{measured} {actual}"
        );
        // The plant's z1 is the state at t, the last sample recorded.
        let last = f.trajectory.len() - 1;
        assert!((f.trajectory.t()[last] - t).abs() < 1e-12 || f.trajectory.t()[last] < t);
        let text = f.to_string();
        assert!(
            text.contains("measured state") && text.contains("on_measurement_outside"),
            "{text}"
        );
        // Hold the last u: the run goes on, u unchanged at that sample.
        let held = noisy(MeasurementPolicy::HoldLast, seed).unwrap();
        assert_eq!(*held.t().last().unwrap(), 3.0);
        let k = (0..held.len())
            .find(|&k| (held.t()[k] - t).abs() < 1e-9)
            .unwrap();
        assert_eq!(held.out()[k].u, held.out()[k - 1].u);
        // Saturate: the measured z1 moved to 0.99 of the bound, u = −0.99.
        let sat = noisy(MeasurementPolicy::Saturate, seed).unwrap();
        assert_eq!(*sat.t().last().unwrap(), 3.0);
        let k = (0..sat.len())
            .find(|&k| (sat.t()[k] - t).abs() < 1e-9)
            .unwrap();
        assert_eq!(sat.out()[k].u, -0.99 * measured.signum());
    }

    #[test]
    fn a_plant_outside_the_barrier_stops_the_run_whatever_the_policy() {
        // ẋ = 3x + u under u = −0.5x grows out of |x| < 1; the noise is small.
        let law = Proportional { k: 0.5, limit: 1.0 };
        let s = Settings::new(3.0, 0.1).unwrap();
        for policy in [
            MeasurementPolicy::Stop,
            MeasurementPolicy::HoldLast,
            MeasurementPolicy::Saturate,
        ] {
            let rig = Rig::new()
                .zoh(0.1, 0.0)
                .unwrap()
                .noise([1e-3], 5)
                .unwrap()
                .on_measurement_outside(policy);
            let f = simulate_on(&Scalar1 { a: 3.0 }, &law, &Zero, [0.5], &s, &rig).unwrap_err();
            // The plant's z1, not the measured one.
            assert!(
                matches!(f.error, SimError::BarrierCrossed { z1, .. } if z1 >= 1.0),
                "{policy:?}: {:?}",
                f.error
            );
        }
    }
}
