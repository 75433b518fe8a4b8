//! Classical fourth-order Runge–Kutta: one step, the steps that keep a
//! switched law's stages on one branch, and the fixed-step integrator over
//! a span.

use super::step_control::{Stage, StepLog, attempt, collapsed};
use super::switching::{crosses, switch_over};
use super::{Loop, Recorder, Settings, SimError, V};

pub(super) fn rk4_step<const N: usize, L: Loop<N>>(
    sys: &L,
    t: f64,
    x: &V<N>,
    h: f64,
) -> Result<V<N>, Stage> {
    rk4_field(&|t, x| sys.rhs(t, x), t, x, h)
}

pub(super) fn rk4_step_on<const N: usize, L: Loop<N>>(
    sys: &L,
    t: f64,
    x: &V<N>,
    h: f64,
    side: Option<bool>,
) -> Result<V<N>, Stage> {
    let next = rk4_field(&|t, x| sys.rhs_on(t, x, side), t, x, h)?;
    if side.is_some() && sys.rhs_on(t + h, &next, side).is_err() {
        return Err(Stage::OffSide);
    }
    Ok(next)
}

/// One classical RK4 step of ẋ = `field`(t, x).
fn rk4_field<const N: usize>(
    field: &impl Fn(f64, &V<N>) -> Result<V<N>, Stage>,
    t: f64,
    x: &V<N>,
    h: f64,
) -> Result<V<N>, Stage> {
    rk4_from(field, t, x, &field(t, x)?, h)
}

/// One classical RK4 step from (t, x) with ẋ(t) = `k1`.
fn rk4_from<const N: usize>(
    field: &impl Fn(f64, &V<N>) -> Result<V<N>, Stage>,
    t: f64,
    x: &V<N>,
    k1: &V<N>,
    h: f64,
) -> Result<V<N>, Stage> {
    let k1 = *k1;
    let k2 = field(t + 0.5 * h, &(x + k1 * (0.5 * h)))?;
    let k3 = field(t + 0.5 * h, &(x + k2 * (0.5 * h)))?;
    let k4 = field(t + h, &(x + k3 * h))?;
    let next = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    if next.iter().all(|v| v.is_finite()) {
        Ok(next)
    } else {
        Err(Stage::NonFinite)
    }
}

/// Advances ẋ = `sys`.rhs over [t0, t1] from `x` with steps of at most
/// `step`, shortened so that they divide the way to each sample inside the
/// span and to t1 (samples fall on steps) and halved locally where the law
/// or the plant fails, at a stage or at the step's end (where the next step
/// starts: a step that lands outside a barrier overshot it); writes the
/// samples it passes (those on t1's instant are left to the caller) and
/// returns the state at t1. A switch of the law inside a step is approached
/// and crossed.
#[allow(clippy::too_many_arguments)]
pub(super) fn advance<const N: usize, L: Loop<N>>(
    sys: &L,
    (t0, t1): (f64, f64),
    mut x: V<N>,
    step: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, L::Record>,
    log: &mut StepLog,
) -> Result<V<N>, SimError> {
    let mut t = t0;
    let mut graze = false;
    // ẋ at (t, x) from the step that ended there: the next step's k1.
    let mut k_end: Option<(f64, V<N>)> = None;
    let field = |t: f64, x: &V<N>| sys.rhs(t, x);
    loop {
        let stop = rec.next_before(t1).unwrap_or(t1);
        // Steps that divide the interval exactly, so samples fall on steps.
        let n_sub = ((stop - t) / step).ceil().max(1.0);
        let h_nominal = (stop - t) / n_sub;
        while t < stop {
            let mut h = h_nominal.min(stop - t);
            let target = t + h;
            // Shrink locally while the law fails inside the step or at its end.
            let (next, t_new, k_next) = loop {
                attempt(log, sys, t, h, &x)?;
                let t_new = if h == target - t { target } else { t + h };
                let k1 = match k_end {
                    Some((tk, k)) if tk == t => Ok(k),
                    _ => sys.rhs(t, &x),
                };
                let step = k1
                    .and_then(|k1| rk4_from(&field, t, &x, &k1, h))
                    .and_then(|next| Ok((next, t_new, sys.rhs(t_new, &next)?)));
                match step {
                    Ok(step) => break step,
                    Err(e) if h / 2.0 < settings.h_min => {
                        return Err(collapsed(sys, t, h, &x, Some(e)));
                    }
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
                (t, x, graze) = switch_over(sys, t, x, negative, h, stop, settings, rec, log)?;
                k_end = None;
                continue;
            }
            graze = false;
            x = next;
            t = t_new;
            k_end = Some((t, k_next));
        }
        t = stop;
        if stop == t1 {
            return Ok(x);
        }
        // Unless a switch landed exactly on it and wrote it already.
        if rec.peek() == Some(stop) {
            rec.record(sys, stop, &x)?;
        }
    }
}
