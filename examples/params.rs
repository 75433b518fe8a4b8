//! Plant parameters at run time: a pendulum whose inertia, gravity term and
//! friction are fields of `Params`. The unified law is designed with the
//! nominal values and simulated against the nominal plant and against one
//! with 30 % more inertia, 10 % more gravity torque and 3× the friction;
//! then redesigned for the true values with `set_params`.
//!
//! `cargo run --release --example params`

use blf_runtime::metrics::{Metrics, max_abs_z1_from};
use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, sine};
use blf_runtime::sim::{Settings, simulate};

// J·θ̈ = −mgl·sin θ − b·θ̇ + u, θ in x1, θ̇ in x2, with `Params { mgl, j, b }`
// (f2 = −mgl/j·sin x1 − b/j·x2, g2 = 1/j).
blf_test_support::pendulum!(pub mod pendulum: f64);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (nominal, actual) = (pendulum::NOMINAL, pendulum::MISMATCHED);
    let ky = 0.6;
    let yd = constant(0.3) + sine(0.2, 1.0, 0.0);
    let bounds = yd.bounds_for(ky)?;
    let mut law = pendulum::Unified::new(Gains::new([2.0, 4.0])?, bounds, nominal);
    let settings = Settings::new(15.0, 0.01)?.dormand_prince(1e-10, 1e-12)?;
    let run = |name: &str, law: &pendulum::Unified, plant: pendulum::Params| {
        let run = simulate(
            &pendulum::Plant::new(plant),
            law,
            &yd,
            [0.0, 0.0],
            &settings,
        )
        .map_err(|f| f.error)?;
        let m = Metrics::of(&run, &bounds).ok_or("empty run")?;
        // The tracking error once the transient is over: the last 5 s.
        let tail = max_abs_z1_from(&run, 10.0).ok_or("no sample after 10 s")?;
        println!(
            "{name:<34} max |z1| over t in [10, 15] s = {tail:.3e}, |y| <= {ky}: {}, peak |u| = {:.3}",
            m.constraint_held(ky),
            m.peak_abs_u
        );
        Ok::<(), Box<dyn std::error::Error>>(())
    };
    run("designed and simulated nominal:", &law, nominal)?;
    run("designed nominal, true plant:", &law, actual)?;
    law.set_params(actual);
    run("redesigned for the true plant:", &law, actual)?;
    Ok(())
}
