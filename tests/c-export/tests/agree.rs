//! The exported C (build.rs, src/plants.rs: every law of examples 1 and 2,
//! of the order-8 family, of the arm with module consts and a vanishing
//! input gain, of the same arm with `Params`, of the adaptive laws of
//! example 1 with a load and of the DC arm, of a plant calling every
//! elementary function, and of all but the family in f32) against the
//! macro's laws at 10⁴ random points a law, a third of them hostile (NaN,
//! ±∞, huge, tiny, outside the barrier, invalid gains): the same status for
//! every point, and u and every output within 1e-13 relative (f64) or
//! 1e-6 (f32); on x86-64, where gcc does not contract into FMAs by
//! default, bit for bit.

#![allow(unsafe_code, clippy::too_many_arguments)]

// Links the static library build.rs compiled (attached to this crate).
extern crate blf_c_export_tests;

use blf_runtime::prelude::*;
use blf_test_support::{COutput, Rng};

blf_test_support::ex1!(
    mod ex1: f64,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal)
);
blf_test_support::ex2!(
    mod ex2: f64,
    laws(unified(kappa_tilde = tight), tee2009(p = 4), sblf, quadratic, tan, universal)
);
blf_test_support::family!(
    mod family8: f64,
    order = 8,
    laws(unified, tee2009(p = 8), sblf, quadratic, tan, universal)
);
blf_test_support::arm!(
    mod arm: f64,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal)
);
blf_test_support::arm!(
    mod arm_f32: f32,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal),
    scalar = f32
);
blf_test_support::arm_params!(
    mod arm_params: f64,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal)
);
blf_test_support::arm_params!(
    mod arm_params_f32: f32,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal),
    scalar = f32
);
blf_test_support::ex1_load!(
    mod ex1_load: f64,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal),
    adapt(d)
);
blf_test_support::ex1_load!(
    mod ex1_load_f32: f32,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal),
    adapt(d),
    scalar = f32
);
blf_test_support::dc_arm!(
    mod dc_arm: f64,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal),
    adapt(b, load)
);
blf_test_support::adaptive3!(
    mod adaptive3: f64,
    laws(unified, tee2009(p = 4), sblf, quadratic, tan, universal),
    adapt(b, a)
);
blf_test_support::zoo!(
    mod zoo: f64,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal)
);
blf_test_support::zoo!(
    mod zoo_f32: f32,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal),
    scalar = f32
);
blf_test_support::ex1!(
    mod ex1_f32: f32,
    laws(unified, tee2009(p = 2), sblf, quadratic, tan, universal),
    scalar = f32
);
blf_test_support::ex2!(
    mod ex2_f32: f32,
    laws(unified, tee2009(p = 4), sblf, quadratic, tan, universal),
    scalar = f32
);

/// `NAME_params` of the arm with parameters (`arm_params!`'s `Params`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
struct CArmParams<T> {
    mgl: T,
    b: T,
    gain: T,
}

/// `NAME_params` of `ex1_load!` (d is adapted: the law does not read it).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
struct CLoadParams<T> {
    d: T,
}

/// `NAME_params` of `dc_arm!` (b and load are adapted).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
struct CDcArmParams {
    j: f64,
    mgl: f64,
    b: f64,
    load: f64,
}

/// `NAME_params` of `adaptive3!` (a and b adapted, c read).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
struct CAdaptive3Params {
    a: f64,
    c: f64,
    b: f64,
}

/// The `NAME_LAW_u` and `NAME_LAW_control` of the six laws of one exported
/// module `NAME` (with `params P`: of a module with `Params`, passed as
/// `const P *`; with `adaptive Q`: Q unknowns), as `c_NAME::LAW_u` and
/// `c_NAME::LAW_control`.
macro_rules! c_laws {
    ($c:ident = $name:literal: $t:ty, $n:literal $(, params $p:ty)? $(, adaptive $q:literal)?) => {
        mod $c {
            use super::*;
            c_laws!(@law $name, $t, $n, [$($p)?], [$($q)?], unified_u, unified_control);
            c_laws!(@law $name, $t, $n, [$($p)?], [$($q)?], tee2009_u, tee2009_control);
            c_laws!(@law $name, $t, $n, [$($p)?], [$($q)?], sblf_u, sblf_control);
            c_laws!(@law $name, $t, $n, [$($p)?], [$($q)?], quadratic_u, quadratic_control);
            c_laws!(@law $name, $t, $n, [$($p)?], [$($q)?], tan_u, tan_control);
            c_laws!(@law $name, $t, $n, [$($p)?], [$($q)?], universal_u, universal_control);
        }
    };
    (@law $name:literal, $t:ty, $n:literal, [$($p:ty)?], [$($q:literal)?], $u:ident, $control:ident) => {
        unsafe extern "C" {
            #[link_name = concat!($name, "_", stringify!($u))]
            pub fn $u(
                kappa: *const $t, ka: $t, kb: $t, $(params: *const $p,)? $(gamma: *const [$t; $q],)?
                x: *const $t, $(theta_hat: *const [$t; $q],)? yd: *const $t, u: *mut $t,
            ) -> i32;
            #[link_name = concat!($name, "_", stringify!($control))]
            pub fn $control(
                kappa: *const $t, ka: $t, kb: $t, $(params: *const $p,)? $(gamma: *const [$t; $q],)?
                x: *const $t, $(theta_hat: *const [$t; $q],)? yd: *const $t,
                out: *mut COutput<$t, $n, { 0 $(+ $q)? }>,
            ) -> i32;
        }
    };
}

c_laws!(c_ex1 = "ex1": f64, 2);
c_laws!(c_ex2 = "ex2": f64, 3);
c_laws!(c_family8 = "family8": f64, 8);
c_laws!(c_arm = "arm": f64, 2);
c_laws!(c_ex1_f32 = "ex1_f32": f32, 2);
c_laws!(c_ex2_f32 = "ex2_f32": f32, 3);
c_laws!(c_arm_f32 = "arm_f32": f32, 2);
c_laws!(c_arm_params = "arm_params": f64, 2, params CArmParams<f64>);
c_laws!(c_arm_params_f32 = "arm_params_f32": f32, 2, params CArmParams<f32>);
c_laws!(c_ex1_load = "ex1_load": f64, 2, params CLoadParams<f64>, adaptive 1);
c_laws!(c_ex1_load_f32 = "ex1_load_f32": f32, 2, params CLoadParams<f32>, adaptive 1);
c_laws!(c_dc_arm = "dc_arm": f64, 2, params CDcArmParams, adaptive 2);
c_laws!(c_adaptive3 = "adaptive3": f64, 3, params CAdaptive3Params, adaptive 2);
c_laws!(c_zoo = "zoo": f64, 2);
c_laws!(c_zoo_f32 = "zoo_f32": f32, 2);

mod support;
use support::{INVALID_PARAMETER, Stats, TOL_F32, TOL_F64, close, pick, status};

/// Compares one law of one module with its C functions; returns the
/// count of each status.
///
/// With `params = gen`, the module has `Params`: `gen(rng, hostile)` gives
/// the law's `Params` and the C's `NAME_params` with the same values. With
/// `adaptive = Q` as well, its laws are adaptive in Q unknowns: γ and θ̂
/// are drawn like the gains and the states.
macro_rules! agree {
    // The options as one group (from `every_law!`).
    ($law:path, $c_u:path, $c_control:path, $t:ty, $n:literal, $rng:expr, $tol:expr, [$($opt:tt)*]) => {
        agree!($law, $c_u, $c_control, $t, $n, $rng, $tol $($opt)*)
    };
    ($law:path, $c_u:path, $c_control:path, $t:ty, $n:literal, $rng:expr, $tol:expr $(, params = $gen:expr)? $(, adaptive = $q:literal)?) => {{
        const Q: usize = 0 $(+ $q)?;
        let rng: &mut Rng = $rng;
        let mut stats: Stats = [0; 8];
        for k in 0..10_000 {
            let hostile = k % 3 == 0;
            let kappa: [$t; $n] = std::array::from_fn(|_| pick(rng, 0.5, 5.0, hostile) as $t);
            let (ka, kb) = (
                pick(rng, 0.05, 1.0, hostile) as $t,
                pick(rng, 0.05, 1.0, hostile) as $t,
            );
            let yd: [$t; $n + 1] = std::array::from_fn(|_| pick(rng, -1.0, 1.0, hostile) as $t);
            // z1 over 1.1·(−ka, kb): inside the barrier, and a little outside.
            let z1 =
                rng.uniform(-1.1, 1.1) * f64::from(if rng.next_u64() % 2 == 0 { ka } else { kb });
            let x: [$t; $n] = std::array::from_fn(|i| {
                if i == 0 {
                    pick(rng, f64::from(yd[0]) + z1, f64::from(yd[0]) + z1, hostile) as $t
                } else {
                    pick(rng, -1.0, 1.0, hostile) as $t
                }
            });
            let gamma: [$t; Q] = std::array::from_fn(|_| pick(rng, 0.5, 5.0, hostile) as $t);
            let theta_hat: [$t; Q] = std::array::from_fn(|_| pick(rng, -2.0, 2.0, hostile) as $t);
            let mut c_u: $t = -7.0;
            let mut c_out = COutput::<$t, $n, Q>::filled(-7.0);
            $( let (params, c_params) = ($gen)(&mut *rng, hostile); )?
            // SAFETY: the pointers are to arrays of the sizes the header
            // declares, and to a `NAME_params` of its layout.
            let (su, sc) = unsafe {
                (
                    $c_u(
                        kappa.as_ptr(), ka, kb, $({ stringify!($gen); &c_params },)? $({ stringify!($q); &gamma },)?
                        x.as_ptr(), $({ stringify!($q); &theta_hat },)? yd.as_ptr(), &mut c_u,
                    ),
                    $c_control(
                        kappa.as_ptr(), ka, kb, $({ stringify!($gen); &c_params },)? $({ stringify!($q); &gamma },)?
                        x.as_ptr(), $({ stringify!($q); &theta_hat },)? yd.as_ptr(), &mut c_out,
                    ),
                )
            };
            let (Ok(gains), Ok(bounds), Ok(adaptation)) =
                (Gains::new(kappa), Bounds::new(ka, kb), Adaptation::new(gamma))
            else {
                assert_eq!(
                    (su, sc),
                    (INVALID_PARAMETER, INVALID_PARAMETER),
                    "{}: kappa = {kappa:?}, ka = {ka}, kb = {kb}, gamma = {gamma:?}",
                    stringify!($law)
                );
                assert_eq!(c_u, -7.0, "written on error");
                stats[INVALID_PARAMETER as usize] += 1;
                continue;
            };
            let _ = (adaptation, theta_hat);
            let law = <$law>::new(gains, bounds $(, { stringify!($gen); params })? $(, { stringify!($q); adaptation })?);
            let r = Reference::new(yd[0], std::array::from_fn(|i| yd[i + 1]));
            // `u` checks only u among the results, `control` every output.
            match law.u(&x, $({ stringify!($q); &theta_hat },)? &r) {
                Ok(u) => {
                    assert_eq!(
                        su,
                        0,
                        "{}::u: C refuses x = {x:?}, r = {r:?}",
                        stringify!($law)
                    );
                    assert!(
                        close(f64::from(u), f64::from(c_u), $tol),
                        "{}::u: {u} vs C {c_u}",
                        stringify!($law)
                    );
                }
                Err(e) => {
                    assert_eq!(
                        su,
                        status(&e),
                        "{}::u: {e:?} at x = {x:?}, r = {r:?}",
                        stringify!($law)
                    );
                    assert_eq!(c_u, -7.0, "written on error");
                }
            }
            match law.control(&x, $({ stringify!($q); &theta_hat },)? &r) {
                Ok(out) => {
                    assert_eq!(
                        sc,
                        0,
                        "{}: C refuses x = {x:?}, r = {r:?}",
                        stringify!($law)
                    );
                    let pairs = [(out.u, c_out.u), (out.v, c_out.v), (out.v_dot, c_out.v_dot)]
                        .into_iter()
                        .chain(out.z.iter().copied().zip(c_out.z))
                        .chain(out.alpha.iter().copied().zip(c_out.alpha))
                        $( .chain({ stringify!($q); out.theta_hat_dot.iter().copied().zip(c_out.theta_hat_dot) }) )?;
                    for (a, b) in pairs {
                        assert!(
                            close(f64::from(a), f64::from(b), $tol),
                            "{}: {a} vs C {b} at x = {x:?}, r = {r:?}",
                            stringify!($law)
                        );
                    }
                    stats[0] += 1;
                }
                Err(e) => {
                    assert_eq!(
                        sc,
                        status(&e),
                        "{}: {e:?} at x = {x:?}, r = {r:?}",
                        stringify!($law)
                    );
                    assert_eq!(c_out.u, -7.0, "written on error");
                    stats[sc as usize] += 1;
                }
            }
        }
        stats
    }};
}

/// [`agree!`] for the six laws of a module `NAME` and their C (`c_NAME`,
/// see [`c_laws!`]), with the same scalar, order, tolerance and options
/// (`, params = gen`, `, adaptive = Q`), in one stream of points.
macro_rules! every_law {
    ($rng:expr, $t:ty, $n:literal, $tol:expr, $opts:tt; $rust:ident, $c:ident) => {
        every_law!(@each $rng, $t, $n, $tol, $opts; $rust, $c;
            Unified unified_u unified_control, Tee2009 tee2009_u tee2009_control,
            Sblf sblf_u sblf_control, Quadratic quadratic_u quadratic_control,
            Tan tan_u tan_control, Universal universal_u universal_control)
    };
    (@each $rng:expr, $t:ty, $n:literal, $tol:expr, $opts:tt; $rust:ident, $c:ident;
        $($law:ident $u:ident $control:ident),*) => {
        [$(agree!($rust::$law, $c::$u, $c::$control, $t, $n, $rng, $tol, $opts)),*]
    };
}

/// Prints the counts and asserts that the points reached every outcome
/// the checks can produce here: admissible points, bad states, references
/// and parameters for every law, z1 outside the barrier for every law with
/// one, and `also` (a gain below the floor, a non-finite result) somewhere.
fn report(module: &str, stats: &[Stats], also: &[usize]) {
    for (law, s) in stats.iter().enumerate() {
        println!(
            "{module} law {law}: ok {}, state {}, reference {}, barrier {}, gain {}, result {}, parameter {}, estimate {}",
            s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7]
        );
        assert!(
            s[0] > 3000,
            "{module} law {law}: only {} admissible points",
            s[0]
        );
        for status in [1, 2, 6] {
            assert!(
                s[status] > 50,
                "{module} law {law}: status {status} only {} times",
                s[status]
            );
        }
    }
    // The barrier laws refuse z1 outside it (the quadratic law, index 3, has none).
    for (law, s) in stats.iter().enumerate().filter(|(i, _)| *i != 3) {
        assert!(
            s[3] > 100,
            "{module} law {law}: barrier status only {} times",
            s[3]
        );
    }
    for &status in also {
        let total: usize = stats.iter().map(|s| s[status]).sum();
        assert!(total > 0, "{module}: status {status} never reached");
    }
}

#[test]
fn ex1_every_law_agrees() {
    let mut rng = Rng(0xE1);
    let stats = every_law!(&mut rng, f64, 2, TOL_F64, []; ex1, c_ex1);
    report("ex1", &stats, &[4, 5]);
}

#[test]
fn ex2_every_law_agrees() {
    let mut rng = Rng(0xE2);
    let stats = every_law!(&mut rng, f64, 3, TOL_F64, []; ex2, c_ex2);
    report("ex2", &stats, &[5]);
}

#[test]
fn family8_every_law_agrees() {
    let mut rng = Rng(0xF8);
    let stats = every_law!(&mut rng, f64, 8, TOL_F64, []; family8, c_family8);
    report("family8", &stats, &[4, 5]);
}

#[test]
fn arm_every_law_agrees() {
    let mut rng = Rng(0xA4);
    let stats = every_law!(&mut rng, f64, 2, TOL_F64, []; arm, c_arm);
    report("arm", &stats, &[4, 5]);
}

#[test]
fn ex1_f32_every_law_agrees() {
    let mut rng = Rng(0x1F32);
    let stats = every_law!(&mut rng, f32, 2, TOL_F32, []; ex1_f32, c_ex1_f32);
    report("ex1_f32", &stats, &[]);
}

#[test]
fn ex2_f32_every_law_agrees() {
    let mut rng = Rng(0x2F32);
    let stats = every_law!(&mut rng, f32, 3, TOL_F32, []; ex2_f32, c_ex2_f32);
    report("ex2_f32", &stats, &[]);
}

#[test]
fn arm_f32_every_law_agrees() {
    let mut rng = Rng(0xAF32);
    let stats = every_law!(&mut rng, f32, 2, TOL_F32, []; arm_f32, c_arm_f32);
    report("arm_f32", &stats, &[4]);
}

#[test]
fn zoo_every_law_agrees() {
    let mut rng = Rng(0x200);
    let stats = every_law!(&mut rng, f64, 2, TOL_F64, []; zoo, c_zoo);
    report("zoo", &stats, &[5]);
}

#[test]
fn zoo_f32_every_law_agrees() {
    let mut rng = Rng(0x2F3);
    let stats = every_law!(&mut rng, f32, 2, TOL_F32, []; zoo_f32, c_zoo_f32);
    report("zoo_f32", &stats, &[]);
}

/// `arm_params!`'s parameters, near its consts' values, sometimes hostile
/// (so that the C's and the law's parameter checks are compared too).
fn arm_params_of(rng: &mut Rng, hostile: bool) -> (arm_params::Params, CArmParams<f64>) {
    let n = arm_params::NOMINAL;
    let (mgl, b, gain) = (
        pick(rng, 0.5 * n.mgl, 1.5 * n.mgl, hostile),
        pick(rng, 0.5 * n.b, 1.5 * n.b, hostile),
        pick(rng, 0.5 * n.gain, 1.5 * n.gain, hostile),
    );
    (
        arm_params::Params { mgl, b, gain },
        CArmParams { mgl, b, gain },
    )
}

/// The same in f32.
fn arm_params_f32_of(rng: &mut Rng, hostile: bool) -> (arm_params_f32::Params, CArmParams<f32>) {
    let (p, _) = arm_params_of(rng, hostile);
    let (mgl, b, gain) = (p.mgl as f32, p.b as f32, p.gain as f32);
    (
        arm_params_f32::Params { mgl, b, gain },
        CArmParams { mgl, b, gain },
    )
}

#[test]
fn arm_params_every_law_agrees() {
    let mut rng = Rng(0xA5);
    let stats =
        every_law!(&mut rng, f64, 2, TOL_F64, [, params = arm_params_of]; arm_params, c_arm_params);
    report("arm_params", &stats, &[4, 5]);
}

#[test]
fn arm_params_f32_every_law_agrees() {
    let mut rng = Rng(0xA6);
    let stats = every_law!(&mut rng, f32, 2, TOL_F32, [, params = arm_params_f32_of]; arm_params_f32, c_arm_params_f32);
    report("arm_params_f32", &stats, &[4]);
}

/// `ex1_load!`'s parameter (not read by the adaptive law: any value).
fn load_of(rng: &mut Rng, hostile: bool) -> (ex1_load::Params, CLoadParams<f64>) {
    let d = pick(rng, -5.0, 5.0, hostile);
    (ex1_load::Params { d }, CLoadParams { d })
}

/// The same in f32.
fn load_f32_of(rng: &mut Rng, hostile: bool) -> (ex1_load_f32::Params, CLoadParams<f32>) {
    let d = pick(rng, -5.0, 5.0, hostile) as f32;
    (ex1_load_f32::Params { d }, CLoadParams { d })
}

/// `dc_arm!`'s parameters: j and mgl read by the law (sometimes hostile),
/// b and load adapted.
fn dc_arm_of(rng: &mut Rng, hostile: bool) -> (dc_arm::Params, CDcArmParams) {
    let (j, mgl, b, load) = (
        pick(rng, 0.02, 0.2, hostile),
        pick(rng, 0.5, 2.0, hostile),
        pick(rng, 0.0, 1.0, hostile),
        pick(rng, -1.0, 1.0, hostile),
    );
    (
        dc_arm::Params { j, mgl, b, load },
        CDcArmParams { j, mgl, b, load },
    )
}

#[test]
fn ex1_load_every_law_agrees() {
    let mut rng = Rng(0xAD1);
    let stats = every_law!(&mut rng, f64, 2, TOL_F64, [, params = load_of, adaptive = 1]; ex1_load, c_ex1_load);
    report("ex1_load", &stats, &[4, 5, 7]);
}

#[test]
fn ex1_load_f32_every_law_agrees() {
    let mut rng = Rng(0xAD2);
    let stats = every_law!(&mut rng, f32, 2, TOL_F32, [, params = load_f32_of, adaptive = 1]; ex1_load_f32, c_ex1_load_f32);
    report("ex1_load_f32", &stats, &[7]);
}

#[test]
fn dc_arm_every_law_agrees() {
    let mut rng = Rng(0xAD3);
    let stats = every_law!(&mut rng, f64, 2, TOL_F64, [, params = dc_arm_of, adaptive = 2]; dc_arm, c_dc_arm);
    report("dc_arm", &stats, &[5, 7]);
}

/// `adaptive3!`'s parameters: c read by the law (sometimes hostile), a and b
/// adapted.
fn adaptive3_of(rng: &mut Rng, hostile: bool) -> (adaptive3::Params, CAdaptive3Params) {
    let (a, c, b) = (
        pick(rng, -1.0, 1.0, hostile),
        pick(rng, 1.0, 2.0, hostile),
        pick(rng, -1.0, 1.0, hostile),
    );
    (adaptive3::Params { a, c, b }, CAdaptive3Params { a, c, b })
}

/// The unmatched case (every αᵢ reads θ̂, so Γ and ∂α/∂θ̂ enter u), with
/// `adapt(b, a)` in another order than the fields.
#[test]
fn adaptive3_every_law_agrees() {
    let mut rng = Rng(0xAD4);
    let stats = every_law!(&mut rng, f64, 3, TOL_F64, [, params = adaptive3_of, adaptive = 2]; adaptive3, c_adaptive3);
    report("adaptive3", &stats, &[7]);
}
