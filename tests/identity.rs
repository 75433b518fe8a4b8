//! The closed-loop identity V̇n = −κ1·κ̃1·r(z1)² − Σ κi·zi², checked by
//! differentiating the generated Vn numerically along the closed loop, for
//! orders 1..=6 on plants with nontrivial f_i and g_i.

mod common;

use blf_runtime::prelude::*;
use common::check_identity;

#[blf_controller]
pub mod order1 {
    pub fn f1(x1: f64) -> f64 {
        x1.sin() + x1.powi(3) / 3.0
    }
    pub fn g1(x1: f64) -> f64 {
        2.0 + x1.cos()
    }
}

#[blf_controller]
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

#[blf_controller]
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

#[blf_controller]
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

#[blf_controller]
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

#[blf_controller]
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

#[test]
fn identity_order_1() {
    let law = order1::Unified::new(Gains::new([1.3]).unwrap(), bounds());
    check_identity(&order1::Plant, &law, bounds(), 1, 200);
}

#[test]
fn identity_order_2() {
    let law = order2::Unified::new(Gains::new([1.0, 2.0]).unwrap(), bounds());
    check_identity(&order2::Plant, &law, bounds(), 2, 200);
}

#[test]
fn identity_order_3() {
    let b = Bounds::new(0.21, 0.61).unwrap();
    let law = order3::Unified::new(Gains::new([1.0, 0.5, 2.0]).unwrap(), b);
    check_identity(&order3::Plant, &law, b, 3, 200);
}

#[test]
fn identity_order_4() {
    let law = order4::Unified::new(Gains::new([1.0, 1.5, 2.0, 0.7]).unwrap(), bounds());
    check_identity(&order4::Plant, &law, bounds(), 4, 200);
}

#[test]
fn identity_order_5() {
    let law = order5::Unified::new(Gains::uniform(1.0).unwrap(), bounds());
    check_identity(&order5::Plant, &law, bounds(), 5, 200);
}

#[test]
fn identity_order_6() {
    let b = Bounds::new(0.3, 0.3).unwrap();
    let law = order6::Unified::new(Gains::new([2.0, 1.0, 1.0, 3.0, 1.0, 0.5]).unwrap(), b);
    check_identity(&order6::Plant, &law, b, 6, 200);
}

/// Worst relative error per order, printed with `--nocapture`.
#[test]
fn identity_report() {
    let b = bounds();
    let worst = [
        check_identity(
            &order1::Plant,
            &order1::Unified::new(Gains::uniform(1.0).unwrap(), b),
            b,
            11,
            100,
        ),
        check_identity(
            &order2::Plant,
            &order2::Unified::new(Gains::uniform(1.0).unwrap(), b),
            b,
            12,
            100,
        ),
        check_identity(
            &order3::Plant,
            &order3::Unified::new(Gains::uniform(1.0).unwrap(), b),
            b,
            13,
            100,
        ),
        check_identity(
            &order4::Plant,
            &order4::Unified::new(Gains::uniform(1.0).unwrap(), b),
            b,
            14,
            100,
        ),
        check_identity(
            &order5::Plant,
            &order5::Unified::new(Gains::uniform(1.0).unwrap(), b),
            b,
            15,
            100,
        ),
        check_identity(
            &order6::Plant,
            &order6::Unified::new(Gains::uniform(1.0).unwrap(), b),
            b,
            16,
            100,
        ),
    ];
    let shown: Vec<String> = worst.iter().map(|e| format!("{e:.1e}")).collect();
    println!("worst relative error of the closed-loop identity, orders 1..=6: {shown:?}");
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
