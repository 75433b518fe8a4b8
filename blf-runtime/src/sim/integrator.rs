//! The one dispatch on [`Method`]: an [`Integrator`] advances a loop over a
//! span [t0, t1] by fixed-step RK4 or adaptive Dormand–Prince, and carries
//! the step budget and the step-size controller from one span to the next.
//! A continuous run is one span [0, t_end]; a held run (the rig's zero-order
//! hold) is one span per interval of constant u.

use super::step_control::{PiControl, StepLog};
use super::{Loop, Method, Recorder, Settings, SimError, V, dopri5, instant, rk4};

/// A run's integrator: its settings, the steps it has taken and the
/// Dormand–Prince step size it carries across spans.
pub(super) struct Integrator<'s> {
    settings: &'s Settings,
    log: StepLog,
    pi: PiControl,
}

impl<'s> Integrator<'s> {
    pub(super) fn new(settings: &'s Settings) -> Self {
        Integrator {
            settings,
            log: StepLog::new(settings),
            pi: PiControl::new(),
        }
    }

    /// Advances `sys` over [t0, t1] from `x` and returns the state at t1.
    /// Writes the samples from t0's instant on (they show the loop that acts
    /// from t0, e.g. the u held from there), up to but not on t1's: those
    /// belong to the next span, or to the caller at the end of the run.
    pub(super) fn advance<const N: usize, L: Loop<N>>(
        &mut self,
        sys: &L,
        (t0, t1): (f64, f64),
        x: V<N>,
        rec: &mut Recorder<'_, L::Record>,
    ) -> Result<V<N>, SimError> {
        rec.record_until(sys, t0 + instant(t0), true, |_| Ok(x))?;
        let (settings, log) = (self.settings, &mut self.log);
        match settings.method {
            Method::Rk4 { step } => rk4::advance(sys, (t0, t1), x, step, settings, rec, log),
            Method::DormandPrince { rtol, atol, h_max } => {
                let tol = (rtol, atol, h_max);
                dopri5::advance(sys, (t0, t1), x, tol, &mut self.pi, settings, rec, log)
            }
        }
    }
}

/// A run under continuous control: one span [0, t_end] from `x0` (its
/// t = 0 sample already written), the samples left at the final state.
pub(super) fn continuous<const N: usize, L: Loop<N>>(
    sys: &L,
    x0: V<N>,
    settings: &Settings,
    rec: &mut Recorder<'_, L::Record>,
) -> Result<(), SimError> {
    let x = Integrator::new(settings).advance(sys, (0.0, settings.t_end), x0, rec)?;
    rec.finish(sys, &x)
}
