//! A parallel sweep of the paper's example 1 (a): x1(0) × κ1 (κ2 = 1,
//! x2(0) = 1.5, 20 s), the unified law in the ideal loop and on a rig
//! (100 Hz zero-order hold, |u| ≤ 20). Heat maps of peak |u| with the runs
//! that violated the constraint (or stopped at the barrier) crossed out,
//! and a CSV table of every run (examples/rig/ex1_sweep.rs).
//!
//! `cargo run --release --example sweep [-- --out DIR] [--csv FILE]`
//! (default `target/sweep`, the table in `DIR/ex1a_sweep.csv`); progress
//! on stderr. In a job array (`SLURM_ARRAY_TASK_ID`/`_COUNT`,
//! `JOB_COMPLETION_INDEX` with `BLF_SHARD_COUNT`, or `BLF_SHARD_INDEX`/
//! `BLF_SHARD_COUNT`) it runs its task's share of the cases and writes
//! only its rows, without a header and without heat maps (see
//! docs/hardware.md for the scripts and the merge).

use std::path::PathBuf;
use std::time::Instant;

use blf_runtime::metrics::Metrics;
use blf_runtime::plot::{HeatMap, plot_heatmap};
use blf_runtime::sim::{Row, Shard, SimError, Sweep};

#[allow(dead_code)]
#[path = "paper/cases.rs"]
mod cases;
#[path = "rig/ex1_sweep.rs"]
mod ex1_sweep;
use ex1_sweep::{KAPPA1S, X1S};

const KY: f64 = 0.56;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |flag: &str| -> Res<Option<PathBuf>> {
        match args.iter().position(|a| a == flag) {
            Some(i) => Ok(Some(PathBuf::from(
                args.get(i + 1).ok_or(format!("{flag} needs a path"))?,
            ))),
            None => Ok(None),
        }
    };
    let out = arg("--out")?.unwrap_or_else(|| PathBuf::from("target/sweep"));
    let csv_path = arg("--csv")?.unwrap_or_else(|| out.join("ex1a_sweep.csv"));
    std::fs::create_dir_all(&out)?;
    let shard = Shard::from_env()?;
    if let Some(s) = shard {
        eprintln!(
            "shard {} of {}: this task's rows only",
            s.index(),
            s.count()
        );
    }
    let start = Instant::now();
    let runs = ex1_sweep::run(20.0, |name| {
        let name = name.to_string();
        // One line a sweep, rewritten in place as its runs finish.
        let sweep = Sweep::new().progress(move |done, total| {
            eprint!("\r{name}: {done}/{total} runs");
            if done == total {
                eprintln!();
            }
        });
        match shard {
            Some(s) => sweep.with_shard(s),
            None => sweep,
        }
    })?;
    let secs = start.elapsed().as_secs_f64();
    let count: usize = runs.iter().map(|(_, rows)| rows.len()).sum();
    eprintln!(
        "{count} runs of 20 s in {secs:.2} s ({:.1} runs/s)",
        count as f64 / secs
    );
    if let Some(parent) = csv_path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::write(&csv_path, ex1_sweep::csv(&runs, shard.is_none()))?;
    let violated = |r: &Result<Metrics, SimError>| match r {
        Ok(m) => !(m.constraint_held(KY) && m.inside_barrier()),
        Err(_) => true,
    };
    for (name, rows) in &runs {
        let failed = rows.iter().filter(|row| violated(&row.result)).count();
        println!(
            "{name}: {failed} of {} runs violated the constraint or stopped at the barrier",
            rows.len()
        );
        if shard.is_none() {
            heat_map(name, rows, &violated, &out)?;
        }
    }
    println!("the table is in {}", csv_path.display());
    if shard.is_none() {
        println!("heat maps are in {}", out.display());
    }
    Ok(())
}

/// Peak |u| over the grid, the violated runs crossed out.
fn heat_map(
    name: &str,
    rows: &[Row<2>],
    violated: &impl Fn(&Result<Metrics, SimError>) -> bool,
    out: &std::path::Path,
) -> Res<()> {
    // Rows: κ1; columns: x1(0) (cases are x0-major).
    let cell = |i: usize, j: usize| &rows[i * KAPPA1S.len() + j].result;
    let map = HeatMap {
        // The run's name as written: its underscores escaped.
        title: format!(
            "Example 1 (a), unified, {}: peak |u| (× = constraint violated)",
            name.replace('_', "\\_")
        ),
        x_label: "x1(0)".into(),
        y_label: "κ1".into(),
        x: X1S.to_vec(),
        y: KAPPA1S.to_vec(),
        values: (0..KAPPA1S.len())
            .map(|j| {
                (0..X1S.len())
                    .map(|i| cell(i, j).as_ref().ok().map(|m| m.peak_abs_u))
                    .collect()
            })
            .collect(),
        marked: (0..KAPPA1S.len())
            .map(|j| (0..X1S.len()).map(|i| violated(cell(i, j))).collect())
            .collect(),
        log: true,
    };
    for ext in ["png", "svg"] {
        plot_heatmap(&map, out.join(format!("ex1a_sweep_{name}.{ext}")))?;
    }
    Ok(())
}
