//! Dormand–Prince 5(4): one step with its error estimate and Hairer's
//! dense output, and the adaptive integrator over a span (PI step control,
//! FSAL).

use super::step_control::{
    PiControl, Stage, StepLog, at_instant, attempt, collapse, collapsed, first_step,
};
use super::switching::{crosses, switch_over};
use super::{Loop, Recorder, Settings, SimError, V};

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

/// The fifth-order weights of Dormand–Prince 5(4).
const B5: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];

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
        // FSAL: the last stage is the step's own weights.
        B5,
    ],
    b: [B5[0], B5[1], B5[2], B5[3], B5[4], B5[5], 0.0],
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

/// Advances ẋ = `sys`.rhs over [t0, t1] from `y` with adaptive steps, the
/// last one landing on t1; writes the samples it passes (those on t1's
/// instant are left to the caller) and returns the state at t1. FSAL starts
/// afresh at t0 (the field may have changed there: a new held u); the step
/// size comes from `pi`, which carries it to the next span. A switch of the
/// law inside a step is located on the dense output and crossed.
#[allow(clippy::too_many_arguments)]
pub(super) fn advance<const N: usize, L: Loop<N>>(
    sys: &L,
    (t0, t1): (f64, f64),
    mut y: V<N>,
    (rtol, atol, h_max): (f64, f64, f64),
    pi: &mut PiControl,
    settings: &Settings,
    rec: &mut Recorder<'_, L::Record>,
    log: &mut StepLog,
) -> Result<V<N>, SimError> {
    let mut t = t0;
    let mut k1 = sys.rhs(t, &y).map_err(|e| at_instant(t, e))?;
    let first = || {
        first_step(&y, &k1, rtol, atol)
            .min(h_max)
            .min(t1 - t0)
            .max(settings.h_min)
    };
    let mut h = pi.start(first);
    let mut last_error: Option<Stage> = None;
    // After a surface was grazed (not crossed), the next step is taken as is.
    let mut graze = false;
    while t < t1 {
        attempt(log, sys, t, h, &y)?;
        if h < settings.h_min {
            return Err(collapsed(sys, t, h, &y, last_error));
        }
        let h_try = if t + 1.01 * h >= t1 { t1 - t } else { h };
        let step = match dp_step(&|t, x| sys.rhs(t, x), t, &y, &k1, h_try, (rtol, atol)) {
            Ok(s) if s.err.is_finite() => s,
            Ok(_) => {
                log.reject(None);
                h = pi.fail(h_try);
                continue;
            }
            Err(e) => {
                // The law failed at a stage: retry smaller.
                log.reject(Some(e));
                last_error = Some(e);
                h = pi.fail(h_try);
                continue;
            }
        };
        if step.err > 1.0 {
            log.reject(None);
            h = pi.reject(h_try, step.err);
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
                        switch_over(sys, t, y, negative, h_try, t1, settings, rec, log)?;
                    k1 = sys.rhs(t, &y).map_err(|e| collapse(t, h, e))?;
                    continue;
                }
            }
        } else {
            step
        };
        let t_new = if step.dense.h == t1 - t {
            t1
        } else {
            t + step.dense.h
        };
        rec.record_step(sys, t_new, t1, |ts| {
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
            && t < t1
        {
            let room = (h_try - step.dense.h).max(settings.h_min);
            (t, y, graze) = switch_over(sys, t, y, negative, room, t1, settings, rec, log)?;
            // FSAL's k7 is on the old branch: start the new segment afresh.
            k1 = sys.rhs(t, &y).map_err(|e| collapse(t, h, e))?;
        }
        // A step cut short to land on t1 says nothing of the next span:
        // its proposal stays.
        if !(t_new == t1 && h_try < h) {
            h = pi.accept(step.dense.h, step.err, h_max);
        }
    }
    Ok(y)
}
