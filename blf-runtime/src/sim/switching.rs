//! Switched laws (a switching function that changes sign, e.g. z1 for Tee
//! 2009): approach the surface with every stage on the old branch, cross
//! it, restart. Written once for both integrators.

use super::rk4::{rk4_step, rk4_step_on};
use super::step_control::{StepLog, collapse};
use super::{Loop, Recorder, Settings, SimError, V};

/// Sign change of the switching function strictly inside a step.
pub(super) fn crosses(s0: Option<f64>, s1: Option<f64>) -> bool {
    matches!((s0, s1), (Some(a), Some(b)) if a != 0.0 && b != 0.0 && (a < 0.0) != (b < 0.0))
}

/// Integrates up to a switching surface from the old side (`negative`:
/// the switching function is negative there) with RK4 steps whose every
/// stage stays on the old side: the longest such step (bisection within
/// `room`) leaves a gap of O(h²) to the surface, the next one O(h⁴), and
/// so on until the gap is negligible. The samples it passes are
/// re-integrated from the start of their step.
fn approach<const N: usize, L: Loop<N>>(
    sys: &L,
    mut t: f64,
    mut x: V<N>,
    negative: bool,
    mut room: f64,
    rec: &mut Recorder<'_, L::Record>,
    log: &mut StepLog,
) -> Result<(f64, V<N>), SimError> {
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
fn cross<const N: usize, L: Loop<N>>(
    sys: &L,
    t: f64,
    x: V<N>,
    sign0: bool,
    room: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, L::Record>,
    log: &mut StepLog,
) -> Result<Option<(f64, V<N>)>, SimError> {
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
pub(super) fn switch_over<const N: usize, L: Loop<N>>(
    sys: &L,
    t: f64,
    x: V<N>,
    negative: bool,
    room: f64,
    horizon: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, L::Record>,
    log: &mut StepLog,
) -> Result<(f64, V<N>, bool), SimError> {
    let (ta, xa) = approach(sys, t, x, negative, room, rec, log)?;
    Ok(
        match cross(sys, ta, xa, negative, horizon - ta, settings, rec, log)? {
            Some((tc, xc)) => (tc, xc, false),
            None => (ta, xa, true),
        },
    )
}
