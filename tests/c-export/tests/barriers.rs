//! The exported C of laws with `barrier(...)` and `time_varying_bounds`
//! (src/plants.rs: example 2 with barriers on z2 and z3, the zoo and
//! example 1 in f32 with one on z2; the zoo, example 2 with a barrier on z3
//! and example 1 in f32 with one on z2, each with moving bounds on z1)
//! against the macro's laws at 10⁴ random points a law, a third of them
//! hostile: the same status for every point (z_i outside its barrier is
//! `OUTSIDE_STEP_BARRIER`, 8; a bad moving bound `INVALID_BOUND`, 9), and
//! every output bit for bit on x86-64 (1e-13 / 1e-6 relative elsewhere, as
//! in agree.rs).

#![allow(unsafe_code)]

extern crate blf_c_export_tests;

use blf_runtime::MovingBounds;
use blf_runtime::prelude::*;
use blf_test_support::{COutput, Rng};

mod support;
use support::{INVALID_PARAMETER, TOL_F32, TOL_F64, close, pick, status};

blf_test_support::ex2!(mod ex2_barriers: f64, laws(unified, sblf, universal), barrier(z2, z3));
blf_test_support::zoo!(
    mod zoo_barrier: f64,
    laws(unified(kappa_tilde = tight), sblf, universal),
    barrier(z2)
);
blf_test_support::ex1!(
    mod ex1_barrier_f32: f32,
    laws(unified, sblf, universal),
    barrier(z2),
    scalar = f32
);
blf_test_support::zoo!(mod zoo_moving: f64, time_varying_bounds);
blf_test_support::ex2!(mod ex2_moving: f64, time_varying_bounds, barrier(z3));
blf_test_support::ex1!(
    mod ex1_moving_f32: f32,
    time_varying_bounds,
    barrier(z2),
    scalar = f32
);

/// The bounds a C function takes: the fixed ones (`bounds[K][2]`, or `ka,
/// kb` when z1's are the only ones) and the moving ones (`ka_t`, `kb_t`).
struct Inputs<T> {
    fixed: Vec<[T; 2]>,
    moving: Option<(Vec<T>, Vec<T>)>,
}

/// `NAME_LAW_u` and `NAME_LAW_control` of each law of a module, and safe
/// wrappers `LAW(kappa, inputs, x, yd, u, out)` that pass the bounds as the
/// module's C takes them (`fixed`: z1's as `ka, kb`; `steps`: an array;
/// `moving`: `ka_t, kb_t`, then an array if K > 0).
macro_rules! c_laws {
    ($c:ident = $name:literal: $t:ty, $n:literal, $shape:ident, [$($law:ident),*]) => {
        mod $c {
            use super::*;
            $(c_laws!(@law $name, $t, $n, $shape, $law);)*
        }
    };
    (@law $name:literal, $t:ty, $n:literal, steps, $law:ident) => {
        pub fn $law(kappa: &[$t; $n], b: &Inputs<$t>, x: &[$t; $n], yd: &[$t; $n + 1], u: &mut $t, out: &mut COutput<$t, $n, 0>) -> (i32, i32) {
            unsafe extern "C" {
                #[link_name = concat!($name, "_", stringify!($law), "_u")]
                fn f_u(kappa: *const $t, bounds: *const [$t; 2], x: *const $t, yd: *const $t, u: *mut $t) -> i32;
                #[link_name = concat!($name, "_", stringify!($law), "_control")]
                fn f_control(kappa: *const $t, bounds: *const [$t; 2], x: *const $t, yd: *const $t, out: *mut COutput<$t, $n, 0>) -> i32;
            }
            // SAFETY: arrays of the sizes the header declares.
            unsafe {
                (
                    f_u(kappa.as_ptr(), b.fixed.as_ptr(), x.as_ptr(), yd.as_ptr(), u),
                    f_control(kappa.as_ptr(), b.fixed.as_ptr(), x.as_ptr(), yd.as_ptr(), out),
                )
            }
        }
    };
    (@law $name:literal, $t:ty, $n:literal, moving, $law:ident) => {
        pub fn $law(kappa: &[$t; $n], b: &Inputs<$t>, x: &[$t; $n], yd: &[$t; $n + 1], u: &mut $t, out: &mut COutput<$t, $n, 0>) -> (i32, i32) {
            unsafe extern "C" {
                #[link_name = concat!($name, "_", stringify!($law), "_u")]
                fn f_u(kappa: *const $t, ka_t: *const $t, kb_t: *const $t, x: *const $t, yd: *const $t, u: *mut $t) -> i32;
                #[link_name = concat!($name, "_", stringify!($law), "_control")]
                fn f_control(kappa: *const $t, ka_t: *const $t, kb_t: *const $t, x: *const $t, yd: *const $t, out: *mut COutput<$t, $n, 0>) -> i32;
            }
            let (ka, kb) = b.moving.as_ref().expect("moving bounds");
            // SAFETY: arrays of the sizes the header declares.
            unsafe {
                (
                    f_u(kappa.as_ptr(), ka.as_ptr(), kb.as_ptr(), x.as_ptr(), yd.as_ptr(), u),
                    f_control(kappa.as_ptr(), ka.as_ptr(), kb.as_ptr(), x.as_ptr(), yd.as_ptr(), out),
                )
            }
        }
    };
    (@law $name:literal, $t:ty, $n:literal, moving_steps, $law:ident) => {
        pub fn $law(kappa: &[$t; $n], b: &Inputs<$t>, x: &[$t; $n], yd: &[$t; $n + 1], u: &mut $t, out: &mut COutput<$t, $n, 0>) -> (i32, i32) {
            unsafe extern "C" {
                #[link_name = concat!($name, "_", stringify!($law), "_u")]
                fn f_u(kappa: *const $t, ka_t: *const $t, kb_t: *const $t, bounds: *const [$t; 2], x: *const $t, yd: *const $t, u: *mut $t) -> i32;
                #[link_name = concat!($name, "_", stringify!($law), "_control")]
                fn f_control(kappa: *const $t, ka_t: *const $t, kb_t: *const $t, bounds: *const [$t; 2], x: *const $t, yd: *const $t, out: *mut COutput<$t, $n, 0>) -> i32;
            }
            let (ka, kb) = b.moving.as_ref().expect("moving bounds");
            // SAFETY: arrays of the sizes the header declares.
            unsafe {
                (
                    f_u(kappa.as_ptr(), ka.as_ptr(), kb.as_ptr(), b.fixed.as_ptr(), x.as_ptr(), yd.as_ptr(), u),
                    f_control(kappa.as_ptr(), ka.as_ptr(), kb.as_ptr(), b.fixed.as_ptr(), x.as_ptr(), yd.as_ptr(), out),
                )
            }
        }
    };
}

c_laws!(c_ex2_barriers = "ex2_barriers": f64, 3, steps, [unified, sblf, universal]);
c_laws!(c_zoo_barrier = "zoo_barrier": f64, 2, steps, [unified, sblf, universal]);
c_laws!(c_ex1_barrier_f32 = "ex1_barrier_f32": f32, 2, steps, [unified, sblf, universal]);
c_laws!(c_zoo_moving = "zoo_moving": f64, 2, moving, [unified]);
c_laws!(c_ex2_moving = "ex2_moving": f64, 3, moving_steps, [unified]);
c_laws!(c_ex1_moving_f32 = "ex1_moving_f32": f32, 2, moving_steps, [unified]);

/// One law against its C at 10⁴ points. `$k` fixed barrier steps (z1's
/// first unless `moving`), the law built by `$new(gains, bounds)`; with
/// `moving`, z1's bounds and their derivatives drawn with each point.
macro_rules! agree {
    ($new:expr, $c:path, $t:ty, $n:literal, $k:literal, $moving:literal, $rng:expr, $tol:expr) => {{
        let rng: &mut Rng = $rng;
        let mut stats = [0usize; 10];
        for i in 0..10_000 {
            let hostile = i % 3 == 0;
            let kappa: [$t; $n] = std::array::from_fn(|_| pick(rng, 0.5, 5.0, hostile) as $t);
            // Bounds of the later steps wide enough that a random state is
            // inside them as often as not.
            let fixed: Vec<[$t; 2]> = (0..$k)
                .map(|j| {
                    let (lo, hi) = if j == 0 && !$moving { (0.05, 1.0) } else { (0.5, 40.0) };
                    [pick(rng, lo, hi, hostile) as $t, pick(rng, lo, hi, hostile) as $t]
                })
                .collect();
            let moving = $moving.then(|| {
                let bound = |rng: &mut Rng| -> Vec<$t> {
                    (0..=$n)
                        .map(|m| if m == 0 { pick(rng, 0.05, 1.0, hostile) } else { pick(rng, -2.0, 2.0, hostile) } as $t)
                        .collect()
                };
                (bound(rng), bound(rng))
            });
            let z1_bounds = match &moving {
                Some((ka, kb)) => [ka[0], kb[0]],
                None => fixed[0],
            };
            let yd: [$t; $n + 1] = std::array::from_fn(|_| pick(rng, -1.0, 1.0, hostile) as $t);
            let z1 = rng.uniform(-1.1, 1.1) * f64::from(z1_bounds[rng.next_u64() as usize % 2]);
            let x: [$t; $n] = std::array::from_fn(|i| {
                if i == 0 {
                    pick(rng, f64::from(yd[0]) + z1, f64::from(yd[0]) + z1, hostile) as $t
                } else {
                    pick(rng, -2.0, 2.0, hostile) as $t
                }
            });
            let inputs = Inputs { fixed, moving };
            let mut c_u: $t = -7.0;
            let mut c_out = COutput::<$t, $n, 0>::filled(-7.0);
            let (su, sc) = $c(&kappa, &inputs, &x, &yd, &mut c_u, &mut c_out);
            let built: Result<Vec<Bounds<$t>>, ParamError> =
                inputs.fixed.iter().map(|&[a, b]| Bounds::new(a, b)).collect();
            let (Ok(gains), Ok(steps)) = (Gains::new(kappa), built) else {
                assert_eq!((su, sc), (INVALID_PARAMETER, INVALID_PARAMETER), "{kappa:?}");
                stats[INVALID_PARAMETER as usize] += 1;
                continue;
            };
            let law = ($new)(gains, steps);
            let mut r = Reference::new(yd[0], std::array::from_fn(|i| yd[i + 1]));
            if let Some((ka, kb)) = &inputs.moving {
                let d = |v: &[$t]| -> [$t; $n] { std::array::from_fn(|i| v[i + 1]) };
                r = r.with_moving_bounds(MovingBounds::new(ka[0], d(ka), kb[0], d(kb)));
            }
            let c_status = |e: &ControlError| match e {
                ControlError::InvalidMovingBound { .. } => 9,
                e => status(e),
            };
            match law.u(&x, &r) {
                Ok(u) => {
                    assert_eq!(su, 0, "{}::u: C refuses x = {x:?}, r = {r:?}", stringify!($c));
                    assert!(close(f64::from(u), f64::from(c_u), $tol), "{u} vs C {c_u}");
                }
                Err(e) => {
                    assert_eq!(su, c_status(&e), "{}::u: {e:?} at x = {x:?}", stringify!($c));
                    assert_eq!(c_u, -7.0, "written on error");
                }
            }
            match law.control(&x, &r) {
                Ok(out) => {
                    assert_eq!(sc, 0, "{}: C refuses x = {x:?}, r = {r:?}", stringify!($c));
                    let pairs = [(out.u, c_out.u), (out.v, c_out.v), (out.v_dot, c_out.v_dot)]
                        .into_iter()
                        .chain(out.z.iter().copied().zip(c_out.z))
                        .chain(out.alpha.iter().copied().zip(c_out.alpha));
                    for (a, b) in pairs {
                        assert!(close(f64::from(a), f64::from(b), $tol), "{a} vs C {b} at x = {x:?}");
                    }
                    stats[0] += 1;
                }
                Err(e) => {
                    assert_eq!(sc, c_status(&e), "{}: {e:?} at x = {x:?}", stringify!($c));
                    stats[sc as usize] += 1;
                }
            }
        }
        println!("{}: {stats:?}", stringify!($c));
        // Admissible points, z1 outside its barrier, bad inputs and
        // parameters, and the later errors outside theirs / bad moving
        // bounds where there are some.
        let mut expected = vec![0, 1, 3, 6];
        // Fixed barriers beyond z1's.
        let later: usize = ($k as usize).saturating_sub(usize::from(!$moving));
        if later > 0 {
            expected.push(8);
        }
        if $moving {
            expected.push(9);
        }
        for status in expected {
            assert!(stats[status] > 100, "{}: status {status} only {} times", stringify!($c), stats[status]);
        }
    }};
}

/// A law of module `$m` from gains and its fixed bounds as a `Vec`.
macro_rules! build {
    ($m:ident :: $law:ident, none) => {
        |g, _b: Vec<_>| $m::$law::new(g)
    };
    ($m:ident :: $law:ident, one) => {
        |g, b: Vec<_>| $m::$law::new(g, b[0])
    };
    ($m:ident :: $law:ident, array) => {
        |g, b: Vec<_>| $m::$law::new(g, b.try_into().unwrap())
    };
}

#[test]
fn ex2_with_barriers_on_z2_and_z3_agrees() {
    let mut rng = Rng(0xB23);
    agree!(
        build!(ex2_barriers::Unified, array),
        c_ex2_barriers::unified,
        f64,
        3,
        3,
        false,
        &mut rng,
        TOL_F64
    );
    agree!(
        build!(ex2_barriers::Sblf, array),
        c_ex2_barriers::sblf,
        f64,
        3,
        3,
        false,
        &mut rng,
        TOL_F64
    );
    agree!(
        build!(ex2_barriers::Universal, array),
        c_ex2_barriers::universal,
        f64,
        3,
        3,
        false,
        &mut rng,
        TOL_F64
    );
}

#[test]
fn zoo_with_a_barrier_on_z2_agrees() {
    let mut rng = Rng(0xB2);
    agree!(
        build!(zoo_barrier::Unified, array),
        c_zoo_barrier::unified,
        f64,
        2,
        2,
        false,
        &mut rng,
        TOL_F64
    );
    agree!(
        build!(zoo_barrier::Sblf, array),
        c_zoo_barrier::sblf,
        f64,
        2,
        2,
        false,
        &mut rng,
        TOL_F64
    );
    agree!(
        build!(zoo_barrier::Universal, array),
        c_zoo_barrier::universal,
        f64,
        2,
        2,
        false,
        &mut rng,
        TOL_F64
    );
}

#[test]
fn ex1_f32_with_a_barrier_on_z2_agrees() {
    let mut rng = Rng(0xB32);
    agree!(
        build!(ex1_barrier_f32::Unified, array),
        c_ex1_barrier_f32::unified,
        f32,
        2,
        2,
        false,
        &mut rng,
        TOL_F32
    );
    agree!(
        build!(ex1_barrier_f32::Sblf, array),
        c_ex1_barrier_f32::sblf,
        f32,
        2,
        2,
        false,
        &mut rng,
        TOL_F32
    );
    agree!(
        build!(ex1_barrier_f32::Universal, array),
        c_ex1_barrier_f32::universal,
        f32,
        2,
        2,
        false,
        &mut rng,
        TOL_F32
    );
}

#[test]
fn moving_bounds_agree() {
    let mut rng = Rng(0x70B);
    agree!(
        build!(zoo_moving::Unified, none),
        c_zoo_moving::unified,
        f64,
        2,
        0,
        true,
        &mut rng,
        TOL_F64
    );
    agree!(
        build!(ex2_moving::Unified, one),
        c_ex2_moving::unified,
        f64,
        3,
        1,
        true,
        &mut rng,
        TOL_F64
    );
    agree!(
        build!(ex1_moving_f32::Unified, one),
        c_ex1_moving_f32::unified,
        f32,
        2,
        1,
        true,
        &mut rng,
        TOL_F32
    );
}
