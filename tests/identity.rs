//! The closed-loop identity V̇n = −W1(z1) − Σ κi·zi² (W1 = κ1·κ̃1·r(z1)² for
//! the unified law, each law's own W1 otherwise), checked by differentiating
//! the generated Vn numerically along the closed loop, for every law and
//! orders 1..=6 on plants with nontrivial f_i and g_i.

mod common;

use blf_runtime::prelude::*;
use common::check_identity;

// With p = 8 at order 1, V̇1 = −κ1·z1^14 is far below the rounding noise
// of a numerical derivative of V1 ≈ z1^8/8: p = 2 keeps the check meaningful.
#[blf_controller(laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal))]
pub mod order1 {
    pub fn f1(x1: f64) -> f64 {
        x1.sin() + x1.powi(3) / 3.0
    }
    pub fn g1(x1: f64) -> f64 {
        2.0 + x1.cos()
    }
}

#[blf_controller(laws(unified, tee2009(p = 8), sblf, quadratic, tan, universal))]
pub mod order2 {
    pub fn f1(x1: f64) -> f64 {
        x1.exp() - 1.0
    }
    pub fn g1(x1: f64) -> f64 {
        1.0 + x1 * x1
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        x1 * x2 / (1.0 + x2 * x2)
    }
    pub fn g2(x1: f64, x2: f64) -> f64 {
        2.0 + x1.sin() * x2.cos()
    }
}

#[blf_controller(laws(unified, tee2009(p = 8), sblf, quadratic, tan, universal))]
pub mod order3 {
    const A: f64 = 0.5;
    const P: f64 = 1.5;
    pub fn f1(x1: f64) -> f64 {
        A * x1.powi(3) - x1.tanh()
    }
    pub fn g1(x1: f64) -> f64 {
        (1.0 + x1 * x1).sqrt()
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        x1 * x2.atan() + (1.0 + x2 * x2).powf(P)
    }
    pub fn g2(x1: f64, _x2: f64) -> f64 {
        x1.cosh()
    }
    pub fn f3(x1: f64, x2: f64, x3: f64) -> f64 {
        let s = x2.sin();
        s * s + x3 / (2.0 + x1.cos())
    }
    pub fn g3(_x1: f64, _x2: f64, x3: f64) -> f64 {
        1.5 + x3.tanh()
    }
}

#[blf_controller(laws(unified, tee2009(p = 8), sblf, quadratic, tan, universal))]
pub mod order4 {
    pub fn f1(x1: f64) -> f64 {
        (2.0 + x1 * x1).ln() - f64::sinh(x1)
    }
    pub fn g1(x1: f64) -> f64 {
        f64::exp(0.3 * x1)
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        x2.powi(2) * x1 - 0.5 * x2
    }
    pub fn g2(x1: f64, x2: f64) -> f64 {
        (1.0 + x1 * x1 + x2 * x2).recip() + 1.0
    }
    pub fn f3(x1: f64, x2: f64, x3: f64) -> f64 {
        (x1 + x2 - x3).sin() * (x3 / 4.0).cos()
    }
    pub fn g3(_x1: f64, x2: f64, _x3: f64) -> f64 {
        2.0 + (x2 / 3.0).tan()
    }
    pub fn f4(x1: f64, x2: f64, x3: f64, x4: f64) -> f64 {
        (1.0 + x1 * x1 * x4 * x4).log10() + x3 * x4 / (1.0 + x2.powi(2))
    }
    pub fn g4(x1: f64, _x2: f64, _x3: f64, x4: f64) -> f64 {
        3.0 + (x1 * x4).sin()
    }
}

#[blf_controller(laws(unified, tee2009(p = 8), sblf, quadratic, tan, universal))]
pub mod order5 {
    const C: f64 = 0.1;
    pub fn f1(x1: f64) -> f64 {
        C * x1 * x1
    }
    pub fn g1(x1: f64) -> f64 {
        1.0 + x1 * x1 / 2.0
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        C * x2 * x1 + x1.sin()
    }
    pub fn g2(x1: f64, _x2: f64) -> f64 {
        1.0 + x1 * x1 / 3.0
    }
    pub fn f3(x1: f64, _x2: f64, x3: f64) -> f64 {
        C * x3 * x1 + (-x3 * x3).exp()
    }
    pub fn g3(x1: f64, x2: f64, _x3: f64) -> f64 {
        1.0 + (x1 * x2).powi(2) / 4.0
    }
    pub fn f4(x1: f64, _x2: f64, x3: f64, x4: f64) -> f64 {
        C * x4 * x1 + x3.sin()
    }
    pub fn g4(x1: f64, _x2: f64, _x3: f64, _x4: f64) -> f64 {
        1.0 + x1 * x1 / 5.0
    }
    pub fn f5(x1: f64, _x2: f64, _x3: f64, x4: f64, x5: f64) -> f64 {
        C * x5 * x1 + x4.sin() / (2.0 + x5.cos())
    }
    pub fn g5(x1: f64, _x2: f64, _x3: f64, _x4: f64, x5: f64) -> f64 {
        1.0 + x1 * x1 / 6.0 + x5.atan().powi(2)
    }
}

#[blf_controller(laws(unified, tee2009(p = 8), sblf, quadratic, tan, universal))]
pub mod order6 {
    pub fn f1(x1: f64) -> f64 {
        0.2 * x1 * x1
    }
    pub fn g1(x1: f64) -> f64 {
        1.0 + x1 * x1 / 2.0
    }
    pub fn f2(x1: f64, x2: f64) -> f64 {
        0.2 * x2 * x1 + x1.cos()
    }
    pub fn g2(x1: f64, _x2: f64) -> f64 {
        1.0 + x1 * x1 / 3.0
    }
    pub fn f3(x1: f64, x2: f64, x3: f64) -> f64 {
        0.2 * x3 * x1 + x2.cos()
    }
    pub fn g3(x1: f64, _x2: f64, _x3: f64) -> f64 {
        1.0 + x1 * x1 / 4.0
    }
    pub fn f4(x1: f64, _x2: f64, x3: f64, x4: f64) -> f64 {
        0.2 * x4 * x1 + x3.cos()
    }
    pub fn g4(x1: f64, _x2: f64, _x3: f64, _x4: f64) -> f64 {
        1.0 + x1 * x1 / 5.0
    }
    pub fn f5(x1: f64, _x2: f64, _x3: f64, x4: f64, x5: f64) -> f64 {
        0.2 * x5 * x1 + x4.cos()
    }
    pub fn g5(x1: f64, _x2: f64, _x3: f64, _x4: f64, _x5: f64) -> f64 {
        1.0 + x1 * x1 / 6.0
    }
    pub fn f6(x1: f64, _x2: f64, _x3: f64, _x4: f64, x5: f64, x6: f64) -> f64 {
        0.2 * x6 * x1 + x5.cos()
    }
    pub fn g6(x1: f64, _x2: f64, _x3: f64, _x4: f64, _x5: f64, x6: f64) -> f64 {
        1.0 + x1 * x1 / 7.0 + (x6 / 2.0).cosh()
    }
}

fn bounds() -> Bounds {
    Bounds::new(0.46, 0.06).unwrap()
}

/// Runs the identity for every law of a module; returns the worst error per law.
macro_rules! every_law {
    ($m:ident, $gains:expr, $bounds:expr, $seed:expr, $points:expr) => {{
        let (g, b) = ($gains, $bounds);
        [
            (
                "unified",
                check_identity(&$m::Plant, &$m::Unified::new(g, b), b, $seed, $points),
            ),
            (
                "tee2009",
                check_identity(&$m::Plant, &$m::Tee2009::new(g, b), b, $seed + 1, $points),
            ),
            (
                "sblf",
                check_identity(
                    &$m::Plant,
                    &$m::Sblf::new(g, b),
                    sblf_bounds(b),
                    $seed + 2,
                    $points,
                ),
            ),
            (
                "quadratic",
                check_identity(&$m::Plant, &$m::Quadratic::new(g, b), b, $seed + 3, $points),
            ),
            (
                "tan",
                check_identity(&$m::Plant, &$m::Tan::new(g, b), b, $seed + 4, $points),
            ),
            (
                "universal",
                check_identity(&$m::Plant, &$m::Universal::new(g, b), b, $seed + 5, $points),
            ),
        ]
    }};
}

/// Sblf's barrier is (−k, k), k = min(ka, kb): sample inside it.
fn sblf_bounds(b: Bounds) -> Bounds {
    let k = b.ka().min(b.kb());
    Bounds::new(k, k).unwrap()
}

#[test]
fn identity_order_1() {
    every_law!(order1, Gains::new([1.3]).unwrap(), bounds(), 1, 100);
}

#[test]
fn identity_order_2() {
    every_law!(order2, Gains::new([1.0, 2.0]).unwrap(), bounds(), 20, 100);
}

#[test]
fn identity_order_3() {
    every_law!(
        order3,
        Gains::new([1.0, 0.5, 2.0]).unwrap(),
        Bounds::new(0.21, 0.61).unwrap(),
        30,
        100
    );
}

#[test]
fn identity_order_4() {
    every_law!(
        order4,
        Gains::new([1.0, 1.5, 2.0, 0.7]).unwrap(),
        bounds(),
        40,
        100
    );
}

#[test]
fn identity_order_5() {
    every_law!(order5, Gains::uniform(1.0).unwrap(), bounds(), 50, 100);
}

#[test]
fn identity_order_6() {
    every_law!(
        order6,
        Gains::new([2.0, 1.0, 1.0, 3.0, 1.0, 0.5]).unwrap(),
        Bounds::new(0.3, 0.3).unwrap(),
        60,
        100
    );
}

/// Worst relative error per order and law, printed with `--nocapture`.
#[test]
fn identity_report() {
    let b = bounds();
    let g1 = Gains::uniform(1.0).unwrap();
    let rows = [
        every_law!(order1, Gains::uniform(1.0).unwrap(), b, 11, 50),
        every_law!(order2, Gains::uniform(1.0).unwrap(), b, 12, 50),
        every_law!(order3, Gains::uniform(1.0).unwrap(), b, 13, 50),
        every_law!(order4, Gains::uniform(1.0).unwrap(), b, 14, 50),
        every_law!(order5, g1, b, 15, 50),
        every_law!(order6, Gains::uniform(1.0).unwrap(), b, 16, 50),
    ];
    let costs = [
        order1::COST,
        order2::COST,
        order3::COST,
        order4::COST,
        order5::COST,
        order6::COST,
    ];
    let totals: Vec<usize> = costs.iter().map(|c| c.total()).collect();
    println!("COST.total() of the unified law, orders 1..=6: {totals:?}");
    for (n, row) in rows.iter().enumerate() {
        let shown: Vec<String> = row
            .iter()
            .map(|(law, e)| format!("{law} {e:.1e}"))
            .collect();
        println!(
            "order {}: worst relative error of the closed-loop identity: {}",
            n + 1,
            shown.join(", ")
        );
    }
}

/// A wrong law must fail the check: the check is not vacuous.
#[test]
fn identity_detects_a_perturbed_law() {
    struct Perturbed(order2::Unified);
    impl Controller<2> for Perturbed {
        fn control(&self, x: &[f64; 2], r: &Reference<2>) -> Result<Output<2>, ControlError> {
            let mut out = self.0.control(x, r)?;
            out.u *= 1.0 + 1e-4;
            Ok(out)
        }
    }
    let law = Perturbed(order2::Unified::new(
        Gains::new([1.0, 2.0]).unwrap(),
        bounds(),
    ));
    let (e, est) = common::identity_error(
        &order2::Plant,
        &law,
        bounds(),
        [0.01, 0.5],
        [0.2, -0.3],
        0.02,
    );
    assert!(
        e > 1e-5 && est < 1e-9,
        "a 1e-4 change of u must show, got {e:e} (estimate {est:e})"
    );
}
