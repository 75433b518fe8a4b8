//! A run pressed against its barrier, told as such.
//!
//! The magnetic levitation of examples/rig/maglev.rs, its law designed on
//! a 50 g ball, holds the gap at 10 mm ± 3 mm. Lift a ball 20 % heavier
//! from rest at the nominal current: the ball sags into the lower bound,
//! and the law, whose model expects more lift from each ampere, holds it
//! off the bound only with an ever stiffer loop. Dormand–Prince shrinks
//! its steps below a nanosecond; the simulator says so
//! (`SimError::StalledAtBarrier`) instead of spending its 10⁷ steps. With
//! gains high enough for the mismatch the same plant runs to the end.
//!
//! `cargo run --release --example stall` prints what each run did and the
//! wall time it took.

use std::time::Instant;

use blf_runtime::prelude::*;
use blf_runtime::signal::constant;
use blf_runtime::sim::{Settings, SimError, simulate};

#[path = "rig/maglev.rs"]
mod plant;
use plant::{M_NOMINAL, at_rest, maglev};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let bounds = Bounds::new(0.003, 0.003)?;
    let heavier = maglev::Plant::new(maglev::Params { m: 1.2 * M_NOMINAL });
    let x0 = at_rest(M_NOMINAL);
    let yd = constant(x0[0]);
    let dp = Settings::new(5.0, 0.01)?;
    println!("maglev, law for m = 50 g, ball of 60 g, gap 10 mm ± 3 mm, 5 s:");
    for (k, label, settings) in [
        (1.0, "Dormand-Prince", dp),
        (1.0, "RK4, 0.1 ms", dp.rk4(1e-4)?),
        (20.0, "Dormand-Prince", dp),
        (100.0, "Dormand-Prince", dp),
    ] {
        let law =
            maglev::Unified::new(Gains::new([k; 3])?, bounds, maglev::Params { m: M_NOMINAL });
        let start = Instant::now();
        let run = simulate(&heavier, &law, &yd, x0, &settings);
        let wall = start.elapsed().as_secs_f64();
        let what = match run {
            Ok(run) => format!(
                "ran to the end, max |z1| = {:.3} mm",
                1e3 * run.z1().fold(0.0f64, |m, z| m.max(z.abs()))
            ),
            Err(f) => match f.error {
                SimError::StalledAtBarrier { t, margin, h, .. } => format!(
                    "stalled at t = {t:.4} s, {margin:.1e} m from the bound, steps of {h:.1e} s"
                ),
                e => format!("stopped: {e}"),
            },
        };
        println!("  kappa = {k:>5}, {label:<14}: {what} ({wall:.3} s wall)");
    }
    let law = maglev::Unified::new(
        Gains::new([1.0; 3])?,
        bounds,
        maglev::Params { m: M_NOMINAL },
    );
    if let Err(f) = simulate(&heavier, &law, &yd, x0, &dp) {
        println!("\nthe error, as the simulator writes it:\n{}", f.error);
    }
    Ok(())
}
