//! The traits a generated module implements, and the output of a law.

use crate::error_kinds::ControlError;
use crate::params::{Bounds, Gains};
use crate::reference::Reference;
use crate::scalar::Scalar;

/// A strict-feedback plant of order N:
/// ẋ_i = f_i(x_1..x_i) + g_i(x_1..x_i)·x_(i+1), ẋ_N = f_N(x) + g_N(x)·u.
///
/// `#[blf_controller]` implements it for the generated `Plant` by calling
/// the user's own f_i and g_i, so the simulator and the law share one model.
pub trait StrictFeedback<const N: usize, S: Scalar = f64> {
    /// `[f_1(x), …, f_N(x)]`.
    fn f(&self, x: &[S; N]) -> [S; N];

    /// `[g_1(x), …, g_N(x)]`.
    fn g(&self, x: &[S; N]) -> [S; N];

    /// The vector field ẋ = F(x, u).
    fn vector_field(&self, x: &[S; N], u: S) -> [S; N] {
        let f = self.f(x);
        let g = self.g(x);
        let mut dx = [S::ZERO; N];
        for i in 0..N {
            let next = if i + 1 < N { x[i + 1] } else { u };
            dx[i] = f[i] + g[i] * next;
        }
        dx
    }
}

/// What a law returns at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output<const N: usize, S: Scalar = f64> {
    /// The control input u = α_N.
    pub u: S,
    /// The errors z_1 = x_1 − y_d, z_i = x_i − α_(i−1).
    pub z: [S; N],
    /// The stabilizing functions α_1..α_N (`alpha[N-1] == u`).
    pub alpha: [S; N],
    /// The Lyapunov function V_N at this point.
    pub v: S,
    /// Its time derivative along the closed loop, in closed form.
    pub v_dot: S,
}

/// What an adaptive law returns at one point: the outputs of [`Output`]
/// and the adaptation law θ̂′ = Γ·τₙ of the Q estimates.
///
/// `v` is V₁ + Σ zᵢ²/2 without the term ½·θ̃ᵀΓ⁻¹θ̃ (which needs the true
/// θ); `v_dot` = −W₁ − Σ κᵢ·zᵢ² is the exact time derivative of the full
/// V = V₁ + Σ zᵢ²/2 + ½·θ̃ᵀΓ⁻¹θ̃ along the loop with θ̂′ = Γτₙ, which is
/// `theta_hat_dot` unless a box is set and its projection acts (then see
/// `Adaptation::with_box`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOutput<const N: usize, const Q: usize, S: Scalar = f64> {
    /// The control input u = α_N.
    pub u: S,
    /// The errors z_1 = x_1 − y_d, z_i = x_i − α_(i−1).
    pub z: [S; N],
    /// The stabilizing functions α_1..α_N (`alpha[N-1] == u`).
    pub alpha: [S; N],
    /// V₁ + Σ zᵢ²/2 at this point.
    pub v: S,
    /// −W₁ − Σ κᵢ·zᵢ², the derivative of the full V along the loop.
    pub v_dot: S,
    /// θ̂′ = Γ·τₙ, in the order of `adapt(...)`.
    pub theta_hat_dot: [S; Q],
}

/// An adaptive control law of order N in Q unknown parameters: a dynamic
/// controller whose state is the estimate θ̂, which the caller integrates
/// with θ̂′ = `theta_hat_dot`. `#[blf_controller(adapt(...))]` implements it
/// for each generated law; code generic over adaptive laws takes
/// `impl AdaptiveController<N, Q>`.
///
/// ```
/// use blf_runtime::prelude::*;
///
/// #[blf_controller(laws(unified, quadratic), adapt(d))]
/// pub mod cart {
///     pub struct Params { pub d: f64 }
///     pub fn f1(_x1: f64, _p: &Params) -> f64 { 0.0 }
///     pub fn g1(_x1: f64, _p: &Params) -> f64 { 1.0 }
///     pub fn f2(_x1: f64, _x2: f64, p: &Params) -> f64 { p.d }
///     pub fn g2(_x1: f64, _x2: f64, _p: &Params) -> f64 { 1.0 }
/// }
///
/// /// One Euler step of the law's estimate.
/// fn advance(law: &impl AdaptiveController<2, 1>, x: [f64; 2], theta_hat: [f64; 1], dt: f64) -> [f64; 1] {
///     let out = law.control(&x, &theta_hat, &Reference::new(0.0, [0.0, 0.0])).expect("admissible");
///     [theta_hat[0] + dt * out.theta_hat_dot[0]]
/// }
///
/// let (gains, bounds, gamma) = (Gains::new([1.0, 1.0])?, Bounds::new(0.5, 0.5)?, Adaptation::new([2.0])?);
/// let p = cart::Params { d: 0.0 };
/// let a = advance(&cart::Unified::new(gains, bounds, p, gamma), [0.1, 0.0], [0.0], 0.01);
/// let b = advance(&cart::Quadratic::new(gains, bounds, p, gamma), [0.1, 0.0], [0.0], 0.01);
/// assert!(a[0] != 0.0 && b[0] != 0.0);
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
pub trait AdaptiveController<const N: usize, const Q: usize, S: Scalar = f64> {
    /// Evaluates the law at state `x`, estimate `theta_hat` and reference `r`.
    fn control(
        &self,
        x: &[S; N],
        theta_hat: &[S; Q],
        r: &Reference<N, S>,
    ) -> Result<AdaptiveOutput<N, Q, S>, ControlError>;

    /// As [`Controller::switching_function`].
    fn switching_function(&self, x: &[S; N], r: &Reference<N, S>) -> Option<S> {
        let _ = (x, r);
        None
    }

    /// As [`Controller::barriers`].
    fn barriers(&self, r: &Reference<N, S>) -> [Option<(S, S)>; N] {
        let _ = r;
        [None; N]
    }

    /// One step of the estimate in a loop that runs every `dt` (firmware,
    /// `sim::simulate_adaptive_on`): θ̂ + `dt`·θ̂′ with the rate of this
    /// sample. The default is that explicit Euler step with every value
    /// checked finite; the generated laws take their
    /// [`Adaptation::step`](crate::Adaptation::step), which also clamps
    /// into its box.
    ///
    /// # Errors
    ///
    /// `ParamError::NonFinite` naming `theta_hat`, `theta_hat_dot` or the
    /// step, or `dt` not finite and > 0.
    fn adaptation_step(
        &self,
        theta_hat: &[S; Q],
        theta_hat_dot: &[S; Q],
        dt: S,
    ) -> Result<[S; Q], crate::ParamError> {
        crate::params::euler_step(theta_hat, theta_hat_dot, dt, None)
    }
}

/// The size M = N + Q of an adaptive law's closed-loop state [x; θ̂]
/// (stable Rust cannot write N + Q as a type's length). The macro
/// implements it for each adaptive law; the simulator
/// (`sim::simulate_adaptive`) infers M from it.
///
/// ```
/// use blf_runtime::prelude::*;
///
/// #[blf_controller(adapt(d))]
/// pub mod cart {
///     pub struct Params { pub d: f64 }
///     pub fn f1(_x1: f64, _p: &Params) -> f64 { 0.0 }
///     pub fn g1(_x1: f64, _p: &Params) -> f64 { 1.0 }
///     pub fn f2(_x1: f64, _x2: f64, p: &Params) -> f64 { p.d }
///     pub fn g2(_x1: f64, _x2: f64, _p: &Params) -> f64 { 1.0 }
/// }
///
/// fn states<const M: usize>(_: &impl blf_runtime::AugmentedState<M>) -> usize {
///     M
/// }
/// let law = cart::Unified::new(Gains::new([1.0, 1.0])?, Bounds::new(0.5, 0.5)?, cart::Params { d: 0.0 }, Adaptation::new([2.0])?);
/// assert_eq!(states(&law), 3); // x1, x2 and d̂
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
pub trait AugmentedState<const M: usize> {}

/// A control law of order N (in `f64`, or `f32` with `scalar = f32`).
pub trait Controller<const N: usize, S: Scalar = f64> {
    /// Evaluates the law at state `x` and reference `r`.
    fn control(&self, x: &[S; N], r: &Reference<N, S>) -> Result<Output<N, S>, ControlError>;

    /// The control input alone, `control(x, r)?.u`: what the simulator's
    /// right-hand side needs. The generated laws forward it to their `u`
    /// fast path (the same value, the same checks, none of Vₙ, V̇ₙ and the
    /// other outputs); the default computes `control`.
    fn control_input(&self, x: &[S; N], r: &Reference<N, S>) -> Result<S, ControlError> {
        self.control(x, r).map(|out| out.u)
    }

    /// For a law that switches (e.g. on the sign of z1), a function whose
    /// sign change marks the switch, so that the simulator can stop exactly
    /// on it instead of stepping blindly across the discontinuity. Smooth
    /// laws return `None` (the default).
    fn switching_function(&self, x: &[S; N], r: &Reference<N, S>) -> Option<S> {
        let _ = (x, r);
        None
    }

    /// The barriers the law keeps at reference `r`, in step order: entry
    /// i − 1 is `Some((a, b))` when zᵢ must stay in (−a, b) (what `control`
    /// checks: `ControlError::OutsideBarrier` for z1,
    /// `ControlError::OutsideStepBarrier` for a step of `barrier(...)`),
    /// `None` for a step without a barrier. The generated laws give theirs
    /// (z1's moving bounds from `r`, `None` if it carries none); the
    /// default is a law without barriers. The simulator reads it to tell a
    /// run pressed against a barrier (`SimError::StalledAtBarrier`).
    ///
    /// ```
    /// use blf_runtime::prelude::*;
    ///
    /// #[blf_controller(laws(unified, sblf), barrier(z2))]
    /// pub mod cart {
    ///     pub fn f1(_x1: f64) -> f64 { 0.0 }
    ///     pub fn g1(_x1: f64) -> f64 { 1.0 }
    ///     pub fn f2(_x1: f64, _x2: f64) -> f64 { 0.0 }
    ///     pub fn g2(_x1: f64, _x2: f64) -> f64 { 1.0 }
    /// }
    ///
    /// let gains = Gains::new([1.0, 1.0])?;
    /// let bounds = [Bounds::new(0.5, 0.2)?, Bounds::new(3.0, 4.0)?];
    /// let r = Reference::new(0.0, [0.0, 0.0]);
    /// let unified = cart::Unified::new(gains, bounds);
    /// assert_eq!(unified.barriers(&r), [Some((0.5, 0.2)), Some((3.0, 4.0))]);
    /// // The symmetric barrier keeps each zᵢ in (−kᵢ, kᵢ), kᵢ = min(aᵢ, bᵢ).
    /// let sblf = cart::Sblf::new(gains, bounds);
    /// assert_eq!(sblf.barriers(&r), [Some((0.2, 0.2)), Some((3.0, 3.0))]);
    /// # Ok::<(), blf_runtime::ParamError>(())
    /// ```
    fn barriers(&self, r: &Reference<N, S>) -> [Option<(S, S)>; N] {
        let _ = r;
        [None; N]
    }

    /// What the law's design proves, when it is the unified ABLF's form
    /// (Theorems 2 and 3 of the paper): Vn(t) ≤ Vn(0)·e^(−k̃t) and a-priori
    /// bounds on z1 from Vn(0). `None` (the default) for laws whose
    /// guarantee takes another form (Tee 2009, SBLF, tan, universal,
    /// quadratic): the metrics that check this form then refuse them.
    fn guarantee(&self) -> Option<Guarantee> {
        None
    }
}

/// The unified law's guarantee: Vn(t) ≤ Vn(0)·e^(−k̃t), z1 inside (−ka, kb)
/// with the a-priori bounds of Theorem 3 (see `metrics::Certificate`).
///
/// ```
/// use blf_runtime::prelude::*;
/// #[blf_controller(laws(unified, tee2009(p = 2)))]
/// pub mod ex1 {
///     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
///     pub fn g1(_x1: f64) -> f64 { 1.0 }
///     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
///     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
/// }
/// let (g, b) = (Gains::new([1.0, 0.25])?, Bounds::new(0.46, 0.06)?);
/// let unified = ex1::Unified::new(g, b).guarantee().unwrap();
/// assert_eq!(unified.k_tilde, 0.5); // min(κ1, 2κ2)
/// assert!(ex1::Tee2009::new(g, b).guarantee().is_none());
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
///
/// The rate holds for κ̃1 ≥ (ka + kb)/4 (both built-in forms). A smaller κ̃1
/// of `with_kappa_tilde` keeps the bounds but slows step 1: V1 ≤ (ka +
/// kb)/4·r(z1)², so its rate is κ1·4κ̃1/(ka + kb).
///
/// ```
/// # use blf_runtime::prelude::*;
/// # #[blf_controller]
/// # pub mod ex1 {
/// #     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
/// #     pub fn g1(_x1: f64) -> f64 { 1.0 }
/// #     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
/// #     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
/// # }
/// let (g, b) = (Gains::new([1.0, 1.0])?, Bounds::new(0.46, 0.06)?);
/// // (ka + kb)/4 = 0.13: half of it halves step 1's rate.
/// let slow = ex1::Unified::with_kappa_tilde(g, b, 0.065)?.guarantee().unwrap();
/// assert_eq!(slow.k_tilde, 0.5);
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guarantee {
    /// k̃ = min(κ1, 2κ2, …, 2κn) (κ1 scaled down for a κ̃1 below
    /// (ka + kb)/4; a step of `barrier(...)` counts κi, scaled likewise):
    /// the guaranteed decay rate of Vn.
    pub k_tilde: f64,
    /// Lower barrier distance.
    pub ka: f64,
    /// Upper barrier distance.
    pub kb: f64,
}

/// Operation counts of a generated `control`, as emitted (after sharing of
/// common subexpressions): each node of the straight-line code counted once.
/// A law's `COST` and `U_COST` count one call; its `SETUP_COST` counts the
/// constant part (what only gains, bounds and parameters feed), which the
/// constructors and `set_params` compute, not each call.
///
/// * `add`: additions, subtractions and negations;
/// * `mul`: multiplications, including those of `powi` by repeated squaring;
/// * `div`: divisions (a negative `powi` adds one);
/// * `call`: calls of `sqrt`, `exp`, `ln`, `sin`, …, `powf` and the barrier's
///   `φ(x) = x − ln(1 + x)`.
///
/// Input checks (comparisons) are not counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Cost {
    /// Additions, subtractions, negations.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Function calls.
    pub call: usize,
}

impl Cost {
    /// All operations together.
    ///
    /// ```
    /// let c = blf_runtime::Cost { add: 3, mul: 2, div: 1, call: 1 };
    /// assert_eq!(c.total(), 7);
    /// ```
    pub const fn total(&self) -> usize {
        self.add + self.mul + self.div + self.call
    }
}

/// The unified law's guarantee for its gains, bounds and κ̃1 (what the
/// generated `guarantee` returns, through `__private`): the rate scaled down
/// for a κ̃1 below (ka + kb)/4.
pub fn unified_guarantee<const N: usize, S: Scalar>(
    gains: &Gains<N, S>,
    bounds: &Bounds<S>,
    kappa_tilde: S,
) -> Guarantee {
    let (ka, kb) = (bounds.ka(), bounds.kb());
    let four = S::from_f64(4.0);
    let mut k_tilde = gains.k_tilde().to_f64();
    // In the law's scalar, where the tight form's (ka + kb)/4 · 4 is
    // exactly ka + kb.
    if four * kappa_tilde < ka + kb {
        let scale = (four * kappa_tilde).to_f64() / (ka + kb).to_f64();
        k_tilde = k_tilde.min(gains.as_array()[0].to_f64() * scale);
    }
    Guarantee {
        k_tilde,
        ka: ka.to_f64(),
        kb: kb.to_f64(),
    }
}

/// The guarantee of a unified law with `barrier(...)`: the barrier steps
/// `steps` (1-based, z1 first) with their bounds and κ̃ᵢ. On a barrier step
/// Vᵢ ≤ (aᵢ + bᵢ)/4·rᵢ², so it decays at κᵢ (scaled by 4κ̃ᵢ/(aᵢ + bᵢ)
/// below 1), a quadratic step at 2κᵢ; z1's bounds are the output's.
pub fn unified_guarantee_steps<const N: usize, const K: usize, S: Scalar>(
    gains: &Gains<N, S>,
    bounds: &[Bounds<S>; K],
    kappa_tilde: &[S; K],
    steps: &[usize; K],
) -> Guarantee {
    let four = S::from_f64(4.0);
    let mut k_tilde = f64::INFINITY;
    for (i, &kappa) in gains.as_array().iter().enumerate() {
        let rate = match steps.iter().position(|&s| s == i + 1) {
            Some(j) => {
                let (b, kt) = (&bounds[j], kappa_tilde[j]);
                let scale = if four * kt < b.ka() + b.kb() {
                    (four * kt).to_f64() / (b.ka() + b.kb()).to_f64()
                } else {
                    1.0
                };
                kappa.to_f64() * scale
            }
            None => (kappa + kappa).to_f64(),
        };
        k_tilde = k_tilde.min(rate);
    }
    let z1 = bounds.first().copied();
    Guarantee {
        k_tilde,
        ka: z1.map_or(f64::NAN, |b| b.ka().to_f64()),
        kb: z1.map_or(f64::NAN, |b| b.kb().to_f64()),
    }
}
