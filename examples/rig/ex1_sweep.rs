//! The sweep of examples/sweep.rs, shared with the test that runs it as
//! four processes (tests/shards.rs): example 1 (a), x1(0) × κ1 (κ2 = 1,
//! x2(0) = 1.5), the unified law in the ideal loop and on a rig (100 Hz
//! zero-order hold, |u| ≤ 20). Declare `cases` (examples/paper/cases.rs)
//! at the crate root first.

use blf_runtime::prelude::*;
use blf_runtime::sim::{Case, Rig, Row, Settings, Sweep, grid};

use crate::cases::{ex1, ex1_bounds, yd1};

/// The grid's axes.
pub const X1S: [f64; 8] = [-0.25, -0.2, -0.1, 0.0, 0.1, 0.2, 0.24, 0.255];
pub const KAPPA1S: [f64; 5] = [0.5, 1.0, 2.0, 5.0, 10.0];

/// The cases, x1(0) major.
pub fn cases() -> Result<Vec<Case<2>>, ParamError> {
    let x0: Vec<[f64; 2]> = X1S.iter().map(|&x1| [x1, 1.5]).collect();
    let gains = KAPPA1S
        .iter()
        .map(|&k| Gains::new([k, 1.0]))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(grid(&x0, &gains))
}

/// Each rig's name and its rows (the share of `sweep(name)`, which sets
/// the threads, the progress report and the shard), runs of `t_end` s.
pub fn run(
    t_end: f64,
    sweep: impl Fn(&str) -> Sweep,
) -> Result<Vec<(&'static str, Vec<Row<2>>)>, blf_runtime::Error> {
    let cases = cases()?;
    let bounds = ex1_bounds();
    // Tighter than the default rtol 1e-9: x1(0) = −0.25 with κ1 = 10 rides
    // the barrier under saturation, and its verdict settles (it crosses,
    // after 8 to 14 s) only from rtol 1e-10 on, where RK4 agrees.
    let settings = Settings::new(t_end, 1e-3)?.dormand_prince(1e-11, 1e-14)?;
    let rigs = [
        ("ideal", Rig::new()),
        (
            "zoh_10ms_umax_20",
            Rig::new().zoh(1e-2, 0.0)?.saturation(20.0)?,
        ),
    ];
    let mut out = Vec::new();
    for (name, rig) in rigs {
        let rows = sweep(name).run_rows(
            &ex1::Plant,
            |g| ex1::Unified::new(*g, bounds),
            &bounds,
            &yd1(),
            &settings,
            &rig,
            &cases,
        )?;
        out.push((name, rows));
    }
    Ok(out)
}

/// The rows as CSV lines, `rig` first (a rig's name and `index` name a
/// case), with the header line when `header`.
pub fn csv(runs: &[(&str, Vec<Row<2>>)], header: bool) -> String {
    let mut text = String::new();
    if header {
        text += &format!("rig,{}\n", Row::<2>::csv_header());
    }
    for (name, rows) in runs {
        for row in rows {
            text += &format!("{name},{}\n", row.to_csv());
        }
    }
    text
}
