//! The paper's numerical cases (Section V) and the metrics reported for
//! them: shared by `cargo run --release --example paper` and its test.

use blf_runtime::Trajectory;
use blf_runtime::metrics::{
    Certificate, Metrics, decay_check, settling_scale, settling_time, settling_time_within,
};
use blf_runtime::prelude::*;
use blf_runtime::signal::{Signal, constant, cosine, sine};
use blf_runtime::sim::{Settings, simulate};

blf_test_support::ex1!(
    /// Example 1: ẋ1 = 0.1x1² + x2, ẋ2 = 0.1x1x2 − 0.2x1 + (1 + x1²)u.
    pub mod ex1: f64, laws(unified, tee2009(p = 2))
);

blf_test_support::ex2!(
    /// Example 2: ẋ1 = x1²(1 − x1) + x2, ẋ2 = x3, ẋ3 = u.
    pub mod ex2: f64, laws(unified, tee2009(p = 4))
);

/// Which law a case runs.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Design {
    /// The unified ABLF with the paper's κ̃1 = max²/min.
    Unified,
    /// The unified ABLF with κ̃1 = (ka + kb)/4.
    UnifiedTight,
    /// Tee, Ge & Tay 2009 (p = 2 for example 1, 4 for example 2).
    Tee2009,
}

impl Design {
    pub fn name(self) -> &'static str {
        match self {
            Design::Unified => "unified",
            Design::UnifiedTight => "unified_tight",
            Design::Tee2009 => "tee2009",
        }
    }
}

/// One simulated case with what is reported about it.
#[derive(Clone, Debug)]
pub struct Outcome<const N: usize> {
    pub id: String,
    pub design: Design,
    pub x0: [f64; N],
    pub kappa: [f64; N],
    pub bounds: Bounds,
    pub ky: f64,
    pub metrics: Metrics,
    pub settle: [Option<f64>; 3],
    /// What `settle` is relative to: |z1(0)|, or max |z1| when z1(0) = 0.
    pub settle_scale: f64,
    /// Settling into the absolute bands |z1| ≤ `BANDS`.
    pub settle_band: [Option<f64>; 2],
    /// The a-priori certificate (unified laws only; refused for Tee 2009).
    pub certificate: Option<Certificate>,
    /// max relative increase of Vn(t)·e^(k̃t) between samples (≤ 0: never grew).
    pub decay_increase: f64,
    /// Up to when the decay was checked (while Vn ≥ 1e-12·Vn(0)).
    pub decay_checked_to: f64,
    pub trajectory: Trajectory<N>,
}

impl<const N: usize> Outcome<N> {
    /// The certificate, where the law's design gives one.
    pub fn certificate(&self) -> Option<&Certificate> {
        self.certificate.as_ref()
    }

    /// z1(0) = 0: settling is measured against max |z1| over the run.
    pub fn starts_on_reference(&self) -> bool {
        self.trajectory.out()[0].z[0] == 0.0
    }

    /// |y| ≥ ky or z1 on/over a barrier at some sample.
    pub fn violated(&self) -> bool {
        !self.metrics.constraint_held(self.ky) || !self.metrics.inside_barrier()
    }
}

/// The settling fractions reported.
pub const FRACTIONS: [f64; 3] = [1e-2, 1e-3, 1e-4];

/// The absolute settling bands reported (units of y).
pub const BANDS: [f64; 2] = [1e-3, 1e-4];

/// The horizon and the solver settings of every case: Dormand–Prince at
/// rtol 1e-10, atol 1e-12, sampled every `dt`. The reported figures have 4
/// to 6 significant digits; at these tolerances example 1 (a) agrees with an
/// independent SciPy DOP853 run at rtol 1e-13 to 9 digits.
pub fn settings(dt: f64) -> Settings {
    Settings::new(20.0, dt)
        .and_then(|s| s.dormand_prince(1e-10, 1e-12))
        .expect("valid settings")
}

/// What a case runs, apart from the law.
struct Spec<const N: usize> {
    id: String,
    design: Design,
    x0: [f64; N],
    kappa: [f64; N],
    bounds: Bounds,
    ky: f64,
    dt: f64,
}

fn run<const N: usize, P, C, S>(
    spec: Spec<N>,
    plant: &P,
    law: &C,
    yd: &S,
) -> Result<Outcome<N>, String>
where
    P: StrictFeedback<N>,
    C: Controller<N>,
    S: Signal,
{
    let Spec {
        id,
        design,
        x0,
        kappa,
        bounds,
        ky,
        dt,
    } = spec;
    let trajectory = simulate(plant, law, yd, x0, &settings(dt))
        .map_err(|f| format!("{id} ({}): {f}", design.name()))?;
    let metrics = Metrics::of(&trajectory, &bounds).ok_or_else(|| format!("{id}: empty run"))?;
    let certificate = Certificate::new(law, trajectory.out()[0].v).ok();
    let (decay_increase, decay_checked_to) = decay_check(law, &trajectory)
        .map_or((f64::NAN, 0.0), |d| (d.max_relative_increase, d.t_checked));
    let settle = FRACTIONS.map(|f| settling_time(&trajectory, f));
    let settle_scale = settling_scale(&trajectory).unwrap_or(0.0);
    let settle_band = BANDS.map(|b| settling_time_within(&trajectory, b));
    Ok(Outcome {
        id,
        design,
        x0,
        kappa,
        bounds,
        ky,
        metrics,
        settle,
        settle_scale,
        settle_band,
        certificate,
        decay_increase,
        decay_checked_to,
        trajectory,
    })
}

/// y_d of example 1: 0.2 + 0.3 sin t.
pub fn yd1() -> impl Signal + Copy {
    constant(0.2) + sine(0.3, 1.0, 0.0)
}

/// y_d of example 2: −0.2 + 0.3 sin t − 0.5 cos t.
pub fn yd2() -> impl Signal + Copy {
    constant(-0.2) + sine(0.3, 1.0, 0.0) - cosine(0.5, 1.0, 0.0)
}

/// Runs one case of module `$m` (reference `$yd`) with the law `design`
/// names.
macro_rules! run_design {
    ($m:ident, $yd:expr, $id:expr, $design:expr, $x0:expr, $kappa:expr, $bounds:expr, $ky:expr, $dt:expr) => {{
        let spec = Spec {
            id: $id.to_string(),
            design: $design,
            x0: $x0,
            kappa: $kappa,
            bounds: $bounds,
            ky: $ky,
            dt: $dt,
        };
        let (gains, bounds) = (
            Gains::new(spec.kappa).map_err(|e| e.to_string())?,
            spec.bounds,
        );
        match spec.design {
            Design::Unified => run(spec, &$m::Plant, &$m::Unified::new(gains, bounds), $yd),
            Design::UnifiedTight => {
                let kt = (bounds.ka() + bounds.kb()) / 4.0;
                let law =
                    $m::Unified::with_kappa_tilde(gains, bounds, kt).map_err(|e| e.to_string())?;
                run(spec, &$m::Plant, &law, $yd)
            }
            Design::Tee2009 => run(spec, &$m::Plant, &$m::Tee2009::new(gains, bounds), $yd),
        }
    }};
}

/// Example 1, one case with one design.
pub fn ex1_case(
    id: &str,
    design: Design,
    x0: [f64; 2],
    kappa: [f64; 2],
    bounds: Bounds,
    dt: f64,
) -> Result<Outcome<2>, String> {
    run_design!(ex1, &yd1(), id, design, x0, kappa, bounds, 0.56, dt)
}

/// Example 2, one case with one design.
pub fn ex2_case(
    id: &str,
    design: Design,
    x0: [f64; 3],
    kappa: [f64; 3],
    dt: f64,
) -> Result<Outcome<3>, String> {
    run_design!(ex2, &yd2(), id, design, x0, kappa, ex2_bounds(), 1.0, dt)
}

/// Example 1's bounds: ky = 0.56 with y_d ∈ [−0.1, 0.5].
pub fn ex1_bounds() -> Bounds {
    Bounds::new(0.46, 0.06).expect("valid")
}

/// Example 1's symmetric case (c).
pub fn ex1c_bounds() -> Bounds {
    Bounds::new(0.06, 0.06).expect("valid")
}

/// Example 2's bounds as the paper states them: ky = 1, Y_lb = 0.79, Y_ub = 0.39.
pub fn ex2_bounds() -> Bounds {
    Bounds::from_output(1.0, 0.79, 0.39).expect("valid")
}
