//! The generated laws against CasADi's generated C for the same laws, side
//! by side in one run, over the same 4096 inputs (u only on both sides; our
//! `control` also returns v, v_dot, every α and z); and blf's exported C
//! (`blf export --lang c`) compiled with CasADi's flags, so that C meets C.
//! The adaptive laws of `blf_test_support::adaptive_family!` (two unknowns,
//! in fₙ at n = 2, 4, 6, 8 and in f1 at n = 4) meet CasADi's tuning-function
//! design of `gen.py` the same way (Rust only).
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
    use super::eval::{ex1, ex2, family4, family6, family8, rel};
    use blf_runtime::prelude::*;
    use criterion::Criterion;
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
        casadi_ex1_full, casadi_ex1_full_work;
        casadi_ex2_full, casadi_ex2_full_work;
        casadi_family4_full, casadi_family4_full_work;
        casadi_family6_full, casadi_family6_full_work;
        casadi_family8_full, casadi_family8_full_work;
        casadi_adaptive2, casadi_adaptive2_work;
        casadi_adaptive4, casadi_adaptive4_work;
        casadi_adaptive6, casadi_adaptive6_work;
        casadi_adaptive8, casadi_adaptive8_work;
        casadi_unmatched4, casadi_unmatched4_work;
        casadi_adaptive2_full, casadi_adaptive2_full_work;
        casadi_adaptive4_full, casadi_adaptive4_full_work;
        casadi_adaptive6_full, casadi_adaptive6_full_work;
        casadi_adaptive8_full, casadi_adaptive8_full_work;
        casadi_unmatched4_full, casadi_unmatched4_full_work;
    }

    use blf_test_support::COutput;

    type CU = unsafe extern "C" fn(*const f64, f64, f64, *const f64, *const f64, *mut f64) -> i32;
    type CControl<const N: usize> = unsafe extern "C" fn(
        *const f64,
        f64,
        f64,
        *const f64,
        *const f64,
        *mut COutput<f64, N>,
    ) -> i32;

    macro_rules! exported {
        ($($u:ident, $control:ident, $n:literal;)*) => {
            #[link(name = "blf_exported", kind = "static")]
            unsafe extern "C" { $( fn $u(kappa: *const f64, ka: f64, kb: f64, x: *const f64, yd: *const f64, u: *mut f64) -> i32; fn $control(kappa: *const f64, ka: f64, kb: f64, x: *const f64, yd: *const f64, out: *mut COutput<f64, $n>) -> i32; )* }
        };
    }
    exported! {
        ex1_unified_u, ex1_unified_control, 2;
        ex2_unified_u, ex2_unified_control, 3;
        family4_unified_u, family4_unified_control, 4;
        family6_unified_u, family6_unified_control, 6;
        family8_unified_u, family8_unified_control, 8;
    }

    /// blf's exported C of one law, with the output struct of `_control`
    /// allocated once, outside the timing (as `Casadi` keeps its arrays).
    #[derive(Clone)]
    struct Exported<const N: usize> {
        u: CU,
        control: CControl<N>,
        out: COutput<f64, N>,
    }

    impl<const N: usize> Exported<N> {
        fn new(u: CU, control: CControl<N>) -> Self {
            Exported {
                u,
                control,
                out: COutput::filled(0.0),
            }
        }

        /// `_u` at `x`, `yd` (y_d and its derivatives).
        fn call_u(&self, kappa: &[f64; N], b: &Bounds, x: &[f64; N], yd: &[f64]) -> f64 {
            let mut u = 0.0;
            // SAFETY: arrays of the lengths the header declares (yd: N + 1).
            unsafe {
                (self.u)(
                    kappa.as_ptr(),
                    b.ka(),
                    b.kb(),
                    x.as_ptr(),
                    yd.as_ptr(),
                    &mut u,
                )
            };
            u
        }

        /// `_control` at `x`, `yd`; returns its u.
        fn call_control(&mut self, kappa: &[f64; N], b: &Bounds, x: &[f64; N], yd: &[f64]) -> f64 {
            // SAFETY: as in `call_u`; `out` is a `NAME_output` of order N.
            unsafe {
                (self.control)(
                    kappa.as_ptr(),
                    b.ka(),
                    b.kb(),
                    x.as_ptr(),
                    yd.as_ptr(),
                    &mut self.out,
                )
            };
            self.out.u
        }
    }

    /// `NAME_params` of `adaptive_family!` (a and b, which the adaptive
    /// laws estimate instead of reading).
    #[repr(C)]
    pub struct CParams {
        a: f64,
        b: f64,
    }

    type CAdaptiveU = unsafe extern "C" fn(
        *const f64,
        f64,
        f64,
        *const CParams,
        *const f64,
        *const f64,
        *const f64,
        *const f64,
        *mut f64,
    ) -> i32;
    type CAdaptiveControl<const N: usize> = unsafe extern "C" fn(
        *const f64,
        f64,
        f64,
        *const CParams,
        *const f64,
        *const f64,
        *const f64,
        *const f64,
        *mut COutput<f64, N, 2>,
    ) -> i32;

    macro_rules! exported_adaptive {
        ($($u:ident, $control:ident, $n:literal;)*) => {
            #[link(name = "blf_exported", kind = "static")]
            unsafe extern "C" { $( fn $u(kappa: *const f64, ka: f64, kb: f64, params: *const CParams, gamma: *const f64, x: *const f64, theta_hat: *const f64, yd: *const f64, u: *mut f64) -> i32; fn $control(kappa: *const f64, ka: f64, kb: f64, params: *const CParams, gamma: *const f64, x: *const f64, theta_hat: *const f64, yd: *const f64, out: *mut COutput<f64, $n, 2>) -> i32; )* }
        };
    }
    exported_adaptive! {
        adaptive2_unified_u, adaptive2_unified_control, 2;
        adaptive4_unified_u, adaptive4_unified_control, 4;
        adaptive6_unified_u, adaptive6_unified_control, 6;
        adaptive8_unified_u, adaptive8_unified_control, 8;
        unmatched4_unified_u, unmatched4_unified_control, 4;
    }

    /// The exported C of one adaptive law at Γ = I, as [`Exported`] is of
    /// a fixed one; the parameters it is given are the unknowns, not read.
    #[derive(Clone)]
    struct ExportedAdaptive<const N: usize> {
        u: CAdaptiveU,
        control: CAdaptiveControl<N>,
        out: COutput<f64, N, 2>,
    }

    impl<const N: usize> ExportedAdaptive<N> {
        const PARAMS: CParams = CParams { a: 0.0, b: 0.0 };
        const GAMMA: [f64; 2] = [1.0, 1.0];

        fn new(u: CAdaptiveU, control: CAdaptiveControl<N>) -> Self {
            ExportedAdaptive {
                u,
                control,
                out: COutput::filled(0.0),
            }
        }

        /// `_u` at `x`, θ̂ and `yd`.
        fn call_u(
            &self,
            kappa: &[f64; N],
            b: &Bounds,
            x: &[f64; N],
            th: &[f64; 2],
            yd: &[f64],
        ) -> f64 {
            let mut u = 0.0;
            // SAFETY: arrays of the lengths the header declares (yd: N + 1).
            unsafe {
                (self.u)(
                    kappa.as_ptr(),
                    b.ka(),
                    b.kb(),
                    &Self::PARAMS,
                    Self::GAMMA.as_ptr(),
                    x.as_ptr(),
                    th.as_ptr(),
                    yd.as_ptr(),
                    &mut u,
                )
            };
            u
        }

        /// `_control` at `x`, θ̂ and `yd`; returns its output.
        fn call_control(
            &mut self,
            kappa: &[f64; N],
            b: &Bounds,
            x: &[f64; N],
            th: &[f64; 2],
            yd: &[f64],
        ) -> &COutput<f64, N, 2> {
            // SAFETY: as in `call_u`; `out` is a `NAME_output` of order N.
            unsafe {
                (self.control)(
                    kappa.as_ptr(),
                    b.ka(),
                    b.kb(),
                    &Self::PARAMS,
                    Self::GAMMA.as_ptr(),
                    x.as_ptr(),
                    th.as_ptr(),
                    yd.as_ptr(),
                    &mut self.out,
                )
            };
            &self.out
        }
    }

    /// A CasADi function with its output and work arrays (allocated once,
    /// outside the timing).
    #[derive(Clone)]
    struct Casadi {
        f: Eval,
        out: Vec<f64>,
        iw: Vec<i64>,
        w: Vec<f64>,
    }

    impl Casadi {
        /// `outputs`: 1 for `casadi_<plant>`, 2n + 3 for `casadi_<plant>_full`
        /// (2n + 5 for an adaptive law's, with θ̂′).
        fn new(f: Eval, work: Work, outputs: usize) -> Self {
            let (mut a, mut r, mut iw, mut w) = (0, 0, 0, 0);
            // SAFETY: the generated work-size query only writes the four sizes.
            unsafe { work(&mut a, &mut r, &mut iw, &mut w) };
            Casadi {
                f,
                out: vec![0.0; outputs],
                iw: vec![0; iw.max(1) as usize],
                w: vec![0.0; w.max(1) as usize],
            }
        }

        /// Evaluates at `input`; returns u (the first output).
        fn call(&mut self, input: &[f64]) -> f64 {
            let arg = [input.as_ptr()];
            let mut res = [self.out.as_mut_ptr()];
            // SAFETY: one input vector of the generated length, one output vector
            // of the length `new` was given, work arrays of the sizes the
            // function reported.
            unsafe {
                (self.f)(
                    arg.as_ptr(),
                    res.as_mut_ptr(),
                    self.iw.as_mut_ptr(),
                    self.w.as_mut_ptr(),
                    0,
                )
            };
            self.out[0]
        }
    }

    /// CasADi's input vector at `x`, `r`: [x, y_d and its derivatives,
    /// κ = 1…1, ka, kb, κ̃₁, `extra`].
    fn casadi_input<const N: usize>(
        x: &[f64; N],
        r: &Reference<N>,
        b: &Bounds,
        extra: &[f64],
    ) -> Vec<f64> {
        let mut v: Vec<f64> = x.to_vec();
        v.push(r.yd());
        v.extend_from_slice(r.derivatives());
        v.extend(std::iter::repeat_n(1.0, N));
        v.extend([b.ka(), b.kb(), b.kappa_tilde_paper()]);
        v.extend_from_slice(extra);
        v
    }

    /// y_d and its derivatives, as the exported C takes them.
    fn reference_values<const N: usize>(r: &Reference<N>) -> Vec<f64> {
        std::iter::once(r.yd())
            .chain(r.derivatives().iter().copied())
            .collect()
    }

    /// Widens `worst` (u, all outputs) by our `outputs` (u first) against
    /// CasADi's at `input`.
    fn compare(
        worst: &mut (f64, f64),
        (cas, full): (&mut Casadi, &mut Casadi),
        input: &[f64],
        outputs: impl IntoIterator<Item = f64>,
    ) {
        let mut outputs = outputs.into_iter().peekable();
        if let Some(&u) = outputs.peek() {
            worst.0 = worst.0.max(rel(u, cas.call(input)));
        }
        full.call(input);
        for (a, b) in outputs.zip(&full.out) {
            worst.1 = worst.1.max(rel(a, *b));
        }
    }

    /// A unified law (its `control`, and `u` as a closure) against CasADi's
    /// u and full functions and against its own exported C.
    fn pair<const N: usize>(
        c: &mut Criterion,
        name: &str,
        (law, u): (
            &impl Controller<N>,
            impl Fn(&[f64; N], &Reference<N>) -> Result<f64, ControlError>,
        ),
        (mut cas, mut full): (Casadi, Casadi),
        mut exported: Exported<N>,
        b: &Bounds,
        unchecked: Option<impl Fn(&[f64; N], &Reference<N>) -> f64>,
    ) {
        let data = super::eval::inputs::<N>(b);
        let kappa = [1.0; N];
        let yds: Vec<Vec<f64>> = data.iter().map(|(_, r)| reference_values(r)).collect();
        let flat: Vec<Vec<f64>> = data
            .iter()
            .map(|(x, r)| casadi_input(x, r, b, &[]))
            .collect();
        // Same law on both sides: u, and every output of `control`, agree.
        let mut worst = (0.0f64, 0.0f64);
        for ((x, r), input) in data.iter().zip(&flat) {
            if let Ok(out) = law.control(x, r) {
                let ours = std::iter::once(out.u)
                    .chain(out.z)
                    .chain(out.alpha)
                    .chain([out.v, out.v_dot]);
                compare(&mut worst, (&mut cas, &mut full), input, ours);
            }
        }
        let (worst_u, worst_full) = worst;
        let mut worst_c = 0.0f64;
        for ((x, r), yd) in data.iter().zip(&yds) {
            if let Ok(out) = law.control(x, r) {
                worst_c = worst_c.max(rel(out.u, exported.call_u(&kappa, b, x, yd)));
                worst_c = worst_c.max(rel(out.u, exported.call_control(&kappa, b, x, yd)));
            }
        }
        println!(
            "{name}: max relative difference blf vs CasADi: u {worst_u:.1e}, all outputs of control {worst_full:.1e}; blf's exported C vs blf: {worst_c:.1e}"
        );
        // The pairs C vs C time CasADi again, in the same rounds.
        let (mut cas2, mut full2) = (cas.clone(), full.clone());
        let mut exported_full = exported.clone();
        let mut casadi_again = || flat.iter().map(|i| cas2.call(black_box(i))).sum();
        let mut c_u = || {
            data.iter()
                .zip(&yds)
                .map(|((x, _), yd)| exported.call_u(&kappa, b, black_box(x), black_box(yd)))
                .sum()
        };
        let mut casadi_full_again = || flat.iter().map(|i| full2.call(black_box(i))).sum();
        let mut c_control = || {
            data.iter()
                .zip(&yds)
                .map(|((x, _), yd)| {
                    exported_full.call_control(&kappa, b, black_box(x), black_box(yd))
                })
                .sum()
        };
        let mut cas3 = cas.clone();
        let mut casadi_third = || flat.iter().map(|i| cas3.call(black_box(i))).sum();
        let mut arithmetic = || match &unchecked {
            Some(f) => data
                .iter()
                .map(|(x, r)| f(black_box(x), black_box(r)))
                .sum(),
            None => 0.0,
        };
        let mut more: Vec<(&str, &mut dyn FnMut() -> f64)> = vec![
            ("casadi_again", &mut casadi_again),
            ("blf_c_u", &mut c_u),
            ("casadi_full_again", &mut casadi_full_again),
            ("blf_c_control", &mut c_control),
        ];
        if let Some(f) = &unchecked {
            // The lower bound of what `u`'s checks cost: the same arithmetic.
            for (x, r) in &data {
                let checked = u(x, r).expect("admissible input");
                assert_eq!(
                    f(x, r).to_bits(),
                    checked.to_bits(),
                    "{name}: unchecked arithmetic is not u's"
                );
            }
            more.push(("casadi_third", &mut casadi_third));
            more.push(("u_arithmetic_unchecked", &mut arithmetic));
        }
        time_side_by_side(
            c,
            name,
            (&data, &flat),
            (&mut cas, &mut full),
            |x, r| u(x, r).unwrap_or(0.0),
            |x, r| law.control(x, r).map_or(0.0, |o| o.u),
            more,
        );
    }

    /// The arithmetic of example 2's generated `u` (`blf export --lang rust`
    /// of `blf_test_support::ex2!`) with κ = (1, 1, 1) and none of its
    /// checks, as [`ex1_unchecked`] is example 1's.
    fn ex2_unchecked(x: &[f64; 3], r: &Reference<3>, b: &Bounds) -> f64 {
        let powi = f64::powi;
        let [x1, x2, x3] = *x;
        let yd0 = r.yd();
        let [yd1, yd2, yd3] = *r.derivatives();
        let (kappa1, kappa2, kappa3, ka, kb) = (1.0, 1.0, 1.0, b.ka(), b.kb());
        let kappa_tilde = b.kappa_tilde_paper();
        let z1 = x1 - yd0;
        let t1 = powi(x1, 2);
        let t2 = 1.0 - x1;
        let t3 = t1 * t2;
        let t4 = t3 + x2;
        let t5 = ka + kb;
        let t6 = z1 + ka;
        let t7 = kb - z1;
        let t8 = t6 * t7;
        let inv_t8 = 1.0 / t8;
        let r1 = z1 * t5 * inv_t8;
        let t9 = kappa1 * kappa_tilde;
        let alpha1 = yd1 - t3 - r1 * t9;
        let z2 = x2 - alpha1;
        let t10 = t4 - yd1;
        let t11 = t7 * t10 - t6 * t10;
        let t12 = (t5 * t10 - r1 * t11) * inv_t8;
        let t13 = x1 * t4;
        let t14 = 2.0 * (t2 * t13) - t1 * t4;
        let alpha1_dot = yd2 - t14 - t9 * t12;
        let alpha2 = alpha1_dot - r1 - z2 * kappa2;
        let z3 = x3 - alpha2;
        let t15 = x3 + t14;
        let t16 = t15 - yd2;
        let t17 = powi(t10, 2);
        let t18 = t11 * t12;
        let t19 = t4 * t13;
        let alpha2_dot = yd3
            - (2.0 * (t2 * (powi(t4, 2) + x1 * t15) - t19) - (2.0 * t19 + t1 * t15))
            - t9 * ((t5 * t16 - (t18 + r1 * (t7 * t16 - t17 - (t17 + t6 * t16))) - t18) * inv_t8)
            - t12
            - kappa2 * (x3 - alpha1_dot);
        alpha2_dot - z2 - z3 * kappa3
    }

    /// The arithmetic of example 1's generated `u` (`tests/exported/ex1.rs`
    /// as it was before the law's constant part was computed once, so it
    /// also computes ka + kb and κ₁·κ̃₁) with κ = (1, 1) and none of its
    /// checks, in the same order, so bit for bit its u on admissible inputs
    /// (`pair` asserts it). Not a law anyone
    /// should run: it measures what the checks cost, which an unchecked
    /// variant of the product would save (issue 15 rules that out).
    fn ex1_unchecked(x: &[f64; 2], r: &Reference<2>, b: &Bounds) -> f64 {
        let [x1, x2] = *x;
        let yd0 = r.yd();
        let [yd1, yd2] = *r.derivatives();
        let (kappa1, kappa2, ka, kb) = (1.0, 1.0, b.ka(), b.kb());
        let kappa_tilde = b.kappa_tilde_paper();
        let z1 = x1 - yd0;
        let t1 = x1.powi(2);
        let t2 = 0.1 * t1;
        let g2 = 1.0 + t1;
        let t3 = t2 + x2;
        let t4 = ka + kb;
        let t5 = z1 + ka;
        let t6 = kb - z1;
        let t7 = t5 * t6;
        let inv_t7 = 1.0 / t7;
        let r1 = z1 * t4 * inv_t7;
        let t8 = kappa1 * kappa_tilde;
        let alpha1 = yd1 - t2 - r1 * t8;
        let z2 = x2 - alpha1;
        let t9 = t3 - yd1;
        let alpha1_dot =
            yd2 - 0.2 * (x1 * t3) - t8 * ((t4 * t9 - r1 * (t6 * t9 - t5 * t9)) * inv_t7);
        (alpha1_dot - (0.1 * (x1 * x2) - 0.2 * x1) - r1 - z2 * kappa2) / g2
    }

    /// One input of the laws: the state and the reference.
    type Input<const N: usize> = ([f64; N], Reference<N>);

    /// Times CasADi's u and full functions against our `u` and `control`
    /// (their u, 0 on error) over the inputs, then the `more` variants, in
    /// the same interleaved rounds.
    fn time_side_by_side<'a, const N: usize>(
        c: &mut Criterion,
        name: &str,
        (data, flat): (&[Input<N>], &[Vec<f64>]),
        (cas, full): (&mut Casadi, &mut Casadi),
        u: impl Fn(&[f64; N], &Reference<N>) -> f64,
        control: impl Fn(&[f64; N], &Reference<N>) -> f64,
        more: Vec<(&'a str, &'a mut dyn FnMut() -> f64)>,
    ) {
        let mut run_cas = || flat.iter().map(|i| cas.call(black_box(i))).sum();
        let mut run_u = || {
            data.iter()
                .map(|(x, r)| u(black_box(x), black_box(r)))
                .sum()
        };
        let mut run_full = || flat.iter().map(|i| full.call(black_box(i))).sum();
        let mut run_control = || {
            data.iter()
                .map(|(x, r)| control(black_box(x), black_box(r)))
                .sum()
        };
        let mut variants: Vec<(&str, &mut dyn FnMut() -> f64)> = vec![
            ("casadi", &mut run_cas),
            ("blf_u", &mut run_u),
            ("casadi_full", &mut run_full),
            ("blf_control", &mut run_control),
        ];
        for (name, run) in more {
            variants.push((name, &mut *run));
        }
        super::eval::side_by_side(
            c,
            &format!("casadi_vs_blf/{name}"),
            data.len(),
            &mut variants,
        );
    }

    blf_test_support::adaptive_family!(pub mod adaptive2: f64, order = 2, adapt(a, b));
    blf_test_support::adaptive_family!(pub mod adaptive4: f64, order = 4, adapt(a, b));
    blf_test_support::adaptive_family!(pub mod adaptive6: f64, order = 6, adapt(a, b));
    blf_test_support::adaptive_family!(pub mod adaptive8: f64, order = 8, adapt(a, b));
    blf_test_support::adaptive_family!(pub mod unmatched4: f64, order = 4, unknowns in f1, adapt(a, b));

    /// The adaptive law `law` (its `control`, and `u` as a closure) against
    /// CasADi's u and full functions, as [`pair`] does for the fixed laws,
    /// at θ̂ = `theta_hat` with Γ = I.
    fn adaptive_pair<const N: usize>(
        c: &mut Criterion,
        name: &str,
        (law, u): (
            &impl AdaptiveController<N, 2>,
            impl Fn(&[f64; N], &[f64; 2], &Reference<N>) -> Result<f64, ControlError>,
        ),
        (mut cas, mut full): (Casadi, Casadi),
        mut exported: ExportedAdaptive<N>,
        b: &Bounds,
    ) {
        let data = super::eval::inputs::<N>(b);
        let theta_hat = [0.3, -0.2];
        let kappa = [1.0; N];
        let flat: Vec<Vec<f64>> = data
            .iter()
            .map(|(x, r)| casadi_input(x, r, b, &[theta_hat[0], theta_hat[1], 1.0, 1.0]))
            .collect();
        let mut worst = (0.0f64, 0.0f64);
        for ((x, r), input) in data.iter().zip(&flat) {
            if let Ok(out) = law.control(x, &theta_hat, r) {
                let ours = std::iter::once(out.u)
                    .chain(out.z)
                    .chain(out.alpha)
                    .chain([out.v, out.v_dot])
                    .chain(out.theta_hat_dot);
                compare(&mut worst, (&mut cas, &mut full), input, ours);
            }
        }
        let (worst_u, worst_full) = worst;
        let yds: Vec<Vec<f64>> = data.iter().map(|(_, r)| reference_values(r)).collect();
        // The exported C against the Rust law, every output.
        let mut worst_c = 0.0f64;
        for ((x, r), yd) in data.iter().zip(&yds) {
            if let Ok(out) = law.control(x, &theta_hat, r) {
                worst_c = worst_c.max(rel(out.u, exported.call_u(&kappa, b, x, &theta_hat, yd)));
                let c_out = exported.call_control(&kappa, b, x, &theta_hat, yd);
                let ours = std::iter::once(out.u)
                    .chain(out.z)
                    .chain(out.alpha)
                    .chain([out.v, out.v_dot])
                    .chain(out.theta_hat_dot);
                let theirs = std::iter::once(c_out.u)
                    .chain(c_out.z)
                    .chain(c_out.alpha)
                    .chain([c_out.v, c_out.v_dot])
                    .chain(c_out.theta_hat_dot);
                for (a, c) in ours.zip(theirs) {
                    worst_c = worst_c.max(rel(a, c));
                }
            }
        }
        println!(
            "{name}: max relative difference blf vs CasADi: u {worst_u:.1e}, all outputs of control {worst_full:.1e}; blf's exported C vs blf: {worst_c:.1e}"
        );
        let (mut cas2, mut full2) = (cas.clone(), full.clone());
        let mut exported_full = exported.clone();
        let mut casadi_again = || flat.iter().map(|i| cas2.call(black_box(i))).sum();
        let mut c_u = || {
            data.iter()
                .zip(&yds)
                .map(|((x, _), yd)| {
                    exported.call_u(
                        &kappa,
                        b,
                        black_box(x),
                        black_box(&theta_hat),
                        black_box(yd),
                    )
                })
                .sum()
        };
        let mut casadi_full_again = || flat.iter().map(|i| full2.call(black_box(i))).sum();
        let mut c_control = || {
            data.iter()
                .zip(&yds)
                .map(|((x, _), yd)| {
                    exported_full
                        .call_control(
                            &kappa,
                            b,
                            black_box(x),
                            black_box(&theta_hat),
                            black_box(yd),
                        )
                        .u
                })
                .sum()
        };
        time_side_by_side(
            c,
            name,
            (&data, &flat),
            (&mut cas, &mut full),
            |x, r| u(x, &theta_hat, r).unwrap_or(0.0),
            |x, r| law.control(x, &theta_hat, r).map_or(0.0, |o| o.u),
            vec![
                ("casadi_again", &mut casadi_again),
                ("blf_c_u", &mut c_u),
                ("casadi_full_again", &mut casadi_full_again),
                ("blf_c_control", &mut c_control),
            ],
        );
    }

    /// The adaptive law of module `$m` (order `$n`) against CasADi's.
    macro_rules! adaptive {
        ($c:expr, $m:ident, $n:literal, $u:ident, $u_work:ident, $full:ident, $full_work:ident, $c_u:ident, $c_control:ident) => {{
            let b = Bounds::new(0.46, 0.06).unwrap();
            let law = $m::Unified::new(
                gains::<$n>(),
                b,
                $m::Params { a: 0.0, b: 0.0 },
                Adaptation::new([1.0, 1.0]).unwrap(),
            );
            let cas = (
                Casadi::new($u, $u_work, 1),
                Casadi::new($full, $full_work, 2 * $n + 5),
            );
            let u = |x: &[f64; $n], th: &[f64; 2], r: &Reference<$n>| law.u(x, th, r);
            let exported = ExportedAdaptive::new($c_u, $c_control);
            adaptive_pair($c, stringify!($m), (&law, u), cas, exported, &b);
        }};
    }

    /// u and the full output set of one plant's CasADi functions.
    macro_rules! casadi {
        ($n:literal, $u:ident, $u_work:ident, $full:ident, $full_work:ident) => {
            (
                Casadi::new($u, $u_work, 1),
                Casadi::new($full, $full_work, 2 * $n + 3),
            )
        };
    }

    fn gains<const N: usize>() -> Gains<N> {
        Gains::uniform(1.0).unwrap()
    }

    pub fn run() {
        let mut c = Criterion::default().configure_from_args();
        let b1 = Bounds::new(0.46, 0.06).unwrap();
        let b2 = Bounds::new(0.21, 0.61).unwrap();
        let law = ex1::Unified::new(gains(), b1);
        pair(
            &mut c,
            "ex1",
            (&law, |x, r| law.u(x, r)),
            casadi!(
                2,
                casadi_ex1,
                casadi_ex1_work,
                casadi_ex1_full,
                casadi_ex1_full_work
            ),
            Exported::new(ex1_unified_u, ex1_unified_control),
            &b1,
            Some(|x: &[f64; 2], r: &Reference<2>| ex1_unchecked(x, r, &b1)),
        );
        let law = ex2::Unified::new(gains(), b2);
        pair(
            &mut c,
            "ex2",
            (&law, |x, r| law.u(x, r)),
            casadi!(
                3,
                casadi_ex2,
                casadi_ex2_work,
                casadi_ex2_full,
                casadi_ex2_full_work
            ),
            Exported::new(ex2_unified_u, ex2_unified_control),
            &b2,
            Some(|x: &[f64; 3], r: &Reference<3>| ex2_unchecked(x, r, &b2)),
        );
        let law = family4::Unified::new(gains(), b1);
        pair(
            &mut c,
            "family4",
            (&law, |x, r| law.u(x, r)),
            casadi!(
                4,
                casadi_family4,
                casadi_family4_work,
                casadi_family4_full,
                casadi_family4_full_work
            ),
            Exported::new(family4_unified_u, family4_unified_control),
            &b1,
            None::<fn(&_, &_) -> f64>,
        );
        let law = family6::Unified::new(gains(), b1);
        pair(
            &mut c,
            "family6",
            (&law, |x, r| law.u(x, r)),
            casadi!(
                6,
                casadi_family6,
                casadi_family6_work,
                casadi_family6_full,
                casadi_family6_full_work
            ),
            Exported::new(family6_unified_u, family6_unified_control),
            &b1,
            None::<fn(&_, &_) -> f64>,
        );
        let law = family8::Unified::new(gains(), b1);
        pair(
            &mut c,
            "family8",
            (&law, |x, r| law.u(x, r)),
            casadi!(
                8,
                casadi_family8,
                casadi_family8_work,
                casadi_family8_full,
                casadi_family8_full_work
            ),
            Exported::new(family8_unified_u, family8_unified_control),
            &b1,
            None::<fn(&_, &_) -> f64>,
        );
        adaptive!(
            &mut c,
            adaptive2,
            2,
            casadi_adaptive2,
            casadi_adaptive2_work,
            casadi_adaptive2_full,
            casadi_adaptive2_full_work,
            adaptive2_unified_u,
            adaptive2_unified_control
        );
        adaptive!(
            &mut c,
            adaptive4,
            4,
            casadi_adaptive4,
            casadi_adaptive4_work,
            casadi_adaptive4_full,
            casadi_adaptive4_full_work,
            adaptive4_unified_u,
            adaptive4_unified_control
        );
        adaptive!(
            &mut c,
            adaptive6,
            6,
            casadi_adaptive6,
            casadi_adaptive6_work,
            casadi_adaptive6_full,
            casadi_adaptive6_full_work,
            adaptive6_unified_u,
            adaptive6_unified_control
        );
        adaptive!(
            &mut c,
            adaptive8,
            8,
            casadi_adaptive8,
            casadi_adaptive8_work,
            casadi_adaptive8_full,
            casadi_adaptive8_full_work,
            adaptive8_unified_u,
            adaptive8_unified_control
        );
        adaptive!(
            &mut c,
            unmatched4,
            4,
            casadi_unmatched4,
            casadi_unmatched4_work,
            casadi_unmatched4_full,
            casadi_unmatched4_full_work,
            unmatched4_unified_u,
            unmatched4_unified_control
        );
        c.final_summary();
    }
}
