//! Sweep throughput: simulations per second of the paper's example 1 (a)
//! (unified law, 20 s, Dormand–Prince at the default rtol 1e-9 / atol
//! 1e-12, sampled every 1 ms) on 1 and 2 threads, interleaved in one run.
//! `python3 benches/scipy_sweep.py` times the same simulation with SciPy's
//! `solve_ivp` (RK45, the same method and tolerances) for the README's
//! side-by-side ratio.
//!
//! `cargo bench --bench sweep`

#![allow(clippy::too_many_arguments, unused_variables, dead_code)]

#[path = "eval.rs"]
#[allow(unused)]
mod eval;

use blf_runtime::prelude::*;
use blf_runtime::signal::{constant, sine};
use blf_runtime::sim::{Rig, Settings, Sweep, grid};
use criterion::{Criterion, Throughput};
use eval::ex1;

/// Runs per sweep: 8 copies of case (a), so that both threads stay busy.
const RUNS: usize = 8;

fn main() {
    let bounds = Bounds::new(0.46, 0.06).expect("bounds");
    let gains = Gains::new([1.0, 1.0]).expect("gains");
    let cases = grid(&[[-0.14, 1.5]; RUNS], &[gains]);
    let settings = Settings::new(20.0, 1e-3).expect("settings");
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let rig = Rig::new();
    let (cases, yd, rig) = (&cases, &yd, &rig);
    let run = |threads: usize| {
        let sweep = Sweep::new().threads(threads).expect("threads");
        move || {
            let out = sweep
                .run(
                    &ex1::Plant,
                    |g| ex1::Unified::new(*g, bounds),
                    &bounds,
                    yd,
                    &settings,
                    rig,
                    cases,
                )
                .expect("pool");
            out.iter()
                .map(|r| r.as_ref().map_or(f64::NAN, |m| m.peak_abs_u))
                .sum::<f64>()
        }
    };
    let (mut one, mut two) = (run(1), run(2));
    let mut c = Criterion::default().configure_from_args().sample_size(10);
    {
        let mut g = c.benchmark_group("sweep_ex1a_20s");
        g.throughput(Throughput::Elements(RUNS as u64));
        g.bench_function("threads_1", |b| b.iter(&mut one));
        g.bench_function("threads_2", |b| b.iter(&mut two));
        g.finish();
    }
    let ns = eval::paired(
        "sweep_ex1a_20s (ns per simulation)",
        RUNS,
        &mut [("threads_1", &mut one), ("threads_2", &mut two)],
    );
    println!(
        "simulations per second: 1 thread {:.1}, 2 threads {:.1}",
        1e9 / ns[0],
        1e9 / ns[1]
    );
    c.final_summary();
}
