//! Dormand–Prince 5(4): one step with its error estimate and Hairer's
//! dense output, and the adaptive driver (PI step control, FSAL).

use super::step_control::{Stage, StepLog, collapse};
use super::switching::{crosses, switch_over};
use super::{Loop, Recorder, Settings, SimError, V};
use crate::error_kinds::ControlError;

/// An explicit Runge–Kutta pair with dense output, as data: stage i (0 is
/// the FSAL stage k1 at t) sits at t + c[i]·h and x + h·Σ_j a[i][j]·k_j;
/// the step takes the weights `b` (the last stage is ẋ at the new point),
/// `e` is b − b̂ (the local error estimate), `d` the dense-output row.
struct Tableau {
    c: [f64; 7],
    a: [[f64; 6]; 7],
    b: [f64; 7],
    e: [f64; 7],
    d: [f64; 7],
}

/// Dormand and Prince (1980), 5(4) with FSAL; the dense output is
/// Hairer's continuous extension of order 4 (Hairer, Nørsett, Wanner, II.6).
const DORMAND_PRINCE: Tableau = Tableau {
    c: [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    a: [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    b: [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ],
    e: [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ],
    d: [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ],
};

/// One accepted Dormand–Prince step and its dense output.
pub(super) struct Dense<const N: usize> {
    t: f64,
    h: f64,
    r: [V<N>; 5],
}

impl<const N: usize> Dense<N> {
    pub(super) fn at(&self, t: f64) -> V<N> {
        let th = (t - self.t) / self.h;
        let th1 = 1.0 - th;
        let [r1, r2, r3, r4, r5] = &self.r;
        r1 + (r2 + (r3 + (r4 + r5 * th1) * th) * th1) * th
    }
}

pub(super) struct DpStep<const N: usize> {
    /// The state at the step's end.
    pub(super) y: V<N>,
    /// ẋ there (FSAL: the next step's first stage).
    pub(super) k7: V<N>,
    /// The scaled error estimate (≤ 1: accepted).
    pub(super) err: f64,
    /// The interpolant over the step.
    pub(super) dense: Dense<N>,
}

/// One Dormand–Prince step of ẋ = `field`(t, x) from (t, y) with ẋ(t) = k1.
pub(super) fn dp_step<const N: usize>(
    field: &impl Fn(f64, &V<N>) -> Result<V<N>, Stage>,
    t: f64,
    y: &V<N>,
    k1: &V<N>,
    h: f64,
    (rtol, atol): (f64, f64),
) -> Result<DpStep<N>, Stage> {
    let tab = &DORMAND_PRINCE;
    let mut k = [*k1; 7];
    let mut y1 = *y;
    for i in 1..7 {
        let mut x = *y;
        for (kj, aij) in k.iter().zip(&tab.a[i]).take(i) {
            if *aij != 0.0 {
                x += kj * (h * aij);
            }
        }
        if i == 6 {
            // The last row of a is b: this stage is ẋ at the new point.
            if !x.iter().all(|v| v.is_finite()) {
                return Err(Stage::NonFinite);
            }
            y1 = x;
        }
        k[i] = field(t + tab.c[i] * h, &x)?;
    }
    let combine = |w: &[f64; 7]| {
        let mut v = V::<N>::zeros();
        for (kj, wj) in k.iter().zip(w) {
            if *wj != 0.0 {
                v += kj * *wj;
            }
        }
        v * h
    };
    debug_assert!((0..6).all(|j| tab.a[6][j] == tab.b[j]));
    let (k7, e) = (k[6], combine(&tab.e));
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
        r: [*y, ydiff, bspl, ydiff - k7 * h - bspl, combine(&tab.d)],
    };
    Ok(DpStep {
        y: y1,
        k7,
        err,
        dense,
    })
}

pub(super) fn dopri<const N: usize, L: Loop<N>>(
    sys: &L,
    mut y: V<N>,
    rtol: f64,
    atol: f64,
    h_max: f64,
    settings: &Settings,
    rec: &mut Recorder<'_, L::Record>,
) -> Result<(), SimError> {
    const SAFE: f64 = 0.9;
    const BETA: f64 = 0.04;
    const EXPO1: f64 = 0.2 - BETA * 0.75;
    let t_end = settings.t_end;
    let mut t = 0.0;
    let mut k1 = sys.rhs(t, &y).map_err(|e| match e {
        Stage::Law(e) => SimError::InitialState(e),
        e => collapse(t, 0.0, e),
    })?;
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
    let mut last_error: Option<Stage> = None;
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
