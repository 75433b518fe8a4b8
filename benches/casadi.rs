//! The generated laws against CasADi's generated C for the same laws, side
//! by side in one run, over the same 4096 inputs (u only on both sides; our
//! `control` also returns v, v_dot, every α and z).
//!
//! ```sh
//! pip install casadi && python3 benches/casadi/gen.py
//! cargo bench --bench casadi
//! ```
//!
//! Without the generated C files this bench prints why and does nothing.

#![allow(clippy::too_many_arguments, unused_variables, dead_code)]

#[path = "eval.rs"]
#[allow(unused)]
mod eval;

#[cfg(not(blf_casadi))]
fn main() {
    println!(
        "casadi bench skipped: no CasADi C files in benches/casadi/generated; run `pip install casadi && python3 benches/casadi/gen.py` first"
    );
}

#[cfg(blf_casadi)]
fn main() {
    side_by_side::run();
}

#[cfg(blf_casadi)]
mod side_by_side {
    use super::eval::{ex1, ex2, family4, family6, family8};
    use blf_runtime::prelude::*;
    use criterion::{Criterion, Throughput};
    use std::hint::black_box;

    type Work = unsafe extern "C" fn(*mut i64, *mut i64, *mut i64, *mut i64) -> i32;
    type Eval =
        unsafe extern "C" fn(*const *const f64, *mut *mut f64, *mut i64, *mut f64, i32) -> i32;

    macro_rules! externs {
        ($($f:ident, $w:ident;)*) => {
            #[link(name = "casadi_laws", kind = "static")]
            unsafe extern "C" { $( fn $f(arg: *const *const f64, res: *mut *mut f64, iw: *mut i64, w: *mut f64, mem: i32) -> i32; fn $w(a: *mut i64, r: *mut i64, iw: *mut i64, w: *mut i64) -> i32; )* }
        };
    }
    externs! {
        casadi_ex1, casadi_ex1_work;
        casadi_ex2, casadi_ex2_work;
        casadi_family4, casadi_family4_work;
        casadi_family6, casadi_family6_work;
        casadi_family8, casadi_family8_work;
    }

    /// A CasADi function with its work arrays (allocated once, outside the timing).
    struct Casadi {
        f: Eval,
        iw: Vec<i64>,
        w: Vec<f64>,
    }

    impl Casadi {
        fn new(f: Eval, work: Work) -> Self {
            let (mut a, mut r, mut iw, mut w) = (0, 0, 0, 0);
            // SAFETY: the generated work-size query only writes the four sizes.
            unsafe { work(&mut a, &mut r, &mut iw, &mut w) };
            Casadi {
                f,
                iw: vec![0; iw.max(1) as usize],
                w: vec![0.0; w.max(1) as usize],
            }
        }

        fn call(&mut self, input: &[f64]) -> f64 {
            let mut u = 0.0;
            let arg = [input.as_ptr()];
            let mut res = [&mut u as *mut f64];
            // SAFETY: one input vector of the generated length, one scalar output,
            // work arrays of the sizes the function reported.
            unsafe {
                (self.f)(
                    arg.as_ptr(),
                    res.as_mut_ptr(),
                    self.iw.as_mut_ptr(),
                    self.w.as_mut_ptr(),
                    0,
                )
            };
            u
        }
    }

    /// A law with both entry points, `control` and the `u` fast path.
    pub trait Both<const N: usize>: Controller<N> {
        fn u_only(&self, x: &[f64; N], r: &Reference<N>) -> Result<f64, ControlError>;
    }

    macro_rules! both {
        ($($m:ident: $n:literal),*) => {$(
            impl Both<$n> for $m::Unified {
                fn u_only(&self, x: &[f64; $n], r: &Reference<$n>) -> Result<f64, ControlError> {
                    self.u(x, r)
                }
            }
        )*};
    }
    both!(ex1: 2, ex2: 3, family4: 4, family6: 6, family8: 8);

    fn pair<const N: usize>(
        c: &mut Criterion,
        name: &str,
        law: &impl Both<N>,
        mut cas: Casadi,
        b: &Bounds,
    ) {
        let data = super::eval::inputs::<N>(b);
        let kt = b.kappa_tilde_paper();
        let flat: Vec<Vec<f64>> = data
            .iter()
            .map(|(x, r)| {
                let mut v: Vec<f64> = x.to_vec();
                v.push(r.yd());
                v.extend_from_slice(r.derivatives());
                v.extend(std::iter::repeat_n(1.0, N));
                v.extend([b.ka(), b.kb(), kt]);
                v
            })
            .collect();
        // Same law on both sides: u agrees.
        let mut worst = 0.0f64;
        for ((x, r), input) in data.iter().zip(&flat) {
            if let Ok(out) = law.control(x, r) {
                let uc = cas.call(input);
                worst = worst.max((out.u - uc).abs() / out.u.abs().max(1.0));
            }
        }
        println!("{name}: max relative difference of u, blf vs CasADi: {worst:.1e}");
        let mut group = c.benchmark_group(format!("casadi_vs_blf/{name}"));
        group.throughput(Throughput::Elements(data.len() as u64));
        group.bench_function("blf", |bench| {
            bench.iter(|| {
                data.iter()
                    .map(|(x, r)| law.control(black_box(x), black_box(r)).map_or(0.0, |o| o.u))
                    .sum::<f64>()
            })
        });
        group.bench_function("blf_u", |bench| {
            bench.iter(|| {
                data.iter()
                    .map(|(x, r)| law.u_only(black_box(x), black_box(r)).unwrap_or(0.0))
                    .sum::<f64>()
            })
        });
        group.bench_function("casadi", |bench| {
            bench.iter(|| flat.iter().map(|i| cas.call(black_box(i))).sum::<f64>())
        });
        group.finish();
    }

    pub fn run() {
        let mut c = Criterion::default().configure_from_args();
        let b1 = Bounds::new(0.46, 0.06).unwrap();
        let b2 = Bounds::new(0.21, 0.61).unwrap();
        pair(
            &mut c,
            "ex1",
            &ex1::Unified::new(Gains::uniform(1.0).unwrap(), b1),
            Casadi::new(casadi_ex1, casadi_ex1_work),
            &b1,
        );
        pair(
            &mut c,
            "ex2",
            &ex2::Unified::new(Gains::uniform(1.0).unwrap(), b2),
            Casadi::new(casadi_ex2, casadi_ex2_work),
            &b2,
        );
        pair(
            &mut c,
            "family4",
            &family4::Unified::new(Gains::uniform(1.0).unwrap(), b1),
            Casadi::new(casadi_family4, casadi_family4_work),
            &b1,
        );
        pair(
            &mut c,
            "family6",
            &family6::Unified::new(Gains::uniform(1.0).unwrap(), b1),
            Casadi::new(casadi_family6, casadi_family6_work),
            &b1,
        );
        pair(
            &mut c,
            "family8",
            &family8::Unified::new(Gains::uniform(1.0).unwrap(), b1),
            Casadi::new(casadi_family8, casadi_family8_work),
            &b1,
        );
        c.final_summary();
    }
}
