//! The exported C of laws with `barrier(...)` (src/plants.rs: example 2
//! with barriers on z2 and z3, the zoo and example 1 in f32 with one on z2)
//! against the macro's laws at 10⁴ random points a law, a third of them
//! hostile: the same status for every point (z_i outside its barrier is
//! `OUTSIDE_STEP_BARRIER`, 8), and every output bit for bit on x86-64
//! (1e-13 / 1e-6 relative elsewhere, as in agree.rs).

#![allow(unsafe_code)]

extern crate blf_c_export_tests;

use blf_runtime::prelude::*;
use blf_test_support::{COutput, Rng};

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

/// `NAME_LAW_u` and `NAME_LAW_control` of a module with K barrier steps.
macro_rules! c_laws {
    ($c:ident = $name:literal: $t:ty, $n:literal, $k:literal) => {
        mod $c {
            use super::*;
            c_laws!(@law $name, $t, $n, $k, unified_u, unified_control);
            c_laws!(@law $name, $t, $n, $k, sblf_u, sblf_control);
            c_laws!(@law $name, $t, $n, $k, universal_u, universal_control);
        }
    };
    (@law $name:literal, $t:ty, $n:literal, $k:literal, $u:ident, $control:ident) => {
        unsafe extern "C" {
            #[link_name = concat!($name, "_", stringify!($u))]
            pub fn $u(
                kappa: *const $t, bounds: *const [$t; 2], x: *const $t, yd: *const $t, u: *mut $t,
            ) -> i32;
            #[link_name = concat!($name, "_", stringify!($control))]
            pub fn $control(
                kappa: *const $t, bounds: *const [$t; 2], x: *const $t, yd: *const $t,
                out: *mut COutput<$t, $n, 0>,
            ) -> i32;
        }
    };
}

c_laws!(c_ex2_barriers = "ex2_barriers": f64, 3, 3);
c_laws!(c_zoo_barrier = "zoo_barrier": f64, 2, 2);
c_laws!(c_ex1_barrier_f32 = "ex1_barrier_f32": f32, 2, 2);

mod support;
use support::{INVALID_PARAMETER, TOL_F32, TOL_F64, close, pick, status};

/// One law against its C at 10⁴ points; the count of each status.
macro_rules! agree {
    ($law:path, $c_u:path, $c_control:path, $t:ty, $n:literal, $k:literal, $rng:expr, $tol:expr) => {{
        let rng: &mut Rng = $rng;
        let mut stats = [0usize; 9];
        for i in 0..10_000 {
            let hostile = i % 3 == 0;
            let kappa: [$t; $n] = std::array::from_fn(|_| pick(rng, 0.5, 5.0, hostile) as $t);
            // Bounds of the later steps wide enough that a random state is
            // inside them as often as not.
            let bounds: [[$t; 2]; $k] = std::array::from_fn(|j| {
                let (lo, hi) = if j == 0 { (0.05, 1.0) } else { (0.5, 40.0) };
                [
                    pick(rng, lo, hi, hostile) as $t,
                    pick(rng, lo, hi, hostile) as $t,
                ]
            });
            let yd: [$t; $n + 1] = std::array::from_fn(|_| pick(rng, -1.0, 1.0, hostile) as $t);
            let z1 = rng.uniform(-1.1, 1.1) * f64::from(bounds[0][rng.next_u64() as usize % 2]);
            let x: [$t; $n] = std::array::from_fn(|i| {
                if i == 0 {
                    pick(rng, f64::from(yd[0]) + z1, f64::from(yd[0]) + z1, hostile) as $t
                } else {
                    pick(rng, -2.0, 2.0, hostile) as $t
                }
            });
            let mut c_u: $t = -7.0;
            let mut c_out = COutput::<$t, $n, 0>::filled(-7.0);
            // SAFETY: arrays of the sizes the header declares.
            let (su, sc) = unsafe {
                (
                    $c_u(
                        kappa.as_ptr(),
                        bounds.as_ptr(),
                        x.as_ptr(),
                        yd.as_ptr(),
                        &mut c_u,
                    ),
                    $c_control(
                        kappa.as_ptr(),
                        bounds.as_ptr(),
                        x.as_ptr(),
                        yd.as_ptr(),
                        &mut c_out,
                    ),
                )
            };
            let built: Result<[Bounds<$t>; $k], ParamError> = bounds
                .iter()
                .map(|&[a, b]| Bounds::new(a, b))
                .collect::<Result<Vec<_>, _>>()
                .map(|v| v.try_into().unwrap());
            let (Ok(gains), Ok(steps)) = (Gains::new(kappa), built) else {
                assert_eq!(
                    (su, sc),
                    (INVALID_PARAMETER, INVALID_PARAMETER),
                    "{kappa:?} {bounds:?}"
                );
                stats[INVALID_PARAMETER as usize] += 1;
                continue;
            };
            let law = <$law>::new(gains, steps);
            let r = Reference::new(yd[0], std::array::from_fn(|i| yd[i + 1]));
            match law.u(&x, &r) {
                Ok(u) => {
                    assert_eq!(
                        su,
                        0,
                        "{}::u: C refuses x = {x:?}, r = {r:?}",
                        stringify!($law)
                    );
                    assert!(close(f64::from(u), f64::from(c_u), $tol), "{u} vs C {c_u}");
                }
                Err(e) => {
                    assert_eq!(
                        su,
                        status(&e),
                        "{}::u: {e:?} at x = {x:?}",
                        stringify!($law)
                    );
                    assert_eq!(c_u, -7.0, "written on error");
                }
            }
            match law.control(&x, &r) {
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
                        .chain(out.alpha.iter().copied().zip(c_out.alpha));
                    for (a, b) in pairs {
                        assert!(
                            close(f64::from(a), f64::from(b), $tol),
                            "{a} vs C {b} at x = {x:?}"
                        );
                    }
                    stats[0] += 1;
                }
                Err(e) => {
                    assert_eq!(sc, status(&e), "{}: {e:?} at x = {x:?}", stringify!($law));
                    stats[sc as usize] += 1;
                }
            }
        }
        println!("{}: {stats:?}", stringify!($law));
        // Admissible points, z1 and the later errors outside their barriers,
        // bad inputs and parameters: every outcome of these checks.
        for status in [0, 1, 3, 6, 8] {
            assert!(
                stats[status] > 100,
                "{}: status {status} only {} times",
                stringify!($law),
                stats[status]
            );
        }
    }};
}

#[test]
fn ex2_with_barriers_on_z2_and_z3_agrees() {
    let mut rng = Rng(0xB23);
    agree!(
        ex2_barriers::Unified,
        c_ex2_barriers::unified_u,
        c_ex2_barriers::unified_control,
        f64,
        3,
        3,
        &mut rng,
        TOL_F64
    );
    agree!(
        ex2_barriers::Sblf,
        c_ex2_barriers::sblf_u,
        c_ex2_barriers::sblf_control,
        f64,
        3,
        3,
        &mut rng,
        TOL_F64
    );
    agree!(
        ex2_barriers::Universal,
        c_ex2_barriers::universal_u,
        c_ex2_barriers::universal_control,
        f64,
        3,
        3,
        &mut rng,
        TOL_F64
    );
}

#[test]
fn zoo_with_a_barrier_on_z2_agrees() {
    let mut rng = Rng(0xB2);
    agree!(
        zoo_barrier::Unified,
        c_zoo_barrier::unified_u,
        c_zoo_barrier::unified_control,
        f64,
        2,
        2,
        &mut rng,
        TOL_F64
    );
    agree!(
        zoo_barrier::Sblf,
        c_zoo_barrier::sblf_u,
        c_zoo_barrier::sblf_control,
        f64,
        2,
        2,
        &mut rng,
        TOL_F64
    );
    agree!(
        zoo_barrier::Universal,
        c_zoo_barrier::universal_u,
        c_zoo_barrier::universal_control,
        f64,
        2,
        2,
        &mut rng,
        TOL_F64
    );
}

#[test]
fn ex1_f32_with_a_barrier_on_z2_agrees() {
    let mut rng = Rng(0xB32);
    agree!(
        ex1_barrier_f32::Unified,
        c_ex1_barrier_f32::unified_u,
        c_ex1_barrier_f32::unified_control,
        f32,
        2,
        2,
        &mut rng,
        TOL_F32
    );
    agree!(
        ex1_barrier_f32::Sblf,
        c_ex1_barrier_f32::sblf_u,
        c_ex1_barrier_f32::sblf_control,
        f32,
        2,
        2,
        &mut rng,
        TOL_F32
    );
    agree!(
        ex1_barrier_f32::Universal,
        c_ex1_barrier_f32::universal_u,
        c_ex1_barrier_f32::universal_control,
        f32,
        2,
        2,
        &mut rng,
        TOL_F32
    );
}
