//! A magnetic-levitation plant, shared by `examples/stall.rs` and
//! `tests/stall.rs`: a steel ball under an electromagnet.
//!
//! * x1: the air gap (m), growing downwards; x2 = ẋ1 (m/s);
//! * x3: the coil current squared, i² (A²), driven by a current amplifier
//!   with a 10 ms time constant; u is the commanded i²;
//! * m ẍ1 = m·g − C·i²/x1² (C = 4.9e-5 N·m²/A²), so
//!   ẋ2 = g − (C/m)·x3/x1², ẋ3 = (u − x3)/τ.
//!
//! The mass is a parameter: the law is designed on the nominal 50 g, the
//! plant may carry another.

#[blf_runtime::blf_controller]
pub mod maglev {
    const G: f64 = 9.81;
    const C: f64 = 4.9e-5;
    const TAU: f64 = 0.01;

    pub struct Params {
        /// The ball's mass (kg).
        pub m: f64,
    }

    pub fn f1(_x1: f64, _p: &Params) -> f64 {
        0.0
    }
    pub fn g1(_x1: f64, _p: &Params) -> f64 {
        1.0
    }
    pub fn f2(_x1: f64, _x2: f64, _p: &Params) -> f64 {
        G
    }
    pub fn g2(x1: f64, _x2: f64, p: &Params) -> f64 {
        -C / (p.m * x1 * x1)
    }
    pub fn f3(_x1: f64, _x2: f64, x3: f64, _p: &Params) -> f64 {
        -x3 / TAU
    }
    pub fn g3(_x1: f64, _x2: f64, _x3: f64, _p: &Params) -> f64 {
        1.0 / TAU
    }
}

/// The nominal mass (kg) the law is designed on.
pub const M_NOMINAL: f64 = 0.05;

/// The gap reference (m) and the state at rest there for a mass `m`: the
/// current that carries the ball.
pub fn at_rest(m: f64) -> [f64; 3] {
    let gap = 0.01;
    [gap, 0.0, 9.81 * m * gap * gap / 4.9e-5]
}
