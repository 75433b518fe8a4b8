//! A run pressed against its barrier is told as such (issue 24, point 1):
//! `SimError::StalledAtBarrier` with the barrier, the margin, the time and
//! u, within a fraction of the step budget, from both integrators.

use blf_runtime::prelude::*;
use blf_runtime::signal::constant;
use blf_runtime::sim::{Settings, SimError, simulate, simulate_adaptive};

#[path = "../examples/rig/maglev.rs"]
mod plant;
use plant::{M_NOMINAL, at_rest, maglev};

/// ẋ1 = d + u, with the attribute's arguments.
macro_rules! drift {
    ($(#[$doc:meta])* $name:ident, $($attr:tt)*) => {
        $(#[$doc])*
        #[blf_controller($($attr)*)]
        pub mod $name {
            pub struct Params {
                pub d: f64,
            }
            pub fn f1(_x1: f64, p: &Params) -> f64 {
                p.d
            }
            pub fn g1(_x1: f64, _p: &Params) -> f64 {
                1.0
            }
        }
    };
}

drift!(
    /// Designed for a known d (0 in the tests).
    drift,
    laws(unified, sblf)
);
drift!(
    /// d adapted.
    drift_adaptive,
    adapt(d)
);

fn maglev_law(kappa: f64) -> maglev::Unified {
    let bounds = Bounds::new(0.003, 0.003).unwrap();
    maglev::Unified::new(
        Gains::new([kappa; 3]).unwrap(),
        bounds,
        maglev::Params { m: M_NOMINAL },
    )
}

/// The ball is 20 % heavier than the law's model: it sags into the lower
/// bound (the gap's upper one), and the loop stiffens there until steps
/// below a nanosecond cannot finish 5 s. Before, Dormand–Prince spent its
/// 10⁷ steps and said "too many steps".
#[test]
fn a_heavier_ball_stalls_against_the_barrier_and_is_told_so() {
    let heavier = maglev::Plant::new(maglev::Params { m: 1.2 * M_NOMINAL });
    let x0 = at_rest(M_NOMINAL);
    let yd = constant(x0[0]);
    let s = Settings::new(5.0, 0.01).unwrap();
    for settings in [s, s.rk4(1e-4).unwrap()] {
        let f = simulate(&heavier, &maglev_law(1.0), &yd, x0, &settings).unwrap_err();
        let SimError::StalledAtBarrier {
            t,
            step,
            z,
            ka,
            kb,
            margin,
            u,
            h,
        } = f.error
        else {
            panic!("{:?}: {}", settings.method(), f.error);
        };
        assert_eq!((step, ka, kb), (1, 0.003, 0.003));
        // Pressed against kb, within 1 % of the barrier's width of it.
        assert!(
            z > 0.0 && margin > 0.0 && margin < 6e-5,
            "z1 = {z}, margin {margin}"
        );
        assert!((margin - (kb - z)).abs() < 1e-15);
        assert!((0.1..0.3).contains(&t), "t = {t}");
        assert!(u.is_finite() && h < 1e-8, "u = {u}, h = {h}");
        let text = f.error.to_string();
        for part in [
            "stalled against the barrier of z1",
            "from its bound 0.003",
            "|u| = ",
            "the plant differs from the model",
            "gains are too low",
        ] {
            assert!(text.contains(part), "{part:?} not in {text}");
        }
        // What was sampled before it is kept.
        assert!(!f.trajectory.is_empty() && f.trajectory.t().iter().all(|&ts| ts <= t));
    }
    // Gains high enough for the mismatch: the same plant runs to the end.
    let run = simulate(&heavier, &maglev_law(100.0), &yd, x0, &s).unwrap();
    assert!(run.z1().all(|z| z.abs() < 5e-4));
}

/// ẋ1 = d + u under u = −κ·κ̃·r1 (designed for d = 0) rests where
/// κ·κ̃·r1 = d: with a = b, κ̃ = a and r1 = 2az/(a² − z²), at
/// z* = a·(√(1 + ρ²) − 1)/ρ, ρ = d/(κ·a²)·a = d/(κ·a). For d = 10 that is
/// 9e-7 from the bound, where the loop's time constant is ~1e-7 s.
#[test]
fn the_stall_is_where_the_barrier_balances_the_mismatch() {
    let (a, kappa, d) = (0.003, 1.0, 10.0);
    let law = drift::Unified::new(
        Gains::new([kappa]).unwrap(),
        Bounds::new(a, a).unwrap(),
        drift::Params { d: 0.0 },
    );
    let truth = drift::Plant::new(drift::Params { d });
    let rho = d / (kappa * a);
    let z_rest = a * ((1.0 + rho * rho).sqrt() - 1.0) / rho;
    let s = Settings::new(10.0, 0.01).unwrap();
    // Dormand–Prince stalls at the rest point itself; RK4, whose halved
    // steps reach its stability limit sooner, on the way there.
    for (settings, tol) in [(s, 1e-3), (s.rk4(1e-3).unwrap(), 0.2)] {
        let f = simulate(&truth, &law, &constant(0.0), [0.0], &settings).unwrap_err();
        let SimError::StalledAtBarrier { z, margin, u, .. } = f.error else {
            panic!("{:?}: {}", settings.method(), f.error);
        };
        assert!(
            (margin - (a - z_rest)).abs() < tol * (a - z_rest),
            "margin {margin} vs {}",
            a - z_rest
        );
        // u holds the drift back: −d at rest.
        assert!((u + d).abs() < tol * d, "u = {u}");
        assert!(z > 0.0);
    }
    // A drift the gains can hold at a margin: no stall.
    let truth = drift::Plant::new(drift::Params { d: 1.0 });
    assert!(simulate(&truth, &law, &constant(0.0), [0.0], &s).is_ok());
    // Adapting d removes the cause: the estimate takes the drift over.
    let adaptive = drift_adaptive::Unified::new(
        Gains::new([kappa]).unwrap(),
        Bounds::new(a, a).unwrap(),
        drift_adaptive::Params { d: 0.0 },
        Adaptation::new([1.0]).unwrap(),
    );
    let truth = drift_adaptive::Plant::new(drift_adaptive::Params { d });
    let run = simulate_adaptive(&truth, &adaptive, &constant(0.0), [0.0], [0.0], &s)
        .unwrap_or_else(|f| panic!("{}", f.error));
    let d_hat = run.theta_hat().last().unwrap()[0];
    assert!((d_hat - d).abs() < 1e-3 * d, "d-hat = {d_hat}");
}

/// The barriers a generated law reports are the ones `control` checks.
#[test]
fn generated_laws_report_their_barriers() {
    let bounds = Bounds::new(0.004, 0.001).unwrap();
    let r = Reference::new(0.0, [0.0]);
    let unified = drift::Unified::new(Gains::new([1.0]).unwrap(), bounds, drift::Params { d: 0.0 });
    assert_eq!(unified.barriers(&r), [Some((0.004, 0.001))]);
    let sblf = drift::Sblf::new(Gains::new([1.0]).unwrap(), bounds, drift::Params { d: 0.0 });
    assert_eq!(sblf.barriers(&r), [Some((0.001, 0.001))]);
    // Just outside what barriers() says, control refuses.
    for (law_barrier, control) in [
        (
            unified.barriers(&r)[0].unwrap(),
            unified.control(&[0.001], &r),
        ),
        (sblf.barriers(&r)[0].unwrap(), sblf.control(&[-0.001], &r)),
    ] {
        assert!(law_barrier.1 == 0.001 || law_barrier.0 == 0.001);
        assert!(matches!(control, Err(ControlError::OutsideBarrier { .. })));
    }
    let adaptive = drift_adaptive::Unified::new(
        Gains::new([1.0]).unwrap(),
        bounds,
        drift_adaptive::Params { d: 0.0 },
        Adaptation::new([1.0]).unwrap(),
    );
    assert_eq!(
        AdaptiveController::barriers(&adaptive, &r),
        [Some((0.004, 0.001))]
    );
}
