//! Many runs at once ([`Sweep`]): initial conditions × gains with
//! [`Sweep::run`] ([`Sweep::run_adaptive`] for adaptive laws), anything else (disturbances, mismatched plants, rigs) with
//! [`Sweep::map`]. Runs go in parallel on rayon's work-stealing pool; the
//! results come back in input order, one per case, a failed run as its
//! typed error (it never aborts the sweep). A rig's noise seed is the same
//! for every run, so a sweep is deterministic whatever the scheduling.
//!
//! ```
//! use blf_runtime::prelude::*;
//! use blf_runtime::signal::{constant, sine};
//! use blf_runtime::sim::{Rig, Settings, Sweep, grid};
//!
//! #[blf_controller]
//! pub mod ex1 {
//!     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
//!     pub fn g1(_x1: f64) -> f64 { 1.0 }
//!     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
//!     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
//! }
//!
//! let bounds = Bounds::new(0.46, 0.06)?;
//! let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
//! let cases = grid(
//!     &[[-0.14, 1.5], [0.0, 1.5]],
//!     &[Gains::new([1.0, 1.0])?, Gains::new([2.0, 2.0])?],
//! );
//! let results = Sweep::new().run(
//!     &ex1::Plant,
//!     |gains| ex1::Unified::new(*gains, bounds),
//!     &bounds,
//!     &yd,
//!     &Settings::new(2.0, 0.01)?,
//!     &Rig::new(),
//!     &cases,
//! )?;
//! assert_eq!(results.len(), 4);
//! assert!(results.iter().all(|r| r.as_ref().is_ok_and(|m| m.inside_barrier())));
//! # Ok::<(), blf_runtime::Error>(())
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::shard::{Shard, ShardError};
use super::{Rig, Settings, SimError, simulate_adaptive_on, simulate_on_into};
use crate::error_kinds::ControlError;
use crate::law::{AdaptiveController, AugmentedState, Controller, StrictFeedback};
use crate::metrics::Metrics;
use crate::params::{Bounds, Gains};
use crate::scalar::Scalar;
use crate::signal::Signal;
use crate::trajectory::Trajectory;

/// One run of [`Sweep::run`]: where it starts and the gains of its law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case<const N: usize> {
    /// x(0).
    pub x0: [f64; N],
    /// κ1..κN.
    pub gains: Gains<N>,
}

/// Every initial state with every set of gains, initial state major:
/// `grid(&[a, b], &[g, h])` is a·g, a·h, b·g, b·h.
pub fn grid<const N: usize>(x0: &[[f64; N]], gains: &[Gains<N>]) -> Vec<Case<N>> {
    x0.iter()
        .flat_map(|&x0| gains.iter().map(move |&gains| Case { x0, gains }))
        .collect()
}

/// One adaptive run of [`Sweep::run_adaptive`]: its metrics and the
/// estimate it ended with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOutcome<const Q: usize> {
    /// The metrics of the run's trajectory.
    pub metrics: Metrics,
    /// θ̂ at the last sample.
    pub theta_hat: [f64; Q],
}

type Progress = dyn Fn(usize, usize) + Send + Sync;

/// A run that succeeded without a sample: it cannot happen (a run holds at
/// least its t = 0 sample), but it is an error, not a panic.
const EMPTY_RUN: SimError = SimError::InitialState(ControlError::NonFiniteResult {
    quantity: "trajectory",
});

/// How a sweep runs: on how many threads, whom it tells of its progress,
/// and which share of the cases it runs ([`Shard`]).
#[derive(Clone, Default)]
pub struct Sweep {
    threads: Option<usize>,
    progress: Option<Arc<Progress>>,
    shard: Option<Shard>,
}

impl core::fmt::Debug for Sweep {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Sweep")
            .field("threads", &self.threads)
            .field("progress", &self.progress.as_ref().map(|_| "<fn>"))
            .field("shard", &self.shard)
            .finish()
    }
}

/// One case of a sweep and its result, with the case's index among all
/// the sweep's cases (sharded or not): a row of its table
/// ([`Row::to_csv`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row<const N: usize> {
    /// The case's index in the sweep's cases, 0-based.
    pub index: usize,
    /// The case.
    pub case: Case<N>,
    /// Its metrics, or the error that stopped it.
    pub result: Result<Metrics, SimError>,
}

impl<const N: usize> Row<N> {
    /// The table's header: `index`, `x0_1..x0_N`, `kappa_1..kappa_N`, every
    /// field of [`Metrics`] by its name, `error`.
    pub fn csv_header() -> String {
        let mut h = String::from("index");
        for i in 1..=N {
            h += &format!(",x0_{i}");
        }
        for i in 1..=N {
            h += &format!(",kappa_{i}");
        }
        for name in METRICS {
            h += ",";
            h += name;
        }
        h + ",error"
    }

    /// The row, in [`Row::csv_header`]'s columns: numbers as Rust writes
    /// f64 (the shortest text that reads back to the same value, so the
    /// same run gives the same bytes on every machine); a failed run's
    /// metrics empty and its error's text quoted; a metric without a value
    /// (no fitted decay rate) empty.
    ///
    /// ```
    /// use blf_runtime::prelude::*;
    /// use blf_runtime::sim::{Case, Row, SimError};
    ///
    /// let case = Case { x0: [0.5], gains: Gains::new([2.0])? };
    /// let failed = Row { index: 7, case, result: Err(SimError::NonFiniteState { t: 1.5 }) };
    /// assert_eq!(Row::<1>::csv_header(), "index,x0_1,kappa_1,peak_abs_u,t_peak_u,min_margin_lower,min_margin_upper,max_abs_y,fitted_decay_rate,iae,ise,rms_z1,overshoot,peak_abs_du,energy,error");
    /// assert_eq!(failed.to_csv(), "7,0.5,2.0,,,,,,,,,,,,,\"the state became non-finite after t = 1.5\"");
    /// # Ok::<(), blf_runtime::ParamError>(())
    /// ```
    pub fn to_csv(&self) -> String {
        let mut row = self.index.to_string();
        for v in self.case.x0.iter().chain(self.case.gains.as_array()) {
            row += &format!(",{v:?}");
        }
        match &self.result {
            Ok(m) => {
                for v in metric_values(m) {
                    row += ",";
                    if let Some(v) = v {
                        row += &format!("{v:?}");
                    }
                }
                row += ",";
            }
            Err(e) => {
                row += &",".repeat(METRICS.len() + 1);
                row += &format!("\"{}\"", e.to_string().replace('"', "\"\""));
            }
        }
        row
    }
}

/// The fields of [`Metrics`], in the table's order.
const METRICS: [&str; 12] = [
    "peak_abs_u",
    "t_peak_u",
    "min_margin_lower",
    "min_margin_upper",
    "max_abs_y",
    "fitted_decay_rate",
    "iae",
    "ise",
    "rms_z1",
    "overshoot",
    "peak_abs_du",
    "energy",
];

fn metric_values(m: &Metrics) -> [Option<f64>; 12] {
    [
        Some(m.peak_abs_u),
        Some(m.t_peak_u),
        Some(m.min_margin_lower),
        Some(m.min_margin_upper),
        Some(m.max_abs_y),
        m.fitted_decay_rate,
        Some(m.iae),
        Some(m.ise),
        Some(m.rms_z1),
        Some(m.overshoot),
        Some(m.peak_abs_du),
        Some(m.energy),
    ]
}

/// Writes `rows` as a CSV table (the header first when `header`), one line
/// each; the shards of a sweep written without headers and concatenated,
/// sorted by index, are the whole sweep's table.
pub fn write_csv<const N: usize>(
    rows: &[Row<N>],
    header: bool,
    mut out: impl std::io::Write,
) -> std::io::Result<()> {
    if header {
        writeln!(out, "{}", Row::<N>::csv_header())?;
    }
    for row in rows {
        writeln!(out, "{}", row.to_csv())?;
    }
    Ok(())
}

impl Sweep {
    /// On rayon's global pool (as many threads as cores, or
    /// `RAYON_NUM_THREADS`), silently.
    pub fn new() -> Self {
        Sweep::default()
    }

    /// On a pool of its own with `threads` ≥ 1 threads.
    pub fn threads(mut self, threads: usize) -> Result<Self, SimError> {
        if threads == 0 {
            return Err(SimError::OutOfRange {
                name: "threads",
                value: 0.0,
                rule: ">= 1",
            });
        }
        self.threads = Some(threads);
        Ok(self)
    }

    /// Calls `f(done, total)` after each finished run (from the worker
    /// threads, in completion order: keep it cheap, e.g. a progress bar).
    pub fn progress(mut self, f: impl Fn(usize, usize) + Send + Sync + 'static) -> Self {
        self.progress = Some(Arc::new(f));
        self
    }

    /// Runs shard `index` of `count` alone: case k when k mod `count` =
    /// `index` (see [`Shard`]). [`Sweep::map`], [`Sweep::run`] and
    /// [`Sweep::run_adaptive`] then return that share's results, in input
    /// order; [`Sweep::map_indexed`] and [`Sweep::run_rows`] keep each
    /// case's index among all the cases.
    ///
    /// ```
    /// use blf_runtime::sim::Sweep;
    ///
    /// let cases: Vec<u32> = (0..10).collect();
    /// let share = Sweep::new().shard(1, 3)?.map_indexed(&cases, |k| k * k)?;
    /// assert_eq!(share, [(1, 1), (4, 16), (7, 49)]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn shard(self, index: usize, count: usize) -> Result<Self, ShardError> {
        Ok(self.with_shard(Shard::new(index, count)?))
    }

    /// Runs `shard`'s share alone (`Shard::from_env()` gives the one of a
    /// job array's task); see [`Sweep::shard`].
    pub fn with_shard(mut self, shard: Shard) -> Self {
        self.shard = Some(shard);
        self
    }

    /// `f` on every case of the sweep's share (all of them unless
    /// sharded) in parallel, the results in the order of `cases`.
    /// Fails only if a pool of the requested size cannot be made.
    pub fn map<T, R>(&self, cases: &[T], f: impl Fn(&T) -> R + Sync) -> Result<Vec<R>, SimError>
    where
        T: Sync,
        R: Send,
    {
        let rows = self.map_indexed(cases, f)?;
        Ok(rows.into_iter().map(|(_, r)| r).collect())
    }

    /// [`Sweep::map`] with each result's index in `cases`.
    pub fn map_indexed<T, R>(
        &self,
        cases: &[T],
        f: impl Fn(&T) -> R + Sync,
    ) -> Result<Vec<(usize, R)>, SimError>
    where
        T: Sync,
        R: Send,
    {
        self.map_with(cases, || (), |(), case| f(case))
    }

    /// [`Sweep::map_indexed`] with a scratch value `init()` a worker hands
    /// from one case to the next (a trajectory's memory, say).
    fn map_with<T, B, R>(
        &self,
        cases: &[T],
        init: impl Fn() -> B + Sync + Send,
        f: impl Fn(&mut B, &T) -> R + Sync,
    ) -> Result<Vec<(usize, R)>, SimError>
    where
        T: Sync,
        R: Send,
    {
        let mine: Vec<usize> = (0..cases.len())
            .filter(|&k| self.shard.is_none_or(|s| s.contains(k)))
            .collect();
        let done = AtomicUsize::new(0);
        let total = mine.len();
        let each = |scratch: &mut B, &k: &usize| {
            let r = f(scratch, &cases[k]);
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = &self.progress {
                p(n, total);
            }
            (k, r)
        };
        let all = || mine.par_iter().map_init(&init, each).collect();
        match self.threads {
            None => Ok(all()),
            Some(n) => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|_| SimError::OutOfRange {
                        name: "threads",
                        value: n as f64,
                        rule: "a thread pool of this size could not be started",
                    })?;
                Ok(pool.install(all))
            }
        }
    }

    /// Simulates `law(&case.gains)` from `case.x0` on `plant` through `rig`
    /// for every case; each result is the run's [`Metrics`] (against
    /// `bounds`) or the error that stopped it.
    #[allow(clippy::too_many_arguments)]
    pub fn run<const N: usize, P, C, S, L>(
        &self,
        plant: &P,
        law: impl Fn(&Gains<N>) -> C + Sync,
        bounds: &Bounds,
        reference: &S,
        settings: &Settings,
        rig: &Rig<N>,
        cases: &[Case<N>],
    ) -> Result<Vec<Result<Metrics, SimError>>, SimError>
    where
        P: StrictFeedback<N> + Sync,
        C: Controller<N, L>,
        S: Signal + Sync,
        L: Scalar,
    {
        let rows = self.run_rows(plant, law, bounds, reference, settings, rig, cases)?;
        Ok(rows.into_iter().map(|row| row.result).collect())
    }

    /// [`Sweep::run`] as the rows of a table: each case with its index
    /// among `cases` and its result ([`write_csv`] writes them).
    #[allow(clippy::too_many_arguments)]
    pub fn run_rows<const N: usize, P, C, S, L>(
        &self,
        plant: &P,
        law: impl Fn(&Gains<N>) -> C + Sync,
        bounds: &Bounds,
        reference: &S,
        settings: &Settings,
        rig: &Rig<N>,
        cases: &[Case<N>],
    ) -> Result<Vec<Row<N>>, SimError>
    where
        P: StrictFeedback<N> + Sync,
        C: Controller<N, L>,
        S: Signal + Sync,
        L: Scalar,
    {
        // One trajectory's memory a worker, reused run after run: a fresh
        // 3.2 MB a run cost a worker thread its page faults every time.
        let results = self.map_with(cases, Trajectory::new, |buffer, case| {
            let law = law(&case.gains);
            let run = simulate_on_into(
                plant,
                &law,
                reference,
                case.x0,
                settings,
                rig,
                core::mem::take(buffer),
            )
            .map_err(|f| f.error)?;
            let metrics = Metrics::of(&run, bounds).ok_or(EMPTY_RUN);
            *buffer = run;
            metrics
        })?;
        Ok(results
            .into_iter()
            .map(|(index, result)| Row {
                index,
                case: cases[index],
                result,
            })
            .collect())
    }

    /// [`Sweep::run`] for an adaptive law: `law(&case.gains)` from
    /// `case.x0` and the estimate `theta_hat0` on `plant` through `rig`
    /// (as [`simulate_adaptive_on`]: on a rig with a hold the estimate
    /// steps once a sample) for every case; each result is the run's
    /// [`Metrics`] and final θ̂, or the error that stopped it.
    ///
    /// ```
    /// use blf_runtime::prelude::*;
    /// use blf_runtime::signal::constant;
    /// use blf_runtime::sim::{Rig, Settings, Sweep, grid};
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
    /// let bounds = Bounds::new(0.5, 0.5)?;
    /// let model = cart::Params { d: 0.0 };
    /// let cases = grid(&[[0.0, 0.0], [0.2, 0.0]], &[Gains::new([1.0, 2.0])?]);
    /// let results = Sweep::new().run_adaptive(
    ///     &cart::Plant::new(cart::Params { d: 2.0 }),
    ///     |gains| cart::Unified::new(*gains, bounds, model, Adaptation::new([4.0]).unwrap()),
    ///     &bounds,
    ///     &constant(0.1),
    ///     [0.0],
    ///     &Settings::new(30.0, 0.1)?,
    ///     &Rig::new().zoh(1e-3, 0.0)?.saturation(5.0)?,
    ///     &cases,
    /// )?;
    /// for r in &results {
    ///     let r = r.as_ref().unwrap();
    ///     assert!(r.metrics.inside_barrier() && (r.theta_hat[0] - 2.0).abs() < 1e-2);
    /// }
    /// # Ok::<(), blf_runtime::Error>(())
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn run_adaptive<const N: usize, const Q: usize, const M: usize, P, C, S>(
        &self,
        plant: &P,
        law: impl Fn(&Gains<N>) -> C + Sync,
        bounds: &Bounds,
        reference: &S,
        theta_hat0: [f64; Q],
        settings: &Settings,
        rig: &Rig<N>,
        cases: &[Case<N>],
    ) -> Result<Vec<Result<AdaptiveOutcome<Q>, SimError>>, SimError>
    where
        P: StrictFeedback<N> + Sync,
        C: AdaptiveController<N, Q> + AugmentedState<M>,
        S: Signal + Sync,
    {
        self.map(cases, |case| {
            let law = law(&case.gains);
            let run =
                simulate_adaptive_on(plant, &law, reference, case.x0, theta_hat0, settings, rig)
                    .map_err(|f| f.error)?;
            let metrics = Metrics::of(run.trajectory(), bounds).ok_or(EMPTY_RUN)?;
            let theta_hat = *run.theta_hat().last().ok_or(EMPTY_RUN)?;
            Ok(AdaptiveOutcome { metrics, theta_hat })
        })
    }
}

/// [`Sweep::run`] on rayon's global pool, without progress reports: each
/// case's [`Metrics`] or the error that stopped it, in input order.
///
/// # Errors
///
/// Only if rayon cannot run (see [`Sweep::map`]).
#[allow(clippy::too_many_arguments)]
pub fn sweep<const N: usize, P, C, S, L>(
    plant: &P,
    law: impl Fn(&Gains<N>) -> C + Sync,
    bounds: &Bounds,
    reference: &S,
    settings: &Settings,
    rig: &Rig<N>,
    cases: &[Case<N>],
) -> Result<Vec<Result<Metrics, SimError>>, SimError>
where
    P: StrictFeedback<N> + Sync,
    C: Controller<N, L>,
    S: Signal + Sync,
    L: Scalar,
{
    Sweep::new().run(plant, law, bounds, reference, settings, rig, cases)
}

#[cfg(test)]
mod tests {
    use super::super::simulate_on;
    use super::super::testing::{Proportional, Scalar1, Zero};
    use super::*;

    /// ẋ = u under u = −κ(x − y_d): z1 = x(0)·e^(−κt); |z1| ≥ 1 is outside.
    const INTEGRATOR: Scalar1 = Scalar1 { a: 0.0 };

    fn p(k: f64) -> Proportional {
        Proportional { k, limit: 1.0 }
    }

    #[test]
    fn results_in_input_order_with_failures_in_place() {
        let x0 = [[0.5], [1.5], [-0.25]];
        let gains = [Gains::new([1.0]).unwrap(), Gains::new([3.0]).unwrap()];
        let cases = grid(&x0, &gains);
        assert_eq!(cases.len(), 6);
        assert_eq!(cases[1].x0, [0.5]);
        assert_eq!(cases[1].gains.as_array(), &[3.0]);
        let s = Settings::new(1.0, 0.1).unwrap();
        let b = Bounds::new(1.0, 1.0).unwrap();
        let calls = Arc::new(AtomicUsize::new(0));
        let seen = calls.clone();
        for threads in [1, 2] {
            let sweep = Sweep::new().threads(threads).unwrap().progress({
                let seen = seen.clone();
                move |done, total| {
                    assert!(done <= total && total == 6);
                    seen.fetch_add(1, Ordering::Relaxed);
                }
            });
            let out = sweep
                .run(
                    &INTEGRATOR,
                    |g| p(g.as_array()[0]),
                    &b,
                    &Zero,
                    &s,
                    &Rig::new(),
                    &cases,
                )
                .unwrap();
            for (case, r) in cases.iter().zip(&out) {
                let (x, k) = (case.x0[0], case.gains.as_array()[0]);
                match r {
                    // peak |u| = κ|x(0)| at t = 0; IAE the trapezoidal sum of
                    // |x0|e^(−κt) over the samples t = 0, 0.1, …, 1.
                    Ok(m) => {
                        assert!((m.peak_abs_u - k * x.abs()).abs() < 1e-12);
                        let z = |j: usize| x.abs() * (-k * j as f64 * 0.1).exp();
                        let iae: f64 = (1..=10).map(|j| 0.05 * (z(j - 1) + z(j))).sum();
                        assert!((m.iae - iae).abs() < 1e-8 * iae, "{} vs {iae}", m.iae);
                    }
                    Err(e) => {
                        assert_eq!(x, 1.5, "{e}");
                        assert!(matches!(e, SimError::InitialState(_)));
                    }
                }
            }
        }
        assert_eq!(calls.load(Ordering::Relaxed), 12);
        let plain = sweep(
            &INTEGRATOR,
            |g| p(g.as_array()[0]),
            &b,
            &Zero,
            &s,
            &Rig::new(),
            &cases,
        );
        assert_eq!(plain.unwrap().len(), cases.len());
        assert!(Sweep::new().threads(0).is_err());
    }

    /// ẋ = u against a plant 20 % off: the mismatch case of a sweep.
    struct Heavy;
    impl StrictFeedback<1> for Heavy {
        fn f(&self, _x: &[f64; 1]) -> [f64; 1] {
            [0.0]
        }
        fn g(&self, _x: &[f64; 1]) -> [f64; 1] {
            [0.8]
        }
    }

    #[test]
    fn sweeps_over_rigs_and_plants_are_deterministic_for_a_seed() {
        // Cases: (noise seed, load d, mismatched plant?).
        let cases: Vec<(u64, f64, bool)> = (0..8)
            .map(|k| (k % 3, 0.1 * (k % 2) as f64, k % 4 == 0))
            .collect();
        let s = Settings::new(2.0, 0.05).unwrap();
        let go = |threads: usize| {
            Sweep::new()
                .threads(threads)
                .unwrap()
                .map(&cases, |&(seed, load, heavy)| {
                    let rig = Rig::new()
                        .zoh(0.01, 0.0)?
                        .noise([0.01], seed)?
                        .disturbance(move |_t, _x| [load]);
                    let run = if heavy {
                        simulate_on(&Heavy, &p(2.0), &Zero, [0.5], &s, &rig)
                    } else {
                        simulate_on(&INTEGRATOR, &p(2.0), &Zero, [0.5], &s, &rig)
                    };
                    run.map(|r| r.x().to_vec()).map_err(|f| f.error)
                })
                .unwrap()
        };
        let (a, b) = (go(2), go(1));
        assert_eq!(a, b, "the same seeds give the same runs on 1 and 2 threads");
        let x = |k: usize| a[k].as_ref().unwrap();
        // Cases 0 and 3 share seed 0 and load 0 but 0 is on the heavy plant.
        assert_ne!(x(0), x(3));
        // The load leaves an offset d/κ = 0.05 at the end (g = 1).
        let end = |k: usize| x(k).last().unwrap()[0];
        assert!((end(1) - 0.05).abs() < 0.03, "{}", end(1));
        assert!(end(2).abs() < 0.03, "{}", end(2));
        // A disturbance that is NaN is a typed error, not a NaN state.
        let bad = Rig::new().disturbance(|_t, _x| [f64::NAN]);
        let f = simulate_on(&INTEGRATOR, &p(1.0), &Zero, [0.5], &s, &bad).unwrap_err();
        assert!(
            matches!(
                f.error,
                SimError::StepSizeCollapse {
                    cause: ControlError::NonFiniteResult { quantity: "dx/dt" },
                    ..
                } | SimError::InitialState(ControlError::NonFiniteResult { quantity: "dx/dt" })
            ),
            "{:?}",
            f.error
        );
    }

    #[test]
    fn shards_run_their_share_and_keep_the_global_index() {
        let x0 = [[0.5], [1.5], [-0.25], [0.75], [0.1]];
        let cases = grid(&x0, &[Gains::new([1.0]).unwrap()]);
        let s = Settings::new(1.0, 0.1).unwrap();
        let b = Bounds::new(1.0, 1.0).unwrap();
        let rows = |sweep: Sweep| {
            sweep
                .run_rows(
                    &INTEGRATOR,
                    |g| p(g.as_array()[0]),
                    &b,
                    &Zero,
                    &s,
                    &Rig::new(),
                    &cases,
                )
                .unwrap()
        };
        let all = rows(Sweep::new());
        assert_eq!(
            all.iter().map(|r| r.index).collect::<Vec<_>>(),
            [0, 1, 2, 3, 4]
        );
        let mut merged = Vec::new();
        for index in 0..2 {
            let share = rows(Sweep::new().threads(2).unwrap().shard(index, 2).unwrap());
            assert!(share.iter().all(|r| r.index % 2 == index));
            merged.extend(share);
        }
        merged.sort_by_key(|r| r.index);
        assert_eq!(merged, all);
        // The table: a header and a line a row; x0 = 1.5 starts outside.
        let mut text = Vec::new();
        write_csv(&all, true, &mut text).unwrap();
        let text = String::from_utf8(text).unwrap();
        assert_eq!(text.lines().count(), 6);
        assert!(text.lines().nth(2).unwrap().starts_with("1,1.5,1.0,,"));
        assert!(
            text.lines()
                .nth(1)
                .unwrap()
                .starts_with("0,0.5,1.0,0.5,0.0,")
        );
        let share = Sweep::new()
            .shard(2, 3)
            .unwrap()
            .map(&cases, |c| c.x0[0])
            .unwrap();
        assert_eq!(share, [-0.25]);
        assert!(Sweep::new().shard(3, 3).is_err());
    }

    #[test]
    fn map_keeps_order() {
        let v: Vec<u64> = (0..1000).collect();
        let out = Sweep::new().threads(2).unwrap().map(&v, |k| k * k).unwrap();
        assert!(out.iter().enumerate().all(|(i, &s)| s == (i * i) as u64));
    }
}
