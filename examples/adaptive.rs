//! Adaptive laws against unknown constant parameters, next to the
//! non-adaptive law that does not know them: example 1 with an unmodelled
//! load d = 5 on ẋ2, and a DC-motor arm with unknown friction b = 0.4 and
//! load torque 0.8. Prints the tracking error once the transient is over
//! and the final estimates; writes z1(t) of both laws and θ̂(t) against
//! the true values as PNG and SVG.
//!
//! `cargo run --release --example adaptive [-- --out DIR]` (default `target/adaptive`).

use std::path::{Path, PathBuf};

use blf_runtime::Trajectory;
use blf_runtime::metrics::{Metrics, max_abs_z1_from};
use blf_runtime::plot::{Curve, PlotOptions, Series, plot_lines, plot_tracking_error};
use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{AdaptiveTrajectory, Settings, simulate, simulate_adaptive};

blf_test_support::ex1_load!(pub mod ex1_d: f64, laws(unified), adapt(d));
blf_test_support::ex1_load!(pub mod ex1_fixed: f64);
blf_test_support::dc_arm!(pub mod arm: f64, laws(unified), adapt(b, load));
blf_test_support::dc_arm!(pub mod arm_fixed: f64);

/// z1 of both laws, and each estimate against its true value (dashed).
fn figures<const N: usize, const Q: usize>(
    name: &str,
    title: &str,
    fixed: &Trajectory<N>,
    adaptive: &AdaptiveTrajectory<N, Q>,
    truth: [(&str, f64); Q],
    bounds: &Bounds,
    out: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let series = [
        Series::new("non-adaptive (model without the unknowns)", fixed),
        Series::new("adaptive", adaptive.trajectory()),
    ];
    let t: Vec<f64> = adaptive.trajectory().t().to_vec();
    let mut curves = Vec::new();
    for (q, (label, value)) in truth.iter().enumerate() {
        let est: Vec<f64> = adaptive.theta_hat().iter().map(|th| th[q]).collect();
        curves.push(Curve::new(format!("{label} estimate"), t.clone(), est));
        curves.push(Curve::new(format!("{label} true"), t.clone(), vec![*value; t.len()]).dashed());
    }
    for ext in ["png", "svg"] {
        let opts = PlotOptions::new(format!("{title}: tracking error z1(t)")).bounds(bounds);
        plot_tracking_error(&series, &opts, out.join(format!("{name}_z1.{ext}")))?;
        let opts = PlotOptions::new(format!("{title}: parameter estimates"));
        plot_lines(
            &curves,
            &opts,
            "t [s]",
            "estimate",
            out.join(format!("{name}_theta_hat.{ext}")),
        )?;
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = match args.iter().position(|a| a == "--out") {
        Some(i) => PathBuf::from(args.get(i + 1).ok_or("--out needs a directory")?),
        None => PathBuf::from("target/adaptive"),
    };
    std::fs::create_dir_all(&out)?;
    let settings = |t_end: f64| -> Result<Settings, blf_runtime::sim::SimError> {
        Settings::new(t_end, 0.01)?.dormand_prince(1e-10, 1e-12)
    };

    // Example 1, the paper's reference and bounds, an unmodelled load d = 5.
    let yd = constant(0.2) + sine(0.3, 1.0, 0.0);
    let ky = 0.56;
    let bounds = yd.bounds_for(ky)?;
    let gains = Gains::new([2.0, 2.0])?;
    let fixed = ex1_fixed::Unified::new(gains, bounds, ex1_fixed::Params { d: 0.0 });
    let fixed_run = simulate(
        &ex1_fixed::Plant::new(ex1_fixed::Params { d: 5.0 }),
        &fixed,
        &yd,
        [0.1, 0.0],
        &settings(40.0)?,
    )
    .map_err(|f| f.error)?;
    let law = ex1_d::Unified::new(
        gains,
        bounds,
        ex1_d::Params { d: 0.0 },
        Adaptation::new([20.0])?,
    );
    let run = simulate_adaptive(
        &ex1_d::Plant::new(ex1_d::Params { d: 5.0 }),
        &law,
        &yd,
        [0.1, 0.0],
        [0.0],
        &settings(40.0)?,
    )
    .map_err(|f| f.error)?;
    let m = Metrics::of(run.trajectory(), &bounds).ok_or("empty run")?;
    println!(
        "example 1, load d = 5 (gamma = 20): max |z1| over t in [30, 40] s: non-adaptive {:.3e}, adaptive {:.3e}; d_hat(40) = {:.12}; |y| <= {ky}: {}",
        max_abs_z1_from(&fixed_run, 30.0).ok_or("empty run")?,
        max_abs_z1_from(run.trajectory(), 30.0).ok_or("empty run")?,
        run.theta_hat().last().ok_or("empty run")?[0],
        m.constraint_held(ky)
    );
    figures(
        "ex1_load",
        "Example 1 with an unknown load d = 5",
        &fixed_run,
        &run,
        [("d", 5.0)],
        &bounds,
        &out,
    )?;

    // The DC-motor arm: unknown viscous friction and load torque.
    let (truth, model) = (arm::TRUTH, arm::MODEL);
    let yd = constant(0.2) + sine(0.25, 0.8, 0.0);
    let (ky, gains) = (arm::KY, Gains::new(arm::KAPPA)?);
    let bounds = yd.bounds_for(ky)?;
    let fixed = arm_fixed::Unified::new(gains, bounds, arm_fixed::MODEL);
    let fixed_run = simulate(
        &arm_fixed::Plant::new(arm_fixed::TRUTH),
        &fixed,
        &yd,
        [0.0, 0.0],
        &settings(60.0)?,
    )
    .map_err(|f| f.error)?;
    let law = arm::Unified::new(gains, bounds, model, Adaptation::new([5.0, 5.0])?);
    let run = simulate_adaptive(
        &arm::Plant::new(truth),
        &law,
        &yd,
        [0.0, 0.0],
        [0.0, 0.0],
        &settings(60.0)?,
    )
    .map_err(|f| f.error)?;
    let m = Metrics::of(run.trajectory(), &bounds).ok_or("empty run")?;
    let [b_hat, load_hat] = *run.theta_hat().last().ok_or("empty run")?;
    println!(
        "DC arm, b = 0.4, load = 0.8 (gamma = 5, 5): max |z1| over t in [50, 60] s: non-adaptive {:.3e}, adaptive {:.3e}; b_hat(60) = {b_hat:.4}, load_hat(60) = {load_hat:.4}; |y| <= {ky}: {}",
        max_abs_z1_from(&fixed_run, 50.0).ok_or("empty run")?,
        max_abs_z1_from(run.trajectory(), 50.0).ok_or("empty run")?,
        m.constraint_held(ky)
    );
    figures(
        "dc_arm",
        "DC arm with unknown friction and load",
        &fixed_run,
        &run,
        [("b", 0.4), ("load", 0.8)],
        &bounds,
        &out,
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
