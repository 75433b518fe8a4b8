//! What the workspace's tests, benches and examples share, written once:
//! the paper's plants and the benchmark family as `macro_rules!` that
//! expand to a `#[blf_controller]` module in the caller's crate (or to its
//! source text, for the compiler's own tests), Ridders' differentiation and
//! a deterministic generator. Not published; no dependencies, `no_std`.
//!
//! ```ignore
//! blf_test_support::ex1!(pub mod ex1: f64, laws(unified, tee2009(p = 2)));
//! blf_test_support::family!(pub mod family8: f64, order = 8);
//! let src: &str = blf_test_support::ex2!(source);
//! ```
//!
//! The plant macros need `::blf_runtime` in the caller's crate.

#![cfg_attr(not(test), no_std)]

/// The paper's example 1: f1 = 0.1·x1², g1 = 1, f2 = 0.1·x1·x2 − 0.2·x1,
/// g2 = 1 + x1².
///
/// `ex1!(pub mod NAME: f64 | f32 [, attribute arguments])` expands to the
/// annotated module; `ex1!(source)` to its source text (`mod ex1 { … }`),
/// `ex1!(source NAME: f32)` to that of another name and type.
#[macro_export]
macro_rules! ex1 {
    (source) => {
        $crate::__ex1! { __source [ex1], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__ex1! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__ex1! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __ex1 {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub fn f1(x1: $t) -> $t {
                0.1 * x1 * x1
            }
            pub fn g1(_x1: $t) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t) -> $t {
                0.1 * x1 * x2 - 0.2 * x1
            }
            pub fn g2(x1: $t, _x2: $t) -> $t {
                1.0 + x1.powi(2)
            }
        }
    };
}

/// The paper's example 2: f1 = x1²·(1 − x1), g1 = 1, f2 = f3 = 0,
/// g2 = g3 = 1. The same forms as [`ex1!`].
#[macro_export]
macro_rules! ex2 {
    (source) => {
        $crate::__ex2! { __source [ex2], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__ex2! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__ex2! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __ex2 {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub fn f1(x1: $t) -> $t {
                x1 * x1 * (1.0 - x1)
            }
            pub fn g1(_x1: $t) -> $t {
                1.0
            }
            pub fn f2(_x1: $t, _x2: $t) -> $t {
                0.0
            }
            pub fn g2(_x1: $t, _x2: $t) -> $t {
                1.0
            }
            pub fn f3(_x1: $t, _x2: $t, _x3: $t) -> $t {
                0.0
            }
            pub fn g3(_x1: $t, _x2: $t, _x3: $t) -> $t {
                1.0
            }
        }
    };
}

/// A driven arm with module consts and an input gain that crosses zero:
/// f1 = 0, g1 = 1, f2 = −MGL·sin x1 − B·x2, g2 = GAIN·(1 + x1), with
/// MGL = 9.81·0.2, B = MGL/4 + π, GAIN = 2e-6·1.5 (so |g2| falls below the
/// laws' default floor 1e-6 for x1 near −1). The same forms as [`ex1!`].
#[macro_export]
macro_rules! arm {
    (source) => {
        $crate::__arm! { __source [arm], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__arm! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__arm! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __arm {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            const MGL: $t = 9.81 * 0.2;
            const B: $t = MGL / 4.0 + core::$t::consts::PI;
            const GAIN: $t = 2.0e-6 * 1.5;
            pub fn f1(_x1: $t) -> $t {
                0.0
            }
            pub fn g1(_x1: $t) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t) -> $t {
                -MGL * x1.sin() - B * x2
            }
            pub fn g2(x1: $t, _x2: $t) -> $t {
                GAIN * (1.0 + x1)
            }
        }
    };
}

/// A pendulum with its coefficients as run-time parameters,
/// J·θ̈ = −mgl·sin θ − b·θ̇ + u (θ in x1, θ̇ in x2): `Params { mgl, j, b }`,
/// f2 = −mgl/j·sin x1 − b/j·x2, g2 = 1/j (f1 = 0, g1 = 1). The same forms
/// as [`ex1!`].
#[macro_export]
macro_rules! pendulum {
    (source) => {
        $crate::__pendulum! { __source [pendulum], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__pendulum! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__pendulum! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __pendulum {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub struct Params {
                pub mgl: $t,
                pub j: $t,
                pub b: $t,
            }
            /// The values the examples and tests design with.
            pub const NOMINAL: Params = Params {
                mgl: 2.0,
                j: 0.5,
                b: 0.1,
            };
            /// A heavier, stiffer, more damped plant than `NOMINAL`
            /// (+10 % mgl, +30 % j, 3× b): the model mismatch they simulate.
            pub const MISMATCHED: Params = Params {
                mgl: 2.2,
                j: 0.65,
                b: 0.3,
            };
            pub fn f1(_x1: $t, _p: &Params) -> $t {
                0.0
            }
            pub fn g1(_x1: $t, _p: &Params) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t, p: &Params) -> $t {
                -p.mgl / p.j * x1.sin() - p.b / p.j * x2
            }
            pub fn g2(_x1: $t, _x2: $t, p: &Params) -> $t {
                1.0 / p.j
            }
        }
    };
}

/// The arm of [`arm!`] with its coefficients as run-time parameters:
/// `pub struct Params { mgl, b, gain }`, every function taking `p: &Params`
/// (f1 and g1 as `_p`), and `pub const NOMINAL: Params` holding the
/// values of `arm!`'s consts, computed the same way. The same forms as
/// [`ex1!`].
#[macro_export]
macro_rules! arm_params {
    (source) => {
        $crate::__arm_params! { __source [arm_params], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__arm_params! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__arm_params! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __arm_params {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub struct Params {
                pub mgl: $t,
                pub b: $t,
                pub gain: $t,
            }
            const MGL: $t = 9.81 * 0.2;
            pub const NOMINAL: Params = Params {
                mgl: MGL,
                b: MGL / 4.0 + core::$t::consts::PI,
                gain: 2.0e-6 * 1.5,
            };
            pub fn f1(_x1: $t, _p: &Params) -> $t {
                0.0
            }
            pub fn g1(_x1: $t, _p: &Params) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t, p: &Params) -> $t {
                -p.mgl * x1.sin() - p.b * x2
            }
            pub fn g2(x1: $t, _x2: $t, p: &Params) -> $t {
                p.gain * (1.0 + x1)
            }
        }
    };
}

/// Example 1 with a constant load d on ẋ2 as a parameter, `Params { d }`:
/// f2 = 0.1·x1·x2 − 0.2·x1 + d (the other functions as in [`ex1!`], taking
/// `&Params`), for adaptive laws (`adapt(d)`). The same forms as [`ex1!`].
#[macro_export]
macro_rules! ex1_load {
    (source) => {
        $crate::__ex1_load! { __source [ex1_load], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__ex1_load! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__ex1_load! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __ex1_load {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub struct Params {
                pub d: $t,
            }
            pub fn f1(x1: $t, _p: &Params) -> $t {
                0.1 * x1 * x1
            }
            pub fn g1(_x1: $t, _p: &Params) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t, p: &Params) -> $t {
                0.1 * x1 * x2 - 0.2 * x1 + p.d
            }
            pub fn g2(x1: $t, _x2: $t, _p: &Params) -> $t {
                1.0 + x1.powi(2)
            }
        }
    };
}

/// Example 2 with the coefficient of f1 as a parameter, `Params { a }`:
/// f1 = a·x1²·(1 − x1) (a = 1 is the paper's plant), for adaptive laws
/// (`adapt(a)`). The same forms as [`ex1!`].
#[macro_export]
macro_rules! ex2_coefficient {
    (source) => {
        $crate::__ex2_coefficient! { __source [ex2_coefficient], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__ex2_coefficient! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__ex2_coefficient! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __ex2_coefficient {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub struct Params {
                pub a: $t,
            }
            pub fn f1(x1: $t, p: &Params) -> $t {
                p.a * x1 * x1 * (1.0 - x1)
            }
            pub fn g1(_x1: $t, _p: &Params) -> $t {
                1.0
            }
            pub fn f2(_x1: $t, _x2: $t, _p: &Params) -> $t {
                0.0
            }
            pub fn g2(_x1: $t, _x2: $t, _p: &Params) -> $t {
                1.0
            }
            pub fn f3(_x1: $t, _x2: $t, _x3: $t, _p: &Params) -> $t {
                0.0
            }
            pub fn g3(_x1: $t, _x2: $t, _x3: $t, _p: &Params) -> $t {
                1.0
            }
        }
    };
}

/// A DC-motor-driven arm, J·θ̈ = u − b·θ̇ − mgl·sin θ − τ_L (θ in x1, θ̇ in
/// x2), with `Params { j, mgl, b, load }`: f2 = −(mgl·sin x1 + b·x2 +
/// load)/j, g2 = 1/j; affine in the friction b and the load, for adaptive
/// laws (`adapt(b, load)`). The same forms as [`ex1!`].
#[macro_export]
macro_rules! dc_arm {
    (source) => {
        $crate::__dc_arm! { __source [dc_arm], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__dc_arm! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__dc_arm! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __dc_arm {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub struct Params {
                pub j: $t,
                pub mgl: $t,
                pub b: $t,
                pub load: $t,
            }
            /// The arm the examples and tests simulate.
            pub const TRUTH: Params = Params {
                j: 0.05,
                mgl: 1.2,
                b: 0.4,
                load: 0.8,
            };
            /// What a design knows of it: no friction, no load.
            pub const MODEL: Params = Params {
                b: 0.0,
                load: 0.0,
                ..TRUTH
            };
            /// The output constraint |θ| < KY and the gains the examples
            /// and tests design with.
            pub const KY: $t = 0.6;
            pub const KAPPA: [$t; 2] = [2.0, 5.0];
            pub fn f1(_x1: $t, _p: &Params) -> $t {
                0.0
            }
            pub fn g1(_x1: $t, _p: &Params) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t, p: &Params) -> $t {
                -(p.mgl * x1.sin() + p.b * x2 + p.load) / p.j
            }
            pub fn g2(_x1: $t, _x2: $t, p: &Params) -> $t {
                1.0 / p.j
            }
        }
    };
}

/// Order 3 with two unknowns in f1, f2 and f3 and a known parameter next to
/// them, `Params { a, c, b }`: f1 = a·x1², f2 = b·sin x2 + c·x1·x2,
/// f3 = a·x2·x3 − b·cos x1 + tanh x3, g1 = 1, g2 = c + x1², g3 = 2 + tanh x2
/// (unmatched: every αᵢ reads θ̂). Compile it with `adapt(b, a)`, an order
/// that differs from the fields'. The same forms as [`ex1!`].
#[macro_export]
macro_rules! adaptive3 {
    (source) => {
        $crate::__adaptive3! { __source [adaptive3], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__adaptive3! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__adaptive3! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __adaptive3 {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub struct Params {
                pub a: $t,
                pub c: $t,
                pub b: $t,
            }
            pub fn f1(x1: $t, p: &Params) -> $t {
                p.a * x1 * x1
            }
            pub fn g1(_x1: $t, _p: &Params) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t, p: &Params) -> $t {
                p.b * x2.sin() + p.c * x1 * x2
            }
            pub fn g2(x1: $t, _x2: $t, p: &Params) -> $t {
                p.c + x1 * x1
            }
            pub fn f3(x1: $t, x2: $t, x3: $t, p: &Params) -> $t {
                p.a * x2 * x3 - p.b * x1.cos() + x3.tanh()
            }
            pub fn g3(_x1: $t, x2: $t, _x3: $t, _p: &Params) -> $t {
                2.0 + x2.tanh()
            }
        }
    };
}

/// A plant that calls every elementary function a body may use, for the
/// exporters: f2 = √(1+x1²) + e^(0.3·x2) + log10(2+x1²) + 0.1·sinh x1 +
/// cosh(0.2·x2) + tanh x2 + atan x1 + (1+x1²)^1.5/10 + ln(1+x2²) +
/// 0.01·tan x1 + ln(1+x1²)/(1 + x1⁻²) + 0.001/(1+x1²), g2 = 2 + cos x1
/// (f1 = x1, g1 = 1). The same forms as [`ex1!`].
#[macro_export]
macro_rules! zoo {
    (source) => {
        $crate::__zoo! { __source [zoo], f64 }
    };
    (source $name:ident : $t:ident) => {
        $crate::__zoo! { __source [$name], $t }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident $(, $($arg:tt)*)?) => {
        $crate::__zoo! { __module [$(#[$m])* $vis mod $name [$($($arg)*)?]], $t }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __zoo {
    ($cb:ident $head:tt, $t:ident) => {
        $crate::$cb! { $head
            pub fn f1(x1: $t) -> $t {
                x1
            }
            pub fn g1(_x1: $t) -> $t {
                1.0
            }
            pub fn f2(x1: $t, x2: $t) -> $t {
                let q = 1.0 + x1 * x1;
                q.sqrt() + (0.3 * x2).exp() + (1.0 + q).log10() + 0.1 * x1.sinh()
                    + (0.2 * x2).cosh() + x2.tanh() + x1.atan() + q.powf(1.5) / 10.0
                    + (1.0 + x2 * x2).ln() + 0.01 * x1.tan()
                    + q.ln() / (1.0 + x1.powi(-2))
                    + 0.001 * q.recip()
            }
            pub fn g2(x1: $t, _x2: $t) -> $t {
                2.0 + x1.cos()
            }
        }
    };
}

/// The benchmark family of order n (1..=16): f1 = 0.1·x1²,
/// f_i = 0.1·x_i·x1 + sin(x_(i−1)), g_i = 1 + x1²/(i+1).
///
/// `family!(pub mod NAME: f64, order = n [, attribute arguments])`, or
/// `family!(source NAME, order = n)` for the source text. Every f_i, g_i
/// takes x1..x_i, so the module allows unused variables and many arguments.
#[macro_export]
macro_rules! family {
    (source $name:ident, order = $n:tt) => {
        $crate::__family_count! { $n, __source [$name], f64 }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident, order = $n:tt $(, $($arg:tt)*)?) => {
        $crate::__family_count! {
            $n,
            __module [
                #[allow(unused_variables, clippy::too_many_arguments)]
                $(#[$m])* $vis mod $name [$($($arg)*)?]
            ],
            $t
        }
    };
}

/// The benchmark family of [`family!`] with two unknown parameters for
/// adaptive laws: `pub struct Params { a, b }` and fₙ + a·x1 + b·cos x1
/// (matched: only u reads θ̂), n in 1..=16. Compile it with `adapt(a, b)`:
/// `adaptive_family!(pub mod NAME: f64, order = n, adapt(a, b))`, or
/// `adaptive_family!(source NAME, order = n)` for the source text.
///
/// `adaptive_family!(source NAME, order = n, unknowns in f1)` (and the
/// module form with `unknowns in f1` after the order) is the unmatched
/// variant, f1 + a·x1 + b·cos x1 (every αᵢ reads θ̂), n in 2..=16,
/// for the cost of that case.
#[macro_export]
macro_rules! adaptive_family {
    (source $name:ident, order = $n:tt) => {
        $crate::__family_count! { $n, __adaptive (__source [$name]), f64 }
    };
    (source $name:ident, order = $n:tt, unknowns in f1) => {
        $crate::__family_count! { $n, __adaptive_f1 (__source [$name]), f64 }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident, order = $n:tt, unknowns in f1 $(, $($arg:tt)*)?) => {
        $crate::__family_count! {
            $n,
            __adaptive_f1 (
                __module [
                    #[allow(unused_variables, clippy::too_many_arguments)]
                    $(#[$m])* $vis mod $name [$($($arg)*)?]
                ]
            ),
            $t
        }
    };
    ($(#[$m:meta])* $vis:vis mod $name:ident : $t:ident, order = $n:tt $(, $($arg:tt)*)?) => {
        $crate::__family_count! {
            $n,
            __adaptive (
                __module [
                    #[allow(unused_variables, clippy::too_many_arguments)]
                    $(#[$m])* $vis mod $name [$($($arg)*)?]
                ]
            ),
            $t
        }
    };
}

/// The family's items with `Params` and the unknowns in fₙ (the last f),
/// handed on to `$cb`: walks the items, keeping all but the last pair.
#[doc(hidden)]
#[macro_export]
macro_rules! __adaptive {
    (($cb:ident $head:tt) $($items:tt)*) => {
        $crate::__adaptive! { @walk ($cb $head) [] $($items)* }
    };
    (
        @walk ($cb:ident $head:tt) [$($done:tt)*]
        pub fn $f:ident($x1:ident : $t:ty $(, $x:ident : $tx:ty)*) -> $r:ty { $($b:tt)* }
        pub fn $g:ident $gargs:tt -> $rg:ty { $($gb:tt)* }
    ) => {
        $crate::$cb! { $head
            pub struct Params {
                pub a: $t,
                pub b: $t,
            }
            $($done)*
            pub fn $f($x1: $t $(, $x: $tx)*, p: &Params) -> $r {
                $($b)* + p.a * $x1 + p.b * $x1.cos()
            }
            pub fn $g $gargs -> $rg { $($gb)* }
        }
    };
    (
        @walk ($cb:ident $head:tt) [$($done:tt)*]
        pub fn $f:ident $fargs:tt -> $r:ty { $($b:tt)* }
        pub fn $g:ident $gargs:tt -> $rg:ty { $($gb:tt)* }
        $($rest:tt)+
    ) => {
        $crate::__adaptive! {
            @walk ($cb $head)
            [$($done)* pub fn $f $fargs -> $r { $($b)* } pub fn $g $gargs -> $rg { $($gb)* }]
            $($rest)+
        }
    };
}

/// The family's items with `Params` and the unknowns in f1.
#[doc(hidden)]
#[macro_export]
macro_rules! __adaptive_f1 {
    (
        ($cb:ident $head:tt)
        pub fn f1($x1:ident : $t:ty) -> $r1:ty { $($b1:tt)* }
        $($rest:tt)*
    ) => {
        $crate::$cb! { $head
            pub struct Params {
                pub a: $t,
                pub b: $t,
            }
            pub fn f1($x1: $t, p: &Params) -> $r1 {
                $($b1)* + p.a * $x1 + p.b * $x1.cos()
            }
            $($rest)*
        }
    };
}

/// n as a unary count for the family's table walk.
#[doc(hidden)]
#[macro_export]
macro_rules! __family_count {
    (1, $($r:tt)*) => { $crate::__family! { [], $($r)* } };
    (2, $($r:tt)*) => { $crate::__family! { [_], $($r)* } };
    (3, $($r:tt)*) => { $crate::__family! { [_ _], $($r)* } };
    (4, $($r:tt)*) => { $crate::__family! { [_ _ _], $($r)* } };
    (5, $($r:tt)*) => { $crate::__family! { [_ _ _ _], $($r)* } };
    (6, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _], $($r)* } };
    (7, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _], $($r)* } };
    (8, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _], $($r)* } };
    (9, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _], $($r)* } };
    (10, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _ _], $($r)* } };
    (11, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _ _ _], $($r)* } };
    (12, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _ _ _ _], $($r)* } };
    (13, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _ _ _ _ _], $($r)* } };
    (14, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _ _ _ _ _ _], $($r)* } };
    (15, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _ _ _ _ _ _ _], $($r)* } };
    (16, $($r:tt)*) => { $crate::__family! { [_ _ _ _ _ _ _ _ _ _ _ _ _ _ _], $($r)* } };
}

/// Step 1 and the table of steps 2..16 (f_i, g_i, x_i, x_(i−1), i + 1).
/// Every identifier of the plant comes from this one definition, so the
/// parameters and the bodies share their hygiene.
#[doc(hidden)]
#[macro_export]
macro_rules! __family {
    ([$($count:tt)*], $cb:ident $head:tt, $t:ident) => {
        $crate::__family_step! {
            [$($count)*], $cb $head, $t, x1,
            [
                (f2 g2 x2 x1 3.0) (f3 g3 x3 x2 4.0) (f4 g4 x4 x3 5.0) (f5 g5 x5 x4 6.0)
                (f6 g6 x6 x5 7.0) (f7 g7 x7 x6 8.0) (f8 g8 x8 x7 9.0) (f9 g9 x9 x8 10.0)
                (f10 g10 x10 x9 11.0) (f11 g11 x11 x10 12.0) (f12 g12 x12 x11 13.0)
                (f13 g13 x13 x12 14.0) (f14 g14 x14 x13 15.0) (f15 g15 x15 x14 16.0)
                (f16 g16 x16 x15 17.0)
            ],
            [x1],
            [
                pub fn f1(x1: $t) -> $t {
                    0.1 * x1 * x1
                }
                pub fn g1(x1: $t) -> $t {
                    1.0 + x1 * x1 / 2.0
                }
            ]
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __family_step {
    ([], $cb:ident $head:tt, $t:ident, $x1:ident, $rows:tt, $params:tt, [$($body:tt)*]) => {
        $crate::$cb! { $head $($body)* }
    };
    (
        [_ $($count:tt)*], $cb:ident $head:tt, $t:ident, $x1:ident,
        [($f:ident $g:ident $x:ident $prev:ident $c:literal) $($rows:tt)*],
        [$($p:ident)*],
        [$($body:tt)*]
    ) => {
        $crate::__family_step! {
            [$($count)*], $cb $head, $t, $x1,
            [$($rows)*],
            [$($p)* $x],
            [
                $($body)*
                pub fn $f($($p: $t,)* $x: $t) -> $t {
                    0.1 * $x * $x1 + $prev.sin()
                }
                pub fn $g($($p: $t,)* $x: $t) -> $t {
                    1.0 + $x1 * $x1 / $c
                }
            ]
        }
    };
}

/// The annotated module (the plant macros' expansion).
#[doc(hidden)]
#[macro_export]
macro_rules! __module {
    ([$(#[$m:meta])* $vis:vis mod $name:ident [$($arg:tt)*]] $($body:tt)*) => {
        #[::blf_runtime::blf_controller($($arg)*)]
        $(#[$m])*
        $vis mod $name {
            $($body)*
        }
    };
}

/// The module's source text (the plant macros' `source` form).
#[doc(hidden)]
#[macro_export]
macro_rules! __source {
    ([$name:ident] $($body:tt)*) => {
        ::core::stringify!(mod $name { $($body)* })
    };
}

/// The source text of the family of order `n`, for `n` in 1..=16.
pub fn family_source(n: usize) -> Option<&'static str> {
    Some(match n {
        1 => family!(source family1, order = 1),
        2 => family!(source family2, order = 2),
        3 => family!(source family3, order = 3),
        4 => family!(source family4, order = 4),
        5 => family!(source family5, order = 5),
        6 => family!(source family6, order = 6),
        7 => family!(source family7, order = 7),
        8 => family!(source family8, order = 8),
        9 => family!(source family9, order = 9),
        10 => family!(source family10, order = 10),
        11 => family!(source family11, order = 11),
        12 => family!(source family12, order = 12),
        13 => family!(source family13, order = 13),
        14 => family!(source family14, order = 14),
        15 => family!(source family15, order = 15),
        16 => family!(source family16, order = 16),
        _ => return None,
    })
}

/// The derivative at 0 of `f` by Ridders' extrapolation of central
/// differences (steps h0, h0/1.4, …); returns (derivative, error estimate).
pub fn ridders(f: impl Fn(f64) -> f64, h0: f64) -> (f64, f64) {
    const CON: f64 = 1.4;
    const NTAB: usize = 10;
    let mut a = [[0.0f64; NTAB]; NTAB];
    let mut h = h0;
    a[0][0] = (f(h) - f(-h)) / (2.0 * h);
    let (mut best, mut err) = (a[0][0], f64::INFINITY);
    for i in 1..NTAB {
        h /= CON;
        a[0][i] = (f(h) - f(-h)) / (2.0 * h);
        let mut fac = CON * CON;
        for j in 1..=i {
            a[j][i] = (a[j - 1][i] * fac - a[j - 1][i - 1]) / (fac - 1.0);
            fac *= CON * CON;
            let e = (a[j][i] - a[j - 1][i])
                .abs()
                .max((a[j][i] - a[j - 1][i - 1]).abs());
            if e <= err {
                err = e;
                best = a[j][i];
            }
        }
        if (a[i][i] - a[i - 1][i - 1]).abs() >= 2.0 * err {
            break;
        }
    }
    (best, err)
}

/// SplitMix64 (Steele, Lea, Flood 2014): the same inputs on every run and
/// platform, no dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
}

/// `NAME_output` of a law exported with `blf export --lang c`: u, the zᵢ,
/// the αᵢ, Vₙ, V̇ₙ and, for an adaptive law of Q unknowns, θ̂′ (Q = 0 adds
/// no bytes at the end of a `repr(C)` struct, as in the C).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct COutput<T, const N: usize, const Q: usize = 0> {
    pub u: T,
    pub z: [T; N],
    pub alpha: [T; N],
    pub v: T,
    pub v_dot: T,
    pub theta_hat_dot: [T; Q],
}

impl<T: Copy, const N: usize, const Q: usize> COutput<T, N, Q> {
    /// Every field `value` (a sentinel that shows what the C wrote).
    pub fn filled(value: T) -> Self {
        COutput {
            u: value,
            z: [value; N],
            alpha: [value; N],
            v: value,
            v_dot: value,
            theta_hat_dot: [value; Q],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_are_the_plants() {
        // stringify! spaces tokens as it likes: compare without whitespace.
        let squeeze = |s: &str| s.split_whitespace().collect::<Vec<_>>().concat();
        let ex1 = squeeze(ex1!(source));
        assert!(ex1.starts_with("modex1{"), "{ex1}");
        assert!(ex1.contains("0.1*x1*x2-0.2*x1"), "{ex1}");
        let ex2 = squeeze(ex2!(source ex2_f32: f32));
        assert!(ex2.starts_with("modex2_f32{pubfnf1(x1:f32)->f32"), "{ex2}");
        let f3 = squeeze(family_source(3).unwrap());
        assert!(f3.starts_with("modfamily3{"), "{f3}");
        // f3(x1, x2, x3) = 0.1·x3·x1 + sin x2, g3 = 1 + x1²/4.
        assert!(
            f3.contains("fnf3(x1:f64,x2:f64,x3:f64)->f64{0.1*x3*x1+x2.sin()}"),
            "{f3}"
        );
        assert!(f3.contains("1.0+x1*x1/4.0"), "{f3}");
        assert!(!f3.contains("f4"), "{f3}");
        assert!(squeeze(family_source(16).unwrap()).contains("fng16("));
        assert_eq!(family_source(0), None);
        assert_eq!(family_source(17), None);
    }

    #[test]
    fn ridders_differentiates() {
        let (d, err) = ridders(|h| (1.0 + h).sin(), 0.1);
        assert!((d - 1.0f64.cos()).abs() < 1e-12, "{d}");
        assert!(err < 1e-10);
    }

    #[test]
    fn rng_is_splitmix64() {
        // The first output of SplitMix64 seeded with 0.
        assert_eq!(Rng(0).next_u64(), 0xE220_A839_7B1D_CDAF);
        let mut r = Rng(7);
        assert!(
            (0..1000)
                .map(|_| r.uniform(-1.0, 1.0))
                .all(|u| (-1.0..1.0).contains(&u))
        );
    }
}
