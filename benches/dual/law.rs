//! The unified-ABLF law with no code generation at all: each α̇ᵢ₋₁ is the
//! derivative of αᵢ₋₁ along the closed loop, taken at run time with
//! forward-mode dual numbers (num-dual), one nesting level per
//! backstepping step. A baseline for the generated laws: `benches/dual.rs`
//! times it, `tests/dual.rs` checks it against them.
//!
//! Step i evaluates step i − 1 on `Dual<D>` with every input seeded by its
//! time derivative (ẋⱼ = fⱼ + gⱼ xⱼ₊₁, ẏd⁽ᵐ⁾ = yd⁽ᵐ⁺¹⁾), so the dual part
//! of αᵢ₋₁ is α̇ᵢ₋₁. The work grows about 3× per order (a dual product is
//! three products of the level below).

use num_dual::{Dual, DualNum};
use std::marker::PhantomData;

/// The number types the law runs on: f64 and nested duals of f64.
pub trait Num: DualNum<Primitive = f64> + Copy {}
impl<D: DualNum<Primitive = f64> + Copy> Num for D {}

/// A strict-feedback plant written once for any number type
/// (`i` is 0-based: `f(0, x)` is f₁).
pub trait Plant<const N: usize> {
    fn f<D: Num>(i: usize, x: &[D; N]) -> D;
    fn g<D: Num>(i: usize, x: &[D; N]) -> D;
}

/// Gains and bounds of the unified law.
#[derive(Clone, Copy, Debug)]
pub struct Params<const N: usize> {
    pub kappa: [f64; N],
    pub ka: f64,
    pub kb: f64,
    pub kappa_tilde: f64,
}

impl<const N: usize> Params<N> {
    /// Gains `kappa`, the bounds of `b` and the paper's κ̃₁, as the generated
    /// `Unified::new` takes them.
    pub fn paper(kappa: [f64; N], b: &blf_runtime::Bounds) -> Self {
        Params {
            kappa,
            ka: b.ka(),
            kb: b.kb(),
            kappa_tilde: b.kappa_tilde_paper(),
        }
    }
}

/// The inputs of step i: state, yd and yd⁽¹⁾..yd⁽ᴺ⁾.
#[derive(Clone, Copy)]
pub struct Point<D, const N: usize> {
    pub x: [D; N],
    pub yd0: D,
    pub yd: [D; N],
}

impl<D: Num, const N: usize> Point<D, N> {
    /// The same point on `Dual<D>`, every input seeded with its time
    /// derivative along the plant (x_(n+1) never enters α₁..αₙ₋₁).
    fn seeded<P: Plant<N>>(&self) -> Point<Dual<D>, N> {
        let x = &self.x;
        Point {
            x: std::array::from_fn(|j| {
                let x_dot = if j + 1 < N {
                    P::f(j, x) + P::g(j, x) * x[j + 1]
                } else {
                    D::zero()
                };
                Dual::new(x[j], x_dot)
            }),
            yd0: Dual::new(self.yd0, self.yd[0]),
            yd: std::array::from_fn(|m| {
                Dual::new(
                    self.yd[m],
                    if m + 1 < N { self.yd[m + 1] } else { D::zero() },
                )
            }),
        }
    }
}

/// Backstepping step `I`: [`First`] is step 1, each [`Next`] one more.
pub trait Step {
    const I: usize;
    /// (αᵢ, wᵢ), where wᵢ is the cross term step i + 1 subtracts:
    /// w₁ = g₁·r(z₁), wᵢ = gᵢ·zᵢ.
    fn eval<P: Plant<N>, const N: usize, D: Num>(p: &Point<D, N>, k: &Params<N>) -> (D, D);
}

/// Step 1: α₁ = (−f₁ − κ₁κ̃₁·r(z₁) + ẏd)/g₁, r(z) = (ka+kb)z/((ka+z)(kb−z)).
pub struct First;

impl Step for First {
    const I: usize = 1;
    fn eval<P: Plant<N>, const N: usize, D: Num>(p: &Point<D, N>, k: &Params<N>) -> (D, D) {
        let z1 = p.x[0] - p.yd0;
        let r = z1 * (k.ka + k.kb) / ((z1 + k.ka) * (-z1 + k.kb));
        let g1 = P::g(0, &p.x);
        let alpha1 = (-P::f(0, &p.x) - r * (k.kappa[0] * k.kappa_tilde) + p.yd[0]) / g1;
        (alpha1, g1 * r)
    }
}

/// Step i + 1 after step `S` = i: αᵢ₊₁ = (−fᵢ₊₁ − wᵢ − κᵢ₊₁zᵢ₊₁ + α̇ᵢ)/gᵢ₊₁.
pub struct Next<S>(PhantomData<S>);

impl<S: Step> Step for Next<S> {
    const I: usize = S::I + 1;
    fn eval<P: Plant<N>, const N: usize, D: Num>(p: &Point<D, N>, k: &Params<N>) -> (D, D) {
        let i = Self::I - 1;
        let (alpha_prev, w_prev) = S::eval::<P, N, Dual<D>>(&p.seeded::<P>(), k);
        let z = p.x[i] - alpha_prev.re;
        let g = P::g(i, &p.x);
        let alpha = (-P::f(i, &p.x) - w_prev.re - z * k.kappa[i] + alpha_prev.eps) / g;
        (alpha, g * z)
    }
}

pub type Steps2 = Next<First>;
pub type Steps3 = Next<Steps2>;
pub type Steps4 = Next<Steps3>;
pub type Steps6 = Next<Next<Steps4>>;
pub type Steps8 = Next<Next<Steps6>>;

/// u = αₙ of the unified law for plant `P`, with `S` the step type of order N.
pub fn u<P: Plant<N>, S: Step, const N: usize>(
    x: [f64; N],
    yd0: f64,
    yd: [f64; N],
    k: &Params<N>,
) -> f64 {
    assert_eq!(S::I, N, "the step type must have N steps");
    S::eval::<P, N, f64>(&Point { x, yd0, yd }, k).0
}

/// The paper's example 1.
pub struct Ex1;

impl Plant<2> for Ex1 {
    fn f<D: Num>(i: usize, x: &[D; 2]) -> D {
        match i {
            0 => x[0] * x[0] * 0.1,
            _ => x[0] * x[1] * 0.1 - x[0] * 0.2,
        }
    }
    fn g<D: Num>(i: usize, x: &[D; 2]) -> D {
        match i {
            0 => D::one(),
            _ => x[0].powi(2) + 1.0,
        }
    }
}

/// The paper's example 2.
pub struct Ex2;

impl Plant<3> for Ex2 {
    fn f<D: Num>(i: usize, x: &[D; 3]) -> D {
        match i {
            0 => x[0] * x[0] * (-x[0] + 1.0),
            _ => D::zero(),
        }
    }
    fn g<D: Num>(_: usize, _: &[D; 3]) -> D {
        D::one()
    }
}

/// The benchmark family: f₁ = 0.1x₁², fᵢ = 0.1xᵢx₁ + sin xᵢ₋₁, gᵢ = 1 + x₁²/(i+1).
pub struct Family;

impl<const N: usize> Plant<N> for Family {
    fn f<D: Num>(i: usize, x: &[D; N]) -> D {
        if i == 0 {
            x[0] * x[0] * 0.1
        } else {
            x[i] * 0.1 * x[0] + x[i - 1].sin()
        }
    }
    fn g<D: Num>(i: usize, x: &[D; N]) -> D {
        x[0] * x[0] / (i as f64 + 2.0) + 1.0
    }
}
