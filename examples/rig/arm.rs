//! The third-order DC-motor arm of docs/hardware.md, shared by the
//! examples that run it (`hardware`, `constraints`).

/// The arm, J θ̈ = −mgl sin θ − b θ̇ + Kt i, L di/dt = −R i − Ke θ̇ + u
/// (u in volts), with inertia `$j` and the attribute arguments that follow it:
/// one source for the model and the rig. With `load` first, the module has
/// `Params { load }`, a load torque on J θ̈ (for `adapt(load)`).
macro_rules! arm {
    ($(#[$doc:meta])* load $name:ident, $j:literal $(, $($attr:tt)*)?) => {
        arm!(@module [$(#[$doc])*] $name, $j, [$($($attr)*)?],
            [
                /// The load torque (N·m) on the arm.
                pub struct Params {
                    pub load: f64,
                }
            ],
            [, _p: &Params], [, p: &Params], [- p.load]);
    };
    ($(#[$doc:meta])* $name:ident, $j:literal $(, $($attr:tt)*)?) => {
        arm!(@module [$(#[$doc])*] $name, $j, [$($($attr)*)?], [], [], [], []);
    };
    (@module [$($doc:tt)*] $name:ident, $j:literal, [$($attr:tt)*], [$($params:tt)*],
        [$($p:tt)*], [$($p2:tt)*], [$($load:tt)*]) => {
        $($doc)*
        #[blf_controller($($attr)*)]
        pub mod $name {
            const J: f64 = $j;
            const MGL: f64 = 1.0;
            const B: f64 = 0.05;
            const KT: f64 = 0.6;
            const R: f64 = 1.5;
            const L: f64 = 0.02;
            $($params)*
            pub fn f1(_x1: f64 $($p)*) -> f64 {
                0.0
            }
            pub fn g1(_x1: f64 $($p)*) -> f64 {
                1.0
            }
            pub fn f2(x1: f64, x2: f64 $($p2)*) -> f64 {
                (-MGL * x1.sin() - B * x2 $($load)*) / J
            }
            pub fn g2(_x1: f64, _x2: f64 $($p)*) -> f64 {
                KT / J
            }
            pub fn f3(_x1: f64, x2: f64, x3: f64 $($p)*) -> f64 {
                (-R * x3 - KT * x2) / L
            }
            pub fn g3(_x1: f64, _x2: f64, _x3: f64 $($p)*) -> f64 {
                1.0 / L
            }
        }
    };
}
