//! "Will this law work on my rig?": the closed loop as on hardware.
//!
//! 1. A third-order DC-motor arm (angle, velocity, current) under the unified
//!    law at 1 kHz zero-order hold, ±12 V saturation, a step load torque,
//!    encoder/tachometer/current-sensor noise, and an inertia 20 % above the
//!    one the law was designed with.
//! 2. How fast must the loop run? The paper's example 1 (a) against the
//!    hold interval Ts.
//! 3. Where does saturation break it? Example 1 (a) against u_max.
//! 4. The arm's load, adapted (`adapt(load)`): the integral action that
//!    removes the offset the load leaves, on the same rig, 60 s.
//!
//! `cargo run --release --example hardware [-- --out DIR]` (default
//! `target/hardware`) prints the metrics and both tables (markdown) and
//! writes PNG + SVG figures and CSV.

use std::path::{Path, PathBuf};

use blf_runtime::metrics::{Metrics, mean_z1_from, saturation_fraction, settling_time};
use blf_runtime::plot::{
    Curve, PlotOptions, Series, plot_lines, plot_summary, plot_tracking_error,
};
use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{
    AdaptiveTrajectory, Rig, Settings, SimError, simulate, simulate_adaptive_on, simulate_on,
};

// Example 1 of the paper, as the paper example declares it.
#[allow(dead_code)]
#[path = "paper/cases.rs"]
mod cases;
use cases::ex1;

// The DC-motor arm, as examples/constraints.rs declares it too.
#[path = "rig/arm.rs"]
#[macro_use]
mod arm_plant;

arm!(
    /// The arm as the law is designed.
    arm,
    0.05
);
arm!(
    /// The design with the load torque as an unknown, adapted.
    load arm_load,
    0.05,
    adapt(load)
);
arm!(
    /// The arm as built: the inertia is 20 % larger than the model's.
    arm_true,
    0.06
);

/// The true inertia (kg·m²), for the load torque's effect on θ̈.
const J_TRUE: f64 = 0.06;

/// The load torque (N·m) that steps in at t = 2 s, on ẋ2 of the true arm.
const LOAD: f64 = 0.3;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

fn main() -> Res<()> {
    let args: Vec<String> = std::env::args().collect();
    let out = match args.iter().position(|a| a == "--out") {
        Some(i) => PathBuf::from(args.get(i + 1).ok_or("--out needs a directory")?),
        None => PathBuf::from("target/hardware"),
    };
    std::fs::create_dir_all(&out)?;
    arm_on_hardware(&out)?;
    arm_adapts_its_load(&out)?;
    ex1_against_ts(&out)?;
    ex1_against_u_max()?;
    println!("figures and CSV are in {}", out.display());
    Ok(())
}

fn arm_on_hardware(out: &Path) -> Res<()> {
    let ky = 0.6;
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(ky)?;
    let law = arm::Unified::new(Gains::new([2.0, 10.0, 10.0])?, bounds);
    let x0 = [-0.25, 0.0, 0.0];
    let settings = Settings::new(10.0, 1e-3)?;
    let rig = Rig::new()
        .zoh(1e-3, 0.0)?
        .saturation(12.0)?
        .disturbance(move |t, _x| [0.0, if t >= 2.0 { -LOAD / J_TRUE } else { 0.0 }, 0.0])
        .noise([2e-4, 5e-3, 5e-3], 1)?;
    let ideal = simulate(&arm::Plant, &law, &yd, x0, &settings)?;
    let rig_run = simulate_on(&arm_true::Plant, &law, &yd, x0, &settings, &rig)?;
    println!(
        "## DC-motor arm, unified law, kappa = (2, 10, 10), ka = {:.3}, kb = {:.3}\n",
        bounds.ka(),
        bounds.kb()
    );
    println!(
        "| run | peak \\|u\\| (V) | max \\|z1\\| (rad) | RMS z1 after 1 s | IAE | ∫u² | time at \\|u\\| ≥ 12 V | constraint held |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (name, run) in [
        ("ideal: continuous, no limits, exact model", &ideal),
        (
            "1 kHz ZOH, ±12 V, 0.3 N·m load at 2 s, noise, J +20 %",
            &rig_run,
        ),
    ] {
        let m = Metrics::of(run, &bounds).ok_or("empty run")?;
        let after: Vec<f64> = run
            .t()
            .iter()
            .zip(run.z1())
            .filter(|(t, _)| **t >= 1.0)
            .map(|(_, z)| z * z)
            .collect();
        let rms = (after.iter().sum::<f64>() / after.len() as f64).sqrt();
        let max_z = run.z1().map(f64::abs).fold(0.0, f64::max);
        println!(
            "| {name} | {:.3} | {:.4} | {:.2e} | {:.4} | {:.2} | {:.2} % | {} |",
            m.peak_abs_u,
            max_z,
            rms,
            m.iae,
            m.energy,
            100.0 * saturation_fraction(run, 12.0),
            if m.constraint_held(ky) && m.inside_barrier() {
                "yes"
            } else {
                "**no**"
            }
        );
    }
    println!();
    let series = [
        Series::new("ideal", &ideal),
        Series::new("on the rig", &rig_run),
    ];
    for ext in ["png", "svg"] {
        plot_summary(
            &series,
            &PlotOptions::new("DC-motor arm: ideal vs 1 kHz, ±12 V, load, noise, J +20 %")
                .bounds(&bounds)
                .output_bound(ky)
                .units("rad", "V")
                .zoom_u()
                .size(1000, 900),
            out.join(format!("arm_summary.{ext}")),
        )?;
    }
    blf_runtime::csv::save_csv(&rig_run, out.join("arm_rig.csv"))?;
    blf_runtime::csv::save_csv(&ideal, out.join("arm_ideal.csv"))?;
    Ok(())
}

/// The arm's load adapted on the rig: 60 s, the load of 0.3 N·m from
/// t = 2 s, the estimate starting at 0 in the box [−1, 1].
fn arm_adapts_its_load(out: &Path) -> Res<()> {
    let ky = 0.6;
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let bounds = yd.bounds_for(ky)?;
    let gains = Gains::new([2.0, 10.0, 10.0])?;
    let x0 = [-0.25, 0.0, 0.0];
    let settings = Settings::new(60.0, 1e-3)?;
    let rig = |j: f64, noise: bool| -> Res<Rig<3>> {
        let rig = Rig::new()
            .zoh(1e-3, 0.0)?
            .saturation(12.0)?
            .disturbance(move |t, _x| [0.0, if t >= 2.0 { -LOAD / j } else { 0.0 }, 0.0]);
        Ok(if noise {
            rig.noise([2e-4, 5e-3, 5e-3], 1)?
        } else {
            rig
        })
    };
    let (exact, built) = (rig(0.05, false)?, rig(J_TRUE, true)?);
    let fixed = arm::Unified::new(gains, bounds);
    let adaptive = |gamma: f64| -> Res<arm_load::Unified> {
        let adaptation = Adaptation::new([gamma])?.with_box([-1.0], [1.0], 0.1)?;
        Ok(arm_load::Unified::new(
            gains,
            bounds,
            arm_load::Params { load: 0.0 },
            adaptation,
        ))
    };
    // On the arm as designed, or as built (J +20 %).
    let run = |law: &arm_load::Unified, as_built: bool, rig: &Rig<3>| {
        if as_built {
            simulate_adaptive_on(&arm_true::Plant, law, &yd, x0, [0.0], &settings, rig)
        } else {
            simulate_adaptive_on(&arm::Plant, law, &yd, x0, [0.0], &settings, rig)
        }
    };
    let fixed_exact = simulate_on(&arm::Plant, &fixed, &yd, x0, &settings, &exact)?;
    let fixed_built = simulate_on(&arm_true::Plant, &fixed, &yd, x0, &settings, &built)?;
    let adapted_exact = run(&adaptive(0.01)?, false, &exact)?;
    let adapted_built = run(&adaptive(0.01)?, true, &built)?;
    let too_fast = run(&adaptive(0.03)?, false, &exact)?;
    // The same γ without the hold and the limits.
    let unlimited =
        Rig::new().disturbance(move |t, _x| [0.0, if t >= 2.0 { -LOAD / 0.05 } else { 0.0 }, 0.0]);
    let too_fast_continuous = run(&adaptive(0.03)?, false, &unlimited)?;
    println!("## DC-motor arm, the load adapted: 60 s, load {LOAD} N·m from 2 s\n");
    println!(
        "| law | rig | load estimate at 60 s | mean z1, 50–60 s (rad) | max \\|z1\\| (rad) | peak \\|u\\| (V) | time at \\|u\\| ≥ 12 V | constraint held |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let rows: [(&str, &str, &Trajectory3, Option<&AdaptiveTrajectory<3, 1>>); 6] = [
        ("unified", "1 kHz ZOH, ±12 V, exact J", &fixed_exact, None),
        (
            "adapt(load), γ = 0.01",
            "1 kHz ZOH, ±12 V, exact J",
            adapted_exact.trajectory(),
            Some(&adapted_exact),
        ),
        (
            "adapt(load), γ = 0.03",
            "1 kHz ZOH, ±12 V, exact J",
            too_fast.trajectory(),
            Some(&too_fast),
        ),
        (
            "adapt(load), γ = 0.03",
            "continuous, no limits, exact J",
            too_fast_continuous.trajectory(),
            Some(&too_fast_continuous),
        ),
        (
            "unified",
            "1 kHz ZOH, ±12 V, noise, J +20 %",
            &fixed_built,
            None,
        ),
        (
            "adapt(load), γ = 0.01",
            "1 kHz ZOH, ±12 V, noise, J +20 %",
            adapted_built.trajectory(),
            Some(&adapted_built),
        ),
    ];
    for (law, rig, traj, adapted) in rows {
        let m = Metrics::of(traj, &bounds).ok_or("empty run")?;
        let mean = mean_z1_from(traj, 50.0).ok_or("no sample after 50 s")?;
        let estimate = adapted.map_or("–".to_string(), |a| {
            let th = a.theta_hat().last().map_or(f64::NAN, |t| t[0]);
            format!("{th:.4} ({:+.2} %)", 100.0 * (th - LOAD) / LOAD)
        });
        println!(
            "| {law} | {rig} | {estimate} | {mean:+.2e} | {:.4} | {:.3} | {:.2} % | {} |",
            traj.z1().map(f64::abs).fold(0.0, f64::max),
            m.peak_abs_u,
            100.0 * saturation_fraction(traj, 12.0),
            if m.constraint_held(ky) && m.inside_barrier() {
                "yes"
            } else {
                "**no**"
            }
        );
    }
    println!();
    let t = adapted_exact.trajectory().t().to_vec();
    let estimate = |a: &AdaptiveTrajectory<3, 1>| a.theta_hat().iter().map(|t| t[0]).collect();
    let curves = [
        Curve::new("estimate, exact J", t.clone(), estimate(&adapted_exact)),
        Curve::new(
            "estimate, noise, J +20 %",
            t.clone(),
            estimate(&adapted_built),
        ),
        Curve::new("estimate, γ = 0.03", t.clone(), estimate(&too_fast)),
        Curve::new("true load", t.clone(), vec![LOAD; t.len()]).dashed(),
    ];
    // z1 once the first transient is over (from 1 s): the offset's scale.
    let late = |traj: &Trajectory3| -> (Vec<f64>, Vec<f64>) {
        traj.t()
            .iter()
            .zip(traj.z1())
            .filter(|(t, _)| **t >= 1.0)
            .map(|(t, z)| (*t, z))
            .unzip()
    };
    let ((tf, zf), (ta, za)) = (late(&fixed_built), late(adapted_built.trajectory()));
    let z1_curves = [
        Curve::new("unified (no load in the model)", tf, zf),
        Curve::new("adapt(load), γ = 0.01", ta, za),
    ];
    for ext in ["png", "svg"] {
        let opts = PlotOptions::new("DC-motor arm: load estimate on the 1 kHz, ±12 V rig");
        plot_lines(
            &curves,
            &opts,
            "t [s]",
            "load [N·m]",
            out.join(format!("arm_load_estimate.{ext}")),
        )?;
        let opts = PlotOptions::new(
            "DC-motor arm: z1 from 1 s on the rig with noise and J +20 % (load from 2 s)",
        );
        plot_lines(
            &z1_curves,
            &opts,
            "t [s]",
            "z1 [rad]",
            out.join(format!("arm_load_z1.{ext}")),
        )?;
    }
    Ok(())
}

type Trajectory3 = blf_runtime::Trajectory<3>;

/// One row of a sweep: the metrics of a run, or why it stopped.
fn row(
    label: &str,
    run: Result<Trajectory2, Box<blf_runtime::sim::SimFailure<2>>>,
    bounds: &Bounds,
    u_max: Option<f64>,
) -> String {
    match run {
        Ok(run) => {
            let Some(m) = Metrics::of(&run, bounds) else {
                return format!("| {label} | empty run |");
            };
            let max_z = run.z1().fold(f64::NEG_INFINITY, f64::max);
            let settle = settling_time(&run, 1e-3).map_or("never".into(), |s| format!("{s:.3}"));
            let sat = u_max.map_or(String::new(), |u| {
                format!(" {:.1} % |", 100.0 * saturation_fraction(&run, u))
            });
            format!(
                "| {label} | {:.3} | {:+.2e} | {settle} |{sat} {} |",
                m.peak_abs_u,
                max_z,
                if m.constraint_held(0.56) && m.inside_barrier() {
                    "yes"
                } else {
                    "**no**"
                }
            )
        }
        Err(f) => {
            let why = match f.error {
                SimError::BarrierCrossed { t, .. } => {
                    format!("**no**: z1 left the barrier after t = {t:.3} s")
                }
                e => format!("**no**: {e}"),
            };
            let cols = if u_max.is_some() {
                "– | – | – | – |"
            } else {
                "– | – | – |"
            };
            format!("| {label} | {cols} {why} |")
        }
    }
}

type Trajectory2 = blf_runtime::Trajectory<2>;

fn ex1_against_ts(out: &Path) -> Res<()> {
    let bounds = Bounds::new(0.46, 0.06)?;
    let law = ex1::Unified::new(Gains::new([1.0, 1.0])?, bounds);
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let x0 = [-0.14, 1.5];
    let settings = Settings::new(20.0, 1e-3)?;
    println!("## Example 1 (a), unified law, against the hold interval Ts (no delay)\n");
    println!(
        "| Ts | peak \\|u\\| | max z1 (kb = 0.06) | settle 1e-3·\\|z1(0)\\| (s) | constraint held |"
    );
    println!("|---|---|---|---|---|");
    let ideal = simulate(&ex1::Plant, &law, &yd, x0, &settings);
    println!("{}", row("continuous", ideal.clone(), &bounds, None));
    let mut kept = Vec::new();
    for ts in [1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2] {
        let rig = Rig::new().zoh(ts, 0.0)?;
        let run = simulate_on(&ex1::Plant, &law, &yd, x0, &settings, &rig);
        println!(
            "{}",
            row(&format!("{} ms", ts * 1e3), run.clone(), &bounds, None)
        );
        if let Ok(run) = run
            && [1e-3, 1e-2, 2e-2].contains(&ts)
        {
            kept.push((format!("Ts = {} ms", ts * 1e3), run));
        }
    }
    println!();
    let mut series = vec![];
    if let Ok(ideal) = &ideal {
        series.push(Series::new("continuous", ideal));
    }
    series.extend(kept.iter().map(|(l, r)| Series::new(l.clone(), r)));
    for ext in ["png", "svg"] {
        plot_tracking_error(
            &series,
            &PlotOptions::new("Example 1 (a), unified: z1 under zero-order hold")
                .bounds(&bounds)
                .t_max(6.0),
            out.join(format!("ex1a_zoh_z1.{ext}")),
        )?;
    }
    Ok(())
}

fn ex1_against_u_max() -> Res<()> {
    let bounds = Bounds::new(0.46, 0.06)?;
    let law = ex1::Unified::new(Gains::new([1.0, 1.0])?, bounds);
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let x0 = [-0.14, 1.5];
    let settings = Settings::new(20.0, 1e-3)?;
    println!(
        "## Example 1 (a), unified law, continuous, against saturation |u| ≤ u_max (no guarantee once saturated)\n"
    );
    println!(
        "| u_max | peak \\|u\\| | max z1 (kb = 0.06) | settle 1e-3·\\|z1(0)\\| (s) | saturated | constraint held |"
    );
    println!("|---|---|---|---|---|---|");
    for u_max in [150.0, 50.0, 10.0, 2.0, 1.0, 0.7, 0.5, 0.3] {
        let rig = Rig::new().saturation(u_max)?;
        let run = simulate_on(&ex1::Plant, &law, &yd, x0, &settings, &rig);
        println!("{}", row(&format!("{u_max}"), run, &bounds, Some(u_max)));
    }
    println!();
    Ok(())
}
