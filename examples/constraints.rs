//! Constraints beyond the output, and bounds that move.
//!
//! 1. The DC-motor arm of docs/hardware.md on its rig (1 kHz zero-order
//!    hold, ±12 V, a load step, noise, J +20 %), with and without a barrier
//!    on z3 = i − α2, the current's error to the current the law asks for.
//! 2. A funnel: z1's bounds narrow from ±0.5 to ±0.05 within 3 s
//!    (`time_varying_bounds`), against laws with constant bounds: ±0.05
//!    from the start (which cannot start where the funnel starts) and ±0.5
//!    throughout (which starts, but promises nothing tighter).
//!
//! `cargo run --release --example constraints [-- --out DIR]` (default
//! `target/constraints`) prints the tables of docs/constraints.md and writes
//! PNG + SVG figures and CSV.

use std::path::{Path, PathBuf};

use blf_runtime::Trajectory;
use blf_runtime::metrics::{Metrics, barrier_margins, peak_abs_state, settling_time_within};
use blf_runtime::plot::{Curve, PlotOptions, plot_lines};
use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, envelope, from_fn, sine};
use blf_runtime::sim::{Rig, Settings, simulate, simulate_on};

#[path = "rig/arm.rs"]
#[macro_use]
mod arm_plant;

arm!(
    /// The arm as the law is designed.
    arm,
    0.05
);
arm!(
    /// The same design with a barrier on z3 as well.
    arm_z3,
    0.05,
    barrier(z3)
);
arm!(
    /// The arm as built: the inertia is 20 % larger than the model's.
    arm_true,
    0.06
);

blf_test_support::ex1!(
    /// The paper's example 1 with bounds that move.
    mod ex1_funnel: f64,
    time_varying_bounds
);
blf_test_support::ex1!(
    /// The paper's example 1 with constant bounds, κ̃₁ = (ka + kb)/4 as the
    /// moving law has.
    mod ex1_fixed: f64,
    laws(unified(kappa_tilde = tight))
);

/// The true inertia (kg·m²) and the load torque (N·m) at t ≥ 2 s, as in
/// examples/hardware.rs.
const J_TRUE: f64 = 0.06;
const LOAD: f64 = 0.3;

/// z3's barrier: the current at most `Z3_ABOVE` A above what the law asks
/// for, and at most `Z3_BELOW` A below it (the start, at rest, is 66.6 A
/// below the law's first demand: far from −200 A, where the barrier term
/// would ask for more than a 1 kHz hold can deliver).
const Z3_BELOW: f64 = 200.0;
const Z3_ABOVE: f64 = 4.0;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let out = match args.iter().position(|a| a == "--out") {
        Some(i) => PathBuf::from(args.get(i + 1).ok_or("--out needs a directory")?),
        None => PathBuf::from("target/constraints"),
    };
    std::fs::create_dir_all(&out)?;
    arm_current(&out)?;
    funnel(&out)?;
    println!("figures and CSV are in {}", out.display());
    Ok(())
}

/// One column of a run: `(t, values)`.
fn column<const N: usize>(run: &Trajectory<N>, f: impl Fn(usize) -> f64) -> (Vec<f64>, Vec<f64>) {
    (run.t().to_vec(), (0..run.len()).map(f).collect())
}

fn arm_current(out: &Path) -> Res<()> {
    let ky = 0.6;
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(ky)?;
    let gains = Gains::new([2.0, 10.0, 10.0])?;
    let z3 = Bounds::new(Z3_BELOW, Z3_ABOVE)?;
    let plain = arm::Unified::new(gains, bounds);
    // Step 1 as the plain law has it (the paper's κ̃₁); κ̃₃ = (a₃ + b₃)/4,
    // the smallest that keeps the guarantee (the paper's max²/min would
    // be 10⁴ here).
    let kappa_tilde = [bounds.kappa_tilde_paper(), (Z3_BELOW + Z3_ABOVE) / 4.0];
    let with_z3 = arm_z3::Unified::with_kappa_tilde(gains, [bounds, z3], kappa_tilde)?;
    let x0 = [-0.25, 0.0, 0.0];
    let settings = Settings::new(10.0, 1e-3)?;
    let load = move |t: f64, _x: &[f64; 3]| [0.0, if t >= 2.0 { -LOAD / J_TRUE } else { 0.0 }, 0.0];
    let rigs = [
        ("continuous", Rig::new()),
        ("1 kHz ZOH", Rig::new().zoh(1e-3, 0.0)?),
        (
            "1 kHz ZOH, ±12 V",
            Rig::new().zoh(1e-3, 0.0)?.saturation(12.0)?,
        ),
        (
            "1 kHz ZOH, ±12 V, load, noise, J +20 %",
            Rig::new()
                .zoh(1e-3, 0.0)?
                .saturation(12.0)?
                .disturbance(load)
                .noise([2e-4, 5e-3, 5e-3], 1)?,
        ),
    ];
    println!("## DC-motor arm, kappa = (2, 10, 10), with and without −200 A < z3 < 4 A\n");
    println!(
        "| law | rig | peak \\|i\\| (A) | max z3 (A) | peak \\|u\\| (V) | max \\|z1\\| (rad) | IAE | result |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut kept = Vec::new();
    for (law_name, barrier) in [("unified", false), ("unified, barrier(z3)", true)] {
        for (rig_name, rig) in &rigs {
            // The true arm on the rig with the load; the model on the others.
            let full = rig_name.contains("load");
            let run = match (barrier, full) {
                (false, false) => simulate_on(&arm::Plant, &plain, &yd, x0, &settings, rig),
                (false, true) => simulate_on(&arm_true::Plant, &plain, &yd, x0, &settings, rig),
                (true, false) => simulate_on(&arm::Plant, &with_z3, &yd, x0, &settings, rig),
                (true, true) => simulate_on(&arm_true::Plant, &with_z3, &yd, x0, &settings, rig),
            };
            match run {
                Ok(run) => {
                    let m = Metrics::of(&run, &bounds).ok_or("empty run")?;
                    let z3_margin = barrier_margins(&run, &[(3, z3)]).ok_or("empty run")?[0];
                    let max_z3 = run
                        .out()
                        .iter()
                        .map(|o| o.z[2])
                        .fold(f64::NEG_INFINITY, f64::max);
                    let max_z1 = run.z1().map(f64::abs).fold(0.0, f64::max);
                    let held = m.constraint_held(ky)
                        && m.inside_barrier()
                        && (!barrier || z3_margin.inside());
                    println!(
                        "| {law_name} | {rig_name} | {:.3} | {max_z3:.3} | {:.3} | {max_z1:.4} | {:.4} | {} |",
                        peak_abs_state(&run).ok_or("empty run")?[2],
                        m.peak_abs_u,
                        m.iae,
                        if held {
                            "constraints held"
                        } else {
                            "**a constraint failed**"
                        }
                    );
                    if rig_name.ends_with("ZOH") {
                        kept.push((format!("{law_name}, {rig_name}"), run));
                    }
                }
                Err(f) => println!(
                    "| {law_name} | {rig_name} | – | – | – | – | – | **stopped**: {} |",
                    f.error
                ),
            }
        }
    }
    println!();
    let curves = |f: &dyn Fn(&Trajectory<3>, usize) -> f64| -> Vec<Curve> {
        kept.iter()
            .map(|(name, run)| {
                let (t, y) = column(run, |k| f(run, k));
                Curve::new(name.as_str(), t, y)
            })
            .collect()
    };
    let mut z3_curves = curves(&|run, k| run.out()[k].z[2]);
    let t = kept.first().ok_or("no run finished")?.1.t().to_vec();
    z3_curves.push(Curve::new("z3 < 4 A", t.clone(), vec![Z3_ABOVE; t.len()]).dashed());
    for ext in ["png", "svg"] {
        let opts = PlotOptions::new("DC-motor arm at 1 kHz: the current i = x3")
            .size(1000, 500)
            .t_max(1.0);
        plot_lines(
            &curves(&|run, k| run.x()[k][2]),
            &opts,
            "time t [s]",
            "i [A]",
            out.join(format!("arm_current.{ext}")),
        )?;
        let opts = PlotOptions::new("DC-motor arm at 1 kHz: z3 = i − α2")
            .size(1000, 500)
            .t_max(1.0);
        plot_lines(
            &z3_curves,
            &opts,
            "time t [s]",
            "z3 [A]",
            out.join(format!("arm_z3.{ext}")),
        )?;
    }
    for (name, run) in &kept {
        let file = if name.contains("barrier") {
            "arm_z3_zoh.csv"
        } else {
            "arm_zoh.csv"
        };
        blf_runtime::csv::save_csv(run, out.join(file))?;
    }
    Ok(())
}

/// The funnel's half-width w(t) = 0.05 + 0.45·e^(−t/0.6) and its
/// derivatives: 0.5 at t = 0, 0.053 at t = 3 s.
fn width(t: f64, k: usize) -> f64 {
    let tau = 0.6f64;
    let e = 0.45 * (-1.0 / tau).powi(k as i32) * (-t / tau).exp();
    if k == 0 { 0.05 + e } else { e }
}

fn funnel(out: &Path) -> Res<()> {
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let lower = from_fn(|t, k| yd.derivative(t, k) - width(t, k));
    let upper = from_fn(|t, k| yd.derivative(t, k) + width(t, k));
    let inside = envelope(yd, lower, upper);
    let gains = Gains::new([1.0, 1.0])?;
    let moving = ex1_funnel::Unified::new(gains);
    let narrow = ex1_fixed::Unified::new(gains, Bounds::new(0.05, 0.05)?);
    let wide = ex1_fixed::Unified::new(gains, Bounds::new(0.5, 0.5)?);
    // z1(0) = −0.4: inside ±0.5, outside ±0.05.
    let x0 = [-0.2, 0.0];
    let settings = Settings::new(10.0, 1e-3)?;
    let funnel_run = simulate(&ex1_funnel::Plant, &moving, &inside, x0, &settings)?;
    let wide_run = simulate(&ex1_fixed::Plant, &wide, &yd, x0, &settings)?;
    let narrow_start = simulate(&ex1_fixed::Plant, &narrow, &yd, x0, &settings);
    println!("## A funnel: z1's bounds ±(0.05 + 0.45 e^(−t/0.6)) on example 1, z1(0) = −0.4\n");
    println!(
        "| law | peak \\|u\\| | min margin to the funnel | max \\|z1\\| for t ≥ 3 s | \\|z1\\| < 0.05 from (s) | result |"
    );
    println!("|---|---|---|---|---|---|");
    // The funnel's margin at every sample, for each run.
    let funnel_margin = |run: &Trajectory<2>| {
        run.t()
            .iter()
            .zip(run.z1())
            .map(|(&t, z)| width(t, 0) - z.abs())
            .fold(f64::INFINITY, f64::min)
    };
    for (name, run) in [
        ("moving bounds (the funnel)", &funnel_run),
        ("constant ±0.5", &wide_run),
    ] {
        let m = Metrics::of(run, &Bounds::new(0.5, 0.5)?).ok_or("empty run")?;
        let late = run
            .t()
            .iter()
            .zip(run.z1())
            .filter(|(t, _)| **t >= 3.0)
            .map(|(_, z)| z.abs())
            .fold(0.0, f64::max);
        let margin = funnel_margin(run);
        let within = settling_time_within(run, 0.05).map_or("never".into(), |t| format!("{t:.3}"));
        println!(
            "| {name} | {:.3} | {margin:+.4} | {late:.2e} | {within} | {} |",
            m.peak_abs_u,
            if margin > 0.0 {
                "inside the funnel"
            } else {
                "**leaves the funnel**"
            }
        );
    }
    match &narrow_start {
        Ok(_) => println!("| constant ±0.05 | | | | | starts (unexpected) |"),
        Err(f) => println!(
            "| constant ±0.05 | – | – | – | – | cannot start: {} |",
            f.error
        ),
    }
    println!();
    let (t, y) = column(&funnel_run, |k| funnel_run.x()[k][0]);
    let (tw, yw) = column(&wide_run, |k| wide_run.x()[k][0]);
    let edge = |sign: f64| {
        t.iter()
            .map(|&t| yd.derivative(t, 0) + sign * width(t, 0))
            .collect::<Vec<_>>()
    };
    let curves = [
        Curve::new("y, moving bounds", t.clone(), y),
        Curve::new("y, constant ±0.5", tw, yw),
        Curve::new("y_d + w(t)", t.clone(), edge(1.0)).dashed(),
        Curve::new("y_d − w(t)", t.clone(), edge(-1.0)).dashed(),
    ];
    for ext in ["png", "svg"] {
        let opts = PlotOptions::new("Example 1 in a funnel: bounds that narrow from ±0.5 to ±0.05")
            .size(1000, 500)
            .t_max(5.0);
        plot_lines(
            &curves,
            &opts,
            "time t [s]",
            "y",
            out.join(format!("funnel.{ext}")),
        )?;
    }
    blf_runtime::csv::save_csv(&funnel_run, out.join("funnel.csv"))?;
    Ok(())
}
