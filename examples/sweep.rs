//! A parallel sweep of the paper's example 1 (a): x1(0) × κ1 (κ2 = 1,
//! x2(0) = 1.5, 20 s), the unified law in the ideal loop and on a rig
//! (100 Hz zero-order hold, |u| ≤ 20). Heat maps of peak |u| with the runs
//! that violated the constraint (or stopped at the barrier) crossed out,
//! and a CSV of every run.
//!
//! `cargo run --release --example sweep [-- --out DIR]` (default
//! `target/sweep`); progress on stderr.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use blf_runtime::metrics::Metrics;
use blf_runtime::plot::{HeatMap, plot_heatmap};
use blf_runtime::prelude::*;
use blf_runtime::sim::{Rig, Settings, SimError, Sweep, grid};
use indicatif::{ProgressBar, ProgressStyle};

#[allow(dead_code)]
#[path = "paper/cases.rs"]
mod cases;
use cases::{ex1, ex1_bounds, yd1};

const KY: f64 = 0.56;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let out = match args.iter().position(|a| a == "--out") {
        Some(i) => PathBuf::from(args.get(i + 1).ok_or("--out needs a directory")?),
        None => PathBuf::from("target/sweep"),
    };
    std::fs::create_dir_all(&out)?;
    let x1s = [-0.25, -0.2, -0.1, 0.0, 0.1, 0.2, 0.24, 0.255];
    let kappa1s = [0.5, 1.0, 2.0, 5.0, 10.0];
    let x0: Vec<[f64; 2]> = x1s.iter().map(|&x1| [x1, 1.5]).collect();
    let gains = kappa1s
        .iter()
        .map(|&k| Gains::new([k, 1.0]))
        .collect::<Result<Vec<_>, _>>()?;
    let cases = grid(&x0, &gains);
    let bounds = ex1_bounds();
    // Tighter than the default rtol 1e-9: x1(0) = −0.25 with κ1 = 10 rides
    // the barrier under saturation, and its verdict settles (it crosses,
    // after 8 to 14 s) only from rtol 1e-10 on, where RK4 agrees.
    let settings = Settings::new(20.0, 1e-3)?.dormand_prince(1e-11, 1e-14)?;
    let mut csv = String::from("rig,x1_0,kappa1,peak_abs_u,iae,rms_z1,violated,error\n");
    for (name, rig) in [
        ("ideal", Rig::new()),
        (
            "zoh_10ms_umax_20",
            Rig::new().zoh(1e-2, 0.0)?.saturation(20.0)?,
        ),
    ] {
        let bar = ProgressBar::new(cases.len() as u64).with_style(ProgressStyle::with_template(
            "{msg} [{bar:30}] {pos}/{len} runs, {elapsed}",
        )?);
        bar.set_message(name);
        let sweep = Sweep::new().progress({
            let bar = bar.clone();
            move |done, _| bar.set_position(done as u64)
        });
        let start = Instant::now();
        let results = sweep.run(
            &ex1::Plant,
            |g| ex1::Unified::new(*g, bounds),
            &bounds,
            &yd1(),
            &settings,
            &rig,
            &cases,
        )?;
        bar.finish();
        let secs = start.elapsed().as_secs_f64();
        eprintln!(
            "{name}: {} runs of 20 s in {secs:.2} s ({:.1} runs/s)",
            cases.len(),
            cases.len() as f64 / secs
        );
        let violated = |r: &Result<Metrics, SimError>| match r {
            Ok(m) => !(m.constraint_held(KY) && m.inside_barrier()),
            Err(_) => true,
        };
        // Rows: κ1; columns: x1(0) (cases are x0-major).
        let cell = |i: usize, j: usize| &results[i * kappa1s.len() + j];
        let map = HeatMap {
            // The run's name as written: its underscores escaped.
            title: format!(
                "Example 1 (a), unified, {}: peak |u| (× = constraint violated)",
                name.replace('_', "\\_")
            ),
            x_label: "x1(0)".into(),
            y_label: "κ1".into(),
            x: x1s.to_vec(),
            y: kappa1s.to_vec(),
            values: (0..kappa1s.len())
                .map(|j| {
                    (0..x1s.len())
                        .map(|i| cell(i, j).as_ref().ok().map(|m| m.peak_abs_u))
                        .collect()
                })
                .collect(),
            marked: (0..kappa1s.len())
                .map(|j| (0..x1s.len()).map(|i| violated(cell(i, j))).collect())
                .collect(),
            log: true,
        };
        for ext in ["png", "svg"] {
            plot_heatmap(&map, out.join(format!("ex1a_sweep_{name}.{ext}")))?;
        }
        for (case, r) in cases.iter().zip(&results) {
            let (x1, k1) = (case.x0[0], case.gains.as_array()[0]);
            match r {
                Ok(m) => writeln!(
                    csv,
                    "{name},{x1},{k1},{},{},{},{},",
                    m.peak_abs_u,
                    m.iae,
                    m.rms_z1,
                    violated(r)
                )?,
                Err(e) => writeln!(csv, "{name},{x1},{k1},,,,true,\"{e}\"")?,
            }
        }
        let failed = results.iter().filter(|r| violated(r)).count();
        println!(
            "{name}: {failed} of {} runs violated the constraint or stopped at the barrier",
            results.len()
        );
    }
    std::fs::write(out.join("ex1a_sweep.csv"), csv)?;
    println!("heat maps and CSV are in {}", out.display());
    Ok(())
}
