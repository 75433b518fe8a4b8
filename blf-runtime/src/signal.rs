//! Reference signals y_d(t) with exact (closed-form) derivatives.
//!
//! A [`Signal`] gives y_d⁽ᵏ⁾(t) for any k, so a law of order N gets the
//! [`Reference<N>`] it needs with [`Signal::at`], and the barrier bounds
//! follow from the signal's range with [`Signal::bounds_for`].
//!
//! Signals compose with `+`, `-`, unary `-` and multiplication by an `f64`;
//! the paper's references are one-liners:
//!
//! ```
//! use blf_runtime::signal::{Signal, constant, cosine, sine};
//! // Example 1: y_d = 0.2 + 0.3 sin t
//! let ex1 = constant(0.2) + sine(0.3, 1.0, 0.0);
//! // Example 2: y_d = -0.2 + 0.3 sin t - 0.5 cos t
//! let ex2 = constant(-0.2) + sine(0.3, 1.0, 0.0) - cosine(0.5, 1.0, 0.0);
//! let r = ex2.at::<2>(0.0);
//! assert!((r.yd() + 0.7).abs() < 1e-15);
//! // Same-frequency terms are merged, so the range is tight:
//! // -0.2 ± √(0.3² + 0.5²).
//! let (lo, hi) = ex2.range().unwrap();
//! assert!((lo + 0.2 + 0.34_f64.sqrt()).abs() < 1e-15);
//! assert!((hi + 0.2 - 0.34_f64.sqrt()).abs() < 1e-15);
//! # let _ = ex1;
//! ```

use core::fmt;
use core::ops::{Add, Mul, Neg, Sub};

use crate::error_kinds::ParamError;
use crate::params::Bounds;
use crate::reference::{MovingBounds, Reference};

/// A reference y_d(t) whose derivatives of every order are known exactly.
///
/// Implementors provide [`derivative`](Signal::derivative) and, when they
/// can, [`harmonics`](Signal::harmonics) or [`range`](Signal::range); the
/// rest is provided.
///
/// ```
/// use blf_runtime::signal::{Signal, constant, cosine, sine};
/// let yd = constant(-0.2) + sine(0.3, 1.0, 0.0) - cosine(0.5, 1.0, 0.0);
/// // y_d'(t) = 0.3 cos t + 0.5 sin t
/// let t = 1.3_f64;
/// assert!((yd.derivative(t, 1) - (0.3 * t.cos() + 0.5 * t.sin())).abs() < 1e-15);
/// // y_d and its first three derivatives, for a third-order law
/// let r = yd.at::<3>(t);
/// assert_eq!(r.derivative(2), Some(yd.derivative(t, 2)));
/// // ka, kb for |y| < 1: 1 - (0.2 + √0.34) and 1 - (√0.34 - 0.2)
/// let b = yd.bounds_for(1.0)?;
/// assert!((b.ka() - 0.2169).abs() < 1e-4 && (b.kb() - 0.6169).abs() < 1e-4);
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
pub trait Signal {
    /// The k-th time derivative y_d⁽ᵏ⁾(t), in closed form; k = 0 is y_d(t).
    fn derivative(&self, t: f64, k: usize) -> f64;

    /// The signal as `offset + Σ_j (a_j sin ω_j t + b_j cos ω_j t)`, when it
    /// has that form and it fits in [`Harmonics::CAPACITY`] terms.
    fn harmonics(&self) -> Option<Harmonics> {
        None
    }

    /// `(lo, hi)` with lo ≤ y_d(t) ≤ hi for all t ≥ 0, when known.
    ///
    /// By default the range of [`harmonics`](Signal::harmonics)
    /// ([`Harmonics::range`]) when there is one, else `None`.
    fn range(&self) -> Option<(f64, f64)> {
        self.harmonics().map(|h| h.range())
    }

    /// The k-th time derivatives (ka⁽ᵏ⁾, kb⁽ᵏ⁾) of z1's bounds at t, for a
    /// signal that carries moving bounds (an [`Envelope`]); `None` (the
    /// default) for a plain reference.
    fn moving_bounds(&self, t: f64, k: usize) -> Option<(f64, f64)> {
        let _ = (t, k);
        None
    }

    /// y_d(t) and its derivatives 1..=N, as a law of order N consumes them,
    /// with z1's moving bounds and their derivatives 1..=N when the signal
    /// carries them ([`moving_bounds`](Signal::moving_bounds)).
    ///
    /// The trait stays usable as `dyn Signal`; on a trait object `s: &dyn
    /// Signal` call `Signal::at::<N>(&s, t)` (the reference is a `Signal`).
    fn at<const N: usize>(&self, t: f64) -> Reference<N>
    where
        Self: Sized,
    {
        let r = Reference::new(
            self.derivative(t, 0),
            core::array::from_fn(|i| self.derivative(t, i + 1)),
        );
        match self.moving_bounds(t, 0) {
            Some((ka, kb)) => {
                let d = |k: usize| self.moving_bounds(t, k).unwrap_or((f64::NAN, f64::NAN));
                let ka_d = core::array::from_fn(|i| d(i + 1).0);
                let kb_d = core::array::from_fn(|i| d(i + 1).1);
                r.with_moving_bounds(MovingBounds::new(ka, ka_d, kb, kb_d))
            }
            None => r,
        }
    }

    /// The barrier bounds for the output constraint |y| < ky given this
    /// signal's [`range`](Signal::range) `(lo, hi)`:
    /// [`Bounds::from_output`]`(ky, -lo, hi)`.
    ///
    /// # Errors
    ///
    /// [`ParamError::NonFinite`] named `"reference range"` (with value
    /// infinity) when the range is unknown, and the errors of
    /// [`Bounds::from_output`] otherwise (e.g. when the reference comes too
    /// close to ±ky).
    fn bounds_for(&self, ky: f64) -> Result<Bounds, ParamError> {
        match self.range() {
            Some((lo, hi)) => Bounds::from_output(ky, -lo, hi),
            None => Err(ParamError::NonFinite {
                name: "reference range",
                value: f64::INFINITY,
            }),
        }
    }
}

/// A reference to a signal, or a box of one, is that signal.
macro_rules! forward_signal {
    ($($ptr:ty),*) => {$(
        impl<S: Signal + ?Sized> Signal for $ptr {
            fn derivative(&self, t: f64, k: usize) -> f64 {
                (**self).derivative(t, k)
            }
            fn harmonics(&self) -> Option<Harmonics> {
                (**self).harmonics()
            }
            fn range(&self) -> Option<(f64, f64)> {
                (**self).range()
            }
            fn moving_bounds(&self, t: f64, k: usize) -> Option<(f64, f64)> {
                (**self).moving_bounds(t, k)
            }
        }
    )*};
}

forward_signal!(&S, Box<S>);

/// ω^k, exact for ω = ±1 and 0 and correctly signed.
fn pow_usize(x: f64, k: usize) -> f64 {
    match i32::try_from(k) {
        Ok(k) => x.powi(k),
        Err(_) => x.powf(k as f64),
    }
}

/// d^k/dθ^k sin θ = sin(θ + kπ/2), from `(sin θ, cos θ)` by k mod 4.
fn sin_k(sin: f64, cos: f64, k: usize) -> f64 {
    match k % 4 {
        0 => sin,
        1 => cos,
        2 => -sin,
        _ => -cos,
    }
}

/// d^k/dθ^k cos θ = cos(θ + kπ/2), from `(sin θ, cos θ)` by k mod 4.
fn cos_k(sin: f64, cos: f64, k: usize) -> f64 {
    match k % 4 {
        0 => cos,
        1 => -sin,
        2 => -cos,
        _ => sin,
    }
}

// ---------------------------------------------------------------------------
// Harmonics
// ---------------------------------------------------------------------------

/// One term a·sin(ωt) + b·cos(ωt) of [`Harmonics`], with ω > 0 and
/// (a, b) ≠ (0, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Angular frequency ω (rad per unit time), finite and > 0.
    pub omega: f64,
    /// Coefficient a of sin(ωt).
    pub a: f64,
    /// Coefficient b of cos(ωt).
    pub b: f64,
}

impl Harmonic {
    /// The amplitude √(a² + b²): the term equals amplitude·sin(ωt + φ) for some φ.
    pub fn amplitude(&self) -> f64 {
        self.a.hypot(self.b)
    }
}

const NO_TERM: Harmonic = Harmonic {
    omega: 0.0,
    a: 0.0,
    b: 0.0,
};

/// A signal in the canonical form `offset + Σ_j (a_j sin ω_j t + b_j cos ω_j t)`,
/// with at most [`CAPACITY`](Harmonics::CAPACITY) terms of distinct ω_j > 0
/// and no heap allocation.
///
/// Terms of equal ω are merged, which makes [`range`](Harmonics::range)
/// exact for a single frequency:
///
/// ```
/// use blf_runtime::signal::Harmonics;
/// // 0.3 sin t - 0.5 cos t: one term of amplitude √0.34
/// let h = Harmonics::constant(0.0)
///     .with_term(1.0, 0.3, 0.0)
///     .and_then(|h| h.with_term(1.0, 0.0, -0.5))
///     .unwrap();
/// assert_eq!(h.terms().len(), 1);
/// assert!((h.terms()[0].amplitude() - 0.34_f64.sqrt()).abs() < 1e-15);
/// ```
#[derive(Clone, Copy)]
pub struct Harmonics {
    offset: f64,
    len: usize,
    terms: [Harmonic; Harmonics::CAPACITY],
}

impl Harmonics {
    /// The largest number of distinct frequencies a [`Harmonics`] holds.
    pub const CAPACITY: usize = 8;

    /// The constant `offset`, with no term.
    pub const fn constant(offset: f64) -> Self {
        Harmonics {
            offset,
            len: 0,
            terms: [NO_TERM; Harmonics::CAPACITY],
        }
    }

    /// Adds a·sin(ωt) + b·cos(ωt).
    ///
    /// A negative ω is folded into a positive one (a changes sign), ω = 0
    /// adds b to the offset, a term of the same ω as an existing one is
    /// merged into it and a term that becomes (0, 0) is dropped.
    ///
    /// `None` when ω, a or b is not finite, or when the term would be a new
    /// frequency beyond [`CAPACITY`](Harmonics::CAPACITY).
    pub fn with_term(mut self, omega: f64, a: f64, b: f64) -> Option<Self> {
        if self.insert(omega, a, b) {
            Some(self)
        } else {
            None
        }
    }

    fn insert(&mut self, omega: f64, a: f64, b: f64) -> bool {
        if !(omega.is_finite() && a.is_finite() && b.is_finite()) {
            return false;
        }
        if omega == 0.0 {
            self.offset += b;
            return true;
        }
        let (omega, a) = if omega < 0.0 {
            (-omega, -a)
        } else {
            (omega, a)
        };
        if let Some(i) = self.terms().iter().position(|h| h.omega == omega) {
            let term = &mut self.terms[i];
            term.a += a;
            term.b += b;
            if term.a == 0.0 && term.b == 0.0 {
                self.remove(i);
            }
            return true;
        }
        if a == 0.0 && b == 0.0 {
            return true;
        }
        if self.len == Harmonics::CAPACITY {
            return false;
        }
        self.terms[self.len] = Harmonic { omega, a, b };
        self.len += 1;
        true
    }

    fn remove(&mut self, i: usize) {
        self.terms.copy_within(i + 1..self.len, i);
        self.len -= 1;
        self.terms[self.len] = NO_TERM;
    }

    /// The constant part.
    pub const fn offset(&self) -> f64 {
        self.offset
    }

    /// The terms, each of a distinct ω.
    pub fn terms(&self) -> &[Harmonic] {
        &self.terms[..self.len]
    }

    /// The sum of `self` and `other`, terms of equal ω merged; `None` when
    /// the distinct frequencies exceed [`CAPACITY`](Harmonics::CAPACITY).
    pub fn merge(&self, other: &Harmonics) -> Option<Harmonics> {
        let mut sum = *self;
        sum.offset += other.offset;
        for h in other.terms() {
            if !sum.insert(h.omega, h.a, h.b) {
                return None;
            }
        }
        Some(sum)
    }

    /// `gain` times the signal; terms that become zero are dropped.
    pub fn scaled(&self, gain: f64) -> Harmonics {
        let mut out = Harmonics::constant(gain * self.offset);
        for h in self.terms() {
            let (a, b) = (gain * h.a, gain * h.b);
            if !(a == 0.0 && b == 0.0) {
                out.terms[out.len] = Harmonic {
                    omega: h.omega,
                    a,
                    b,
                };
                out.len += 1;
            }
        }
        out
    }

    /// `(offset − Σ_j amplitude_j, offset + Σ_j amplitude_j)`: exact for one
    /// frequency (the extremes are reached within every period), a
    /// conservative enclosure for several.
    pub fn range(&self) -> (f64, f64) {
        let spread: f64 = self.terms().iter().map(Harmonic::amplitude).sum();
        (self.offset - spread, self.offset + spread)
    }

    /// The k-th time derivative at t; k = 0 is the value.
    pub fn derivative(&self, t: f64, k: usize) -> f64 {
        let mut sum = if k == 0 { self.offset } else { 0.0 };
        for h in self.terms() {
            let (s, c) = (h.omega * t).sin_cos();
            sum += pow_usize(h.omega, k) * (h.a * sin_k(s, c, k) + h.b * cos_k(s, c, k));
        }
        sum
    }
}

impl fmt::Debug for Harmonics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Harmonics")
            .field("offset", &self.offset)
            .field("terms", &self.terms())
            .finish()
    }
}

impl PartialEq for Harmonics {
    fn eq(&self, other: &Self) -> bool {
        self.offset == other.offset && self.terms() == other.terms()
    }
}

// ---------------------------------------------------------------------------
// Elementary signals
// ---------------------------------------------------------------------------

/// The constant y_d(t) = c.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constant(pub f64);

/// y_d(t) = c: every derivative is zero.
///
/// ```
/// use blf_runtime::signal::{Signal, constant};
/// let c = constant(0.2);
/// assert_eq!(c.derivative(5.0, 0), 0.2);
/// assert_eq!(c.derivative(5.0, 1), 0.0);
/// assert_eq!(c.range(), Some((0.2, 0.2)));
/// ```
pub const fn constant(c: f64) -> Constant {
    Constant(c)
}

fn finite(name: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::NonFinite { name, value })
    }
}

impl Constant {
    /// `c`, checked finite.
    pub fn new(c: f64) -> Result<Self, ParamError> {
        Ok(Constant(finite("constant", c)?))
    }
}

impl Signal for Constant {
    fn derivative(&self, _t: f64, k: usize) -> f64 {
        if k == 0 { self.0 } else { 0.0 }
    }
    fn harmonics(&self) -> Option<Harmonics> {
        Some(Harmonics::constant(self.0))
    }
}

/// y_d(t) = A·sin(ωt + φ + Q·π/2): [`Sine`] (Q = 0) and [`Cosine`] (Q = 1)
/// are this one type, the quarter turns taken exactly (by the derivative
/// order, never by adding π/2 to the phase).
///
/// ```
/// use blf_runtime::signal::{cosine, sine};
/// assert_eq!(format!("{:?}", cosine(0.5, 1.0, 0.0)), "Cosine { amplitude: 0.5, omega: 1.0, phase: 0.0 }");
/// assert!(format!("{:?}", sine(0.5, 1.0, 0.0)).starts_with("Sine {"));
/// ```
#[derive(Clone, Copy, PartialEq)]
pub struct Sinusoid<const QUARTER_TURNS: usize> {
    /// A.
    pub amplitude: f64,
    /// ω, in rad per unit time.
    pub omega: f64,
    /// φ, in rad.
    pub phase: f64,
}

/// Debug as `Sine { .. }` or `Cosine { .. }` (as the two types printed).
impl<const Q: usize> core::fmt::Debug for Sinusoid<Q> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let name = match Q {
            0 => "Sine",
            1 => "Cosine",
            _ => "Sinusoid",
        };
        f.debug_struct(name)
            .field("amplitude", &self.amplitude)
            .field("omega", &self.omega)
            .field("phase", &self.phase)
            .finish()
    }
}

/// y_d(t) = A·sin(ωt + φ).
pub type Sine = Sinusoid<0>;

/// y_d(t) = A·cos(ωt + φ).
pub type Cosine = Sinusoid<1>;

impl<const Q: usize> Sinusoid<Q> {
    /// A·sin(ωt + φ) (`Sine::new`) or A·cos(ωt + φ) (`Cosine::new`), every
    /// parameter checked finite.
    pub fn new(amplitude: f64, omega: f64, phase: f64) -> Result<Self, ParamError> {
        Ok(Sinusoid {
            amplitude: finite("amplitude", amplitude)?,
            omega: finite("omega", omega)?,
            phase: finite("phase", phase)?,
        })
    }
}

/// y_d(t) = amplitude·sin(omega·t + phase).
///
/// ```
/// use blf_runtime::signal::{Signal, sine};
/// let s = sine(0.3, 2.0, 0.0);
/// // y_d'(0) = A ω cos 0
/// assert_eq!(s.derivative(0.0, 1), 0.6);
/// assert_eq!(s.range(), Some((-0.3, 0.3)));
/// ```
pub const fn sine(amplitude: f64, omega: f64, phase: f64) -> Sine {
    Sinusoid {
        amplitude,
        omega,
        phase,
    }
}

/// y_d(t) = amplitude·cos(omega·t + phase).
///
/// ```
/// use blf_runtime::signal::{Signal, cosine};
/// let c = cosine(0.5, 1.0, 0.0);
/// assert_eq!(c.derivative(0.0, 0), 0.5);
/// assert_eq!(c.derivative(0.0, 2), -0.5);
/// assert_eq!(c.range(), Some((-0.5, 0.5)));
/// ```
pub const fn cosine(amplitude: f64, omega: f64, phase: f64) -> Cosine {
    Sinusoid {
        amplitude,
        omega,
        phase,
    }
}

impl<const Q: usize> Signal for Sinusoid<Q> {
    /// A·ωᵏ·sin(ωt + φ + (k + Q)π/2), the quarter turns taken by (k + Q) mod 4.
    fn derivative(&self, t: f64, k: usize) -> f64 {
        let (s, c) = (self.omega * t + self.phase).sin_cos();
        self.amplitude * pow_usize(self.omega, k) * sin_k(s, c, k % 4 + Q % 4)
    }
    /// A sin(ωt + φ + Qπ/2) = A cos(φ + Qπ/2) · sin ωt + A sin(φ + Qπ/2) · cos ωt.
    fn harmonics(&self) -> Option<Harmonics> {
        let (s, c) = self.phase.sin_cos();
        let (a, b) = (cos_k(s, c, Q), sin_k(s, c, Q));
        Harmonics::constant(0.0).with_term(self.omega, self.amplitude * a, self.amplitude * b)
    }
}

/// y_d(t) = Σ_i c_i tⁱ, coefficients from the constant term up.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polynomial {
    /// c_0, c_1, …: the coefficient of tⁱ at index i.
    pub coeffs: Vec<f64>,
}

/// y_d(t) = Σ_i coeffs\[i\]·tⁱ. Its range is unknown unless it is constant.
///
/// ```
/// use blf_runtime::signal::{Signal, polynomial};
/// // 1 - 2t + 0.5t²
/// let p = polynomial([1.0, -2.0, 0.5]);
/// assert_eq!(p.derivative(2.0, 0), -1.0);
/// assert_eq!(p.derivative(2.0, 1), 0.0);
/// assert_eq!(p.derivative(2.0, 2), 1.0);
/// assert_eq!(p.derivative(2.0, 3), 0.0);
/// assert_eq!(p.range(), None);
/// ```
pub fn polynomial(coeffs: impl Into<Vec<f64>>) -> Polynomial {
    Polynomial::new(coeffs)
}

impl Polynomial {
    /// From the coefficients c_0, c_1, … (constant term first).
    pub fn new(coeffs: impl Into<Vec<f64>>) -> Self {
        Polynomial {
            coeffs: coeffs.into(),
        }
    }

    /// Σ c_i·tⁱ with every coefficient checked finite.
    pub fn try_new(coeffs: impl Into<Vec<f64>>) -> Result<Self, ParamError> {
        let coeffs = coeffs.into();
        for &c in &coeffs {
            finite("polynomial coefficient", c)?;
        }
        Ok(Polynomial { coeffs })
    }

    /// The degree, trailing zero coefficients ignored (0 for the zero polynomial).
    pub fn degree(&self) -> usize {
        self.coeffs.iter().rposition(|&c| c != 0.0).unwrap_or(0)
    }
}

impl Signal for Polynomial {
    /// Σ_{i ≥ k} c_i·i!/(i−k)!·t^(i−k) by Horner; exactly 0 beyond the degree.
    fn derivative(&self, t: f64, k: usize) -> f64 {
        let n = self.degree();
        if k > n || self.coeffs.is_empty() {
            return 0.0;
        }
        let mut acc = 0.0;
        for i in (k..=n).rev() {
            let falling: f64 = (i - k + 1..=i).map(|j| j as f64).product();
            acc = acc * t + self.coeffs[i] * falling;
        }
        acc
    }
    /// A constant (degree 0) polynomial is its own offset; otherwise `None`.
    fn harmonics(&self) -> Option<Harmonics> {
        if self.degree() == 0 {
            Some(Harmonics::constant(
                self.coeffs.first().copied().unwrap_or(0.0),
            ))
        } else {
            None
        }
    }
}

// ---------------------------------------------------------------------------
// Combinators
// ---------------------------------------------------------------------------

/// The sum of two signals, as `a + b` builds it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sum<A, B> {
    /// The left operand.
    pub lhs: A,
    /// The right operand.
    pub rhs: B,
}

impl<A, B> Sum<A, B> {
    /// lhs + rhs.
    pub const fn new(lhs: A, rhs: B) -> Self {
        Sum { lhs, rhs }
    }
}

impl<A: Signal, B: Signal> Signal for Sum<A, B> {
    fn derivative(&self, t: f64, k: usize) -> f64 {
        self.lhs.derivative(t, k) + self.rhs.derivative(t, k)
    }
    /// Both parts' harmonics merged (equal frequencies combined); `None` if
    /// either part has none or the capacity overflows.
    fn harmonics(&self) -> Option<Harmonics> {
        self.lhs.harmonics()?.merge(&self.rhs.harmonics()?)
    }
    /// From the merged harmonics when there are some; otherwise the sum of
    /// the parts' ranges (`None` if either is unknown).
    fn range(&self) -> Option<(f64, f64)> {
        if let Some(h) = self.harmonics() {
            return Some(h.range());
        }
        let (a_lo, a_hi) = self.lhs.range()?;
        let (b_lo, b_hi) = self.rhs.range()?;
        Some((a_lo + b_lo, a_hi + b_hi))
    }
}

/// gain·signal, as `-a`, `a * g` and `g * a` build it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scaled<S> {
    /// The factor.
    pub gain: f64,
    /// The scaled signal.
    pub signal: S,
}

impl<S> Scaled<S> {
    /// gain·signal.
    pub const fn new(gain: f64, signal: S) -> Self {
        Scaled { gain, signal }
    }

    /// `gain`·`signal` with the gain checked finite.
    pub fn try_new(gain: f64, signal: S) -> Result<Self, ParamError> {
        Ok(Scaled {
            gain: finite("gain", gain)?,
            signal,
        })
    }
}

impl<S: Signal> Signal for Scaled<S> {
    fn derivative(&self, t: f64, k: usize) -> f64 {
        self.gain * self.signal.derivative(t, k)
    }
    /// The signal's harmonics scaled; `None` for a non-finite gain.
    fn harmonics(&self) -> Option<Harmonics> {
        if !self.gain.is_finite() {
            return None;
        }
        self.signal.harmonics().map(|h| h.scaled(self.gain))
    }
    /// The signal's range scaled, its ends swapped for a negative gain.
    fn range(&self) -> Option<(f64, f64)> {
        if let Some(h) = self.harmonics() {
            return Some(h.range());
        }
        let (lo, hi) = self.signal.range()?;
        let (a, b) = (self.gain * lo, self.gain * hi);
        Some(if a <= b { (a, b) } else { (b, a) })
    }
}

/// A reference inside an output envelope ℓ(t) < y < h(t) that moves: a
/// signal whose [`moving_bounds`](Signal::moving_bounds) are z1's bounds
/// ka = y_d − ℓ and kb = h − y_d with their derivatives, so that its
/// [`at`](Signal::at) carries them (`Reference::with_bounds`) for a law
/// with `time_varying_bounds`. Otherwise it is the reference alone (its
/// derivatives, harmonics and range), so `simulate`, `simulate_on`, sweeps
/// and `simulate_adaptive` drive a moving-bounds law with it as with any
/// reference, also through `&` and `Box`. Put it outermost: a sum or a
/// scaling of an `Envelope` is a plain reference again (a moving-bounds
/// law then refuses it with `ControlError::NoMovingBounds`).
///
/// ```
/// use blf_runtime::signal::{Signal, constant, envelope, from_fn};
/// // A funnel around y_d = 0.1: ±(0.05 + 0.45 e^{−t/0.6}).
/// let width = |t: f64, k: usize| {
///     let e = 0.45 * (-1.0f64 / 0.6).powi(k as i32) * (-t / 0.6).exp();
///     if k == 0 { 0.05 + e } else { e }
/// };
/// let lower = from_fn(move |t, k| if k == 0 { 0.1 } else { 0.0 } - width(t, k));
/// let upper = from_fn(move |t, k| if k == 0 { 0.1 } else { 0.0 } + width(t, k));
/// let funnel = envelope(constant(0.1), lower, upper);
/// let r = funnel.at::<2>(0.0);
/// let b = r.moving_bounds().unwrap();
/// assert!((b.ka() - 0.5).abs() < 1e-15 && (b.kb() - 0.5).abs() < 1e-15);
/// assert!((b.ka_derivatives()[0] + 0.75).abs() < 1e-15); // ka′ = −0.45/0.6
/// // Through a reference or a box, as through the signal itself.
/// let boxed: Box<dyn Signal> = Box::new(funnel);
/// assert_eq!(Signal::at::<2>(&boxed, 0.0), r);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope<R, L, H> {
    /// y_d.
    pub reference: R,
    /// ℓ, the envelope's lower edge.
    pub lower: L,
    /// h, its upper edge.
    pub upper: H,
}

/// The reference `reference` inside the envelope `lower` < y < `upper`
/// (see [`Envelope`]).
pub const fn envelope<R, L, H>(reference: R, lower: L, upper: H) -> Envelope<R, L, H> {
    Envelope {
        reference,
        lower,
        upper,
    }
}

impl<R: Signal, L: Signal, H: Signal> Signal for Envelope<R, L, H> {
    fn derivative(&self, t: f64, k: usize) -> f64 {
        self.reference.derivative(t, k)
    }
    fn harmonics(&self) -> Option<Harmonics> {
        self.reference.harmonics()
    }
    fn range(&self) -> Option<(f64, f64)> {
        self.reference.range()
    }
    /// ka⁽ᵏ⁾ = y_d⁽ᵏ⁾ − ℓ⁽ᵏ⁾ and kb⁽ᵏ⁾ = h⁽ᵏ⁾ − y_d⁽ᵏ⁾.
    fn moving_bounds(&self, t: f64, k: usize) -> Option<(f64, f64)> {
        let yd = self.reference.derivative(t, k);
        Some((
            yd - self.lower.derivative(t, k),
            self.upper.derivative(t, k) - yd,
        ))
    }
}

/// A user signal: a closure `f(t, k)` returning y_d⁽ᵏ⁾(t), with an optional
/// range the user vouches for.
#[derive(Clone, Copy)]
pub struct FromFn<F> {
    f: F,
    range: Option<(f64, f64)>,
}

/// A signal from a closure `f(t, k)` that returns the k-th derivative at t.
/// Its range is unknown until given with [`FromFn::with_range`].
///
/// ```
/// use blf_runtime::signal::{Signal, from_fn};
/// // y_d = 0.1 e^{-t}: y_d^(k) = 0.1 (-1)^k e^{-t}, within [0, 0.1] for t ≥ 0
/// let yd = from_fn(|t: f64, k| if k % 2 == 0 { 0.1 } else { -0.1 } * (-t).exp());
/// assert!(yd.bounds_for(0.5).is_err());
/// let yd = yd.with_range(0.0, 0.1)?;
/// let b = yd.bounds_for(0.5)?;
/// assert!((b.ka() - 0.5).abs() < 1e-15 && (b.kb() - 0.4).abs() < 1e-15);
/// assert_eq!(yd.derivative(0.0, 1), -0.1);
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
pub fn from_fn<F: Fn(f64, usize) -> f64>(f: F) -> FromFn<F> {
    FromFn::new(f)
}

impl<F: Fn(f64, usize) -> f64> FromFn<F> {
    /// From `f(t, k)` = y_d⁽ᵏ⁾(t), range unknown.
    pub const fn new(f: F) -> Self {
        FromFn { f, range: None }
    }

    /// The same signal with the promise lo ≤ y_d(t) ≤ hi for all t ≥ 0;
    /// both finite with lo ≤ hi, or a [`ParamError`] naming the bad end.
    pub fn with_range(self, lo: f64, hi: f64) -> Result<Self, ParamError> {
        for (name, value) in [("range lo", lo), ("range hi", hi)] {
            if !value.is_finite() {
                return Err(ParamError::NonFinite { name, value });
            }
        }
        if lo > hi {
            return Err(ParamError::NotPositive {
                name: "range width hi - lo",
                value: hi - lo,
            });
        }
        Ok(FromFn {
            f: self.f,
            range: Some((lo, hi)),
        })
    }
}

impl<F> fmt::Debug for FromFn<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FromFn")
            .field("f", &format_args!("<closure>"))
            .field("range", &self.range)
            .finish()
    }
}

impl<F: Fn(f64, usize) -> f64> Signal for FromFn<F> {
    fn derivative(&self, t: f64, k: usize) -> f64 {
        (self.f)(t, k)
    }
    /// The range given with [`FromFn::with_range`], if any.
    fn range(&self) -> Option<(f64, f64)> {
        self.range
    }
}

// ---------------------------------------------------------------------------
// Operators
// ---------------------------------------------------------------------------

macro_rules! signal_ops {
    ($([$($g:tt)*] $ty:ty;)*) => {$(
        impl<$($g)* R: Signal> Add<R> for $ty
        where
            $ty: Signal,
        {
            type Output = Sum<Self, R>;
            /// `self + rhs` as a [`Sum`].
            fn add(self, rhs: R) -> Sum<Self, R> {
                Sum::new(self, rhs)
            }
        }

        impl<$($g)* R: Signal> Sub<R> for $ty
        where
            $ty: Signal,
        {
            type Output = Sum<Self, Scaled<R>>;
            /// `self + (-1)·rhs`.
            fn sub(self, rhs: R) -> Sum<Self, Scaled<R>> {
                Sum::new(self, Scaled::new(-1.0, rhs))
            }
        }

        impl<$($g)*> Neg for $ty
        where
            $ty: Signal,
        {
            type Output = Scaled<Self>;
            /// `(-1)·self`.
            fn neg(self) -> Scaled<Self> {
                Scaled::new(-1.0, self)
            }
        }

        impl<$($g)*> Mul<f64> for $ty
        where
            $ty: Signal,
        {
            type Output = Scaled<Self>;
            /// `gain·self`.
            fn mul(self, gain: f64) -> Scaled<Self> {
                Scaled::new(gain, self)
            }
        }

        impl<$($g)*> Mul<$ty> for f64
        where
            $ty: Signal,
        {
            type Output = Scaled<$ty>;
            /// `self·signal`.
            fn mul(self, signal: $ty) -> Scaled<$ty> {
                Scaled::new(self, signal)
            }
        }
    )*};
}

// Generics with a trailing comma: `[A, B,]`.
signal_ops! {
    [] Constant;
    [const Q: usize,] Sinusoid<Q>;
    [] Polynomial;
    [A, B,] Sum<A, B>;
    [S,] Scaled<S>;
    [F,] FromFn<F>;
}

#[cfg(test)]
mod tests {
    use super::*;

    const TS: [f64; 6] = [0.0, 0.37, 1.0, 2.5, 7.9, 19.3];

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    /// y⁽ᵏ⁺¹⁾(t) against the central difference of y⁽ᵏ⁾ at t, k = 0..=4.
    fn check_finite_differences<S: Signal>(s: &S, what: &str) {
        let h = 1e-5;
        for &t in &TS {
            for k in 0..=4 {
                let fd = (s.derivative(t + h, k) - s.derivative(t - h, k)) / (2.0 * h);
                let exact = s.derivative(t, k + 1);
                assert!(
                    close(fd, exact, 1e-7),
                    "{what}: d^{} at t = {t}: exact {exact}, finite difference {fd}",
                    k + 1
                );
            }
        }
    }

    fn assert_range(r: Option<(f64, f64)>, lo: f64, hi: f64) {
        let (a, b) = r.expect("range should be known");
        assert!(
            close(a, lo, 1e-14) && close(b, hi, 1e-14),
            "range ({a}, {b}), expected ({lo}, {hi})"
        );
    }

    fn ex1() -> Sum<Constant, Sine> {
        constant(0.2) + sine(0.3, 1.0, 0.0)
    }

    fn ex2() -> Sum<Sum<Constant, Sine>, Scaled<Cosine>> {
        constant(-0.2) + sine(0.3, 1.0, 0.0) - cosine(0.5, 1.0, 0.0)
    }

    #[test]
    fn constant_derivatives() {
        let c = constant(-0.7);
        for &t in &TS {
            assert_eq!(c.derivative(t, 0), -0.7);
            for k in 1..=6 {
                assert_eq!(c.derivative(t, k), 0.0);
            }
        }
        check_finite_differences(&c, "constant");
    }

    #[test]
    fn sine_derivatives_match_closed_forms() {
        let (a, w, p) = (0.3, 1.7, 0.4);
        let s = sine(a, w, p);
        for &t in &TS {
            let th = w * t + p;
            let expected = [
                a * th.sin(),
                a * w * th.cos(),
                -a * w * w * th.sin(),
                -a * w.powi(3) * th.cos(),
                a * w.powi(4) * th.sin(),
                a * w.powi(5) * th.cos(),
            ];
            for (k, &e) in expected.iter().enumerate() {
                assert!(close(s.derivative(t, k), e, 1e-15), "k = {k}, t = {t}");
            }
        }
        check_finite_differences(&s, "sine");
    }

    #[test]
    fn cosine_derivatives_match_closed_forms() {
        let (a, w, p) = (0.5, 0.8, -1.1);
        let c = cosine(a, w, p);
        for &t in &TS {
            let th = w * t + p;
            let expected = [
                a * th.cos(),
                -a * w * th.sin(),
                -a * w * w * th.cos(),
                a * w.powi(3) * th.sin(),
                a * w.powi(4) * th.cos(),
                -a * w.powi(5) * th.sin(),
            ];
            for (k, &e) in expected.iter().enumerate() {
                assert!(close(c.derivative(t, k), e, 1e-15), "k = {k}, t = {t}");
            }
        }
        check_finite_differences(&c, "cosine");
    }

    #[test]
    fn high_order_sine_derivatives_stay_exact() {
        // With ω = 1 the k-th derivative is ±sin or ±cos of the same argument,
        // bit for bit, however large k is.
        let s = sine(0.3, 1.0, 0.25);
        let c = cosine(0.3, 1.0, 0.25);
        for &t in &TS {
            let th = t + 0.25;
            for m in [0, 1, 10, 1000] {
                let k = 4 * m;
                assert_eq!(s.derivative(t, k), 0.3 * th.sin());
                assert_eq!(s.derivative(t, k + 1), 0.3 * th.cos());
                assert_eq!(s.derivative(t, k + 2), 0.3 * -th.sin());
                assert_eq!(s.derivative(t, k + 3), 0.3 * -th.cos());
                assert_eq!(c.derivative(t, k + 1), 0.3 * -th.sin());
                assert_eq!(c.derivative(t, k + 3), 0.3 * th.sin());
            }
        }
        // ω = 0: a constant A sin φ, derivatives zero.
        let flat = sine(2.0, 0.0, 0.5);
        assert_eq!(flat.derivative(3.0, 0), 2.0 * 0.5_f64.sin());
        assert_eq!(flat.derivative(3.0, 1), 0.0);
        assert_range(flat.range(), 2.0 * 0.5_f64.sin(), 2.0 * 0.5_f64.sin());
    }

    #[test]
    fn polynomial_derivatives() {
        // 1 - 2t + 0.5t² + 3t³
        let p = polynomial(vec![1.0, -2.0, 0.5, 3.0]);
        assert_eq!(p.degree(), 3);
        for &t in &TS {
            let expected = [
                1.0 - 2.0 * t + 0.5 * t * t + 3.0 * t * t * t,
                -2.0 + t + 9.0 * t * t,
                1.0 + 18.0 * t,
                18.0,
            ];
            for (k, &e) in expected.iter().enumerate() {
                assert!(close(p.derivative(t, k), e, 1e-14), "k = {k}, t = {t}");
            }
            for k in 4..=10 {
                assert_eq!(p.derivative(t, k), 0.0, "k = {k}, t = {t}");
                assert_eq!(p.derivative(-t, k), 0.0, "k = {k}, t = {}", -t);
            }
        }
        check_finite_differences(&p, "polynomial");
        // Trailing zeros do not raise the degree.
        let q = polynomial([0.0, 0.0, 2.0, 0.0, 0.0]);
        assert_eq!(q.degree(), 2);
        assert_eq!(q.derivative(1.5, 2), 4.0);
        assert_eq!(q.derivative(1.5, 3), 0.0);
        // The empty polynomial is zero.
        let z = polynomial(Vec::new());
        assert_eq!(z.derivative(2.0, 0), 0.0);
        assert_range(z.range(), 0.0, 0.0);
    }

    #[test]
    fn polynomial_range_only_when_constant() {
        assert_eq!(polynomial([0.0, 1.0]).range(), None);
        assert_eq!(polynomial([0.3, 0.0, 1e-300]).range(), None);
        assert_range(polynomial([0.3]).range(), 0.3, 0.3);
        assert_range(polynomial([0.3, 0.0, 0.0]).range(), 0.3, 0.3);
        // A constant polynomial merges with a sine like a constant does.
        assert_range((polynomial([0.1]) + sine(0.2, 1.0, 0.0)).range(), -0.1, 0.3);
    }

    #[test]
    fn combinators_derivatives() {
        let s = sine(0.3, 1.3, 0.2);
        let c = cosine(0.4, 0.6, 0.0);
        let p = polynomial([0.1, 0.0, -0.05]);
        let combo = 2.0 * s + c * -1.5 - p.clone() + -constant(0.1);
        for &t in &TS {
            for k in 0..=5 {
                let e = 2.0 * s.derivative(t, k)
                    - 1.5 * c.derivative(t, k)
                    - p.derivative(t, k)
                    - constant(0.1).derivative(t, k);
                assert!(close(combo.derivative(t, k), e, 1e-15), "k = {k}, t = {t}");
            }
        }
        check_finite_differences(&combo, "combination");
        assert!((s * 2.0) == (2.0 * s));
        assert_eq!((-s).gain, -1.0);
    }

    #[test]
    fn from_fn_derivatives() {
        // y_d = e^{-t/2} sin t would be awkward to differentiate by hand at
        // every order; use e^{-2t}: y_d^(k) = (-2)^k e^{-2t}.
        let f = from_fn(|t: f64, k| (-2.0_f64).powi(k as i32) * (-2.0 * t).exp());
        for &t in &TS {
            assert_eq!(f.derivative(t, 0), (-2.0 * t).exp());
            assert_eq!(f.derivative(t, 3), -8.0 * (-2.0 * t).exp());
        }
        check_finite_differences(&f, "from_fn");
        let text = format!("{:?}", f.with_range(0.0, 1.0).unwrap());
        assert!(
            text.contains("FromFn") && text.contains("(0.0, 1.0)"),
            "{text}"
        );
    }

    #[test]
    fn paper_examples_against_hand_formulas() {
        let (e1, e2) = (ex1(), ex2());
        for &t in &[0.0, 0.5, 1.2, 3.0, 10.0_f64] {
            let (s, c) = (t.sin(), t.cos());
            let h1 = [0.2 + 0.3 * s, 0.3 * c, -0.3 * s, -0.3 * c];
            let h2 = [
                -0.2 + 0.3 * s - 0.5 * c,
                0.3 * c + 0.5 * s,
                -0.3 * s + 0.5 * c,
                -0.3 * c - 0.5 * s,
            ];
            for k in 0..4 {
                assert!(close(e1.derivative(t, k), h1[k], 1e-15), "ex1 k={k} t={t}");
                assert!(close(e2.derivative(t, k), h2[k], 1e-15), "ex2 k={k} t={t}");
            }
        }
        assert_eq!(e1.derivative(0.0, 0), 0.2);
        assert_eq!(e2.derivative(0.0, 0), -0.7);
    }

    #[test]
    fn at_matches_derivative() {
        let e2 = ex2();
        for &t in &TS {
            let r = e2.at::<3>(t);
            assert_eq!(r.yd(), e2.derivative(t, 0));
            for m in 1..=3 {
                assert_eq!(r.derivative(m), Some(e2.derivative(t, m)), "m = {m}");
            }
            assert_eq!(r.derivative(4), None);
        }
        let r0 = ex1().at::<0>(1.0);
        assert_eq!(r0.yd(), 0.2 + 0.3 * 1.0_f64.sin());
        // Through a trait object as well (`at` needs `Self: Sized`, so it is
        // called on the reference, which is itself a `Signal`).
        let dynamic: &dyn Signal = &e2;
        assert_eq!(Signal::at::<2>(&dynamic, 0.4), e2.at::<2>(0.4));
        assert_eq!(dynamic.derivative(0.4, 2), e2.derivative(0.4, 2));
        let boxed: Box<dyn Signal> = Box::new(ex1());
        assert_eq!(boxed.at::<1>(0.4), ex1().at::<1>(0.4));
        assert_eq!(boxed.range(), ex1().range());
    }

    #[test]
    fn elementary_ranges() {
        assert_range(constant(0.4).range(), 0.4, 0.4);
        assert_range(sine(0.3, 2.0, 1.0).range(), -0.3, 0.3);
        assert_range(sine(-0.3, 2.0, 1.0).range(), -0.3, 0.3);
        assert_range(cosine(0.5, 0.1, -2.0).range(), -0.5, 0.5);
        assert_range(ex1().range(), -0.1, 0.5);
        // Negative ω folds into a positive frequency and merges with it:
        // sin(-t) + sin(t) = 0.
        let h = (sine(0.3, -1.0, 0.0) + sine(0.3, 1.0, 0.0))
            .harmonics()
            .unwrap();
        assert!(h.terms().is_empty(), "{h:?}");
        assert_eq!(h.range(), (0.0, 0.0));
    }

    #[test]
    fn same_frequency_sum_has_tight_range() {
        let e2 = ex2();
        let h = e2.harmonics().expect("example 2 has harmonics");
        assert_eq!(h.terms().len(), 1, "{h:?}");
        assert!(close(h.terms()[0].amplitude(), 0.34_f64.sqrt(), 1e-15));
        let r = 0.34_f64.sqrt();
        assert_range(e2.range(), -0.2 - r, -0.2 + r);
        let (lo, hi) = e2.range().unwrap();
        assert!((lo + 0.7831).abs() < 1e-4 && (hi - 0.3831).abs() < 1e-4);
        // Sampled over [0, 20]: inside, and reaching both ends.
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=20_000 {
            let y = e2.derivative(i as f64 * 1e-3, 0);
            assert!(
                lo - 1e-12 <= y && y <= hi + 1e-12,
                "y = {y} outside ({lo}, {hi})"
            );
            min = min.min(y);
            max = max.max(y);
        }
        assert!(min - lo < 1e-3 && hi - max < 1e-3, "sampled ({min}, {max})");
        // The harmonic form evaluates to the same signal.
        for &t in &TS {
            for k in 0..=4 {
                assert!(close(h.derivative(t, k), e2.derivative(t, k), 1e-15));
            }
        }
    }

    #[test]
    fn bounds_for_example_2_beats_naive_sum() {
        let b = ex2().bounds_for(1.0).expect("bounds");
        let r = 0.34_f64.sqrt();
        assert!(close(b.ka(), 1.0 - (0.2 + r), 1e-14), "ka = {}", b.ka());
        assert!(close(b.kb(), 1.0 - (r - 0.2), 1e-14), "kb = {}", b.kb());
        assert!((b.ka() - 0.2169).abs() < 1e-4 && (b.kb() - 0.6169).abs() < 1e-4);
        // Adding the parts' ranges instead gives y_d ∈ [-1, 0.6] and ka = 0.
        let naive = from_fn(|t, k| ex2().derivative(t, k))
            .with_range(-1.0, 0.6)
            .unwrap();
        assert!(matches!(
            naive.bounds_for(1.0),
            Err(ParamError::NotPositive {
                name: "ka = ky - y_lb",
                ..
            })
        ));
        // Example 1 (y_d in [-0.1, 0.5]) with |y| < 0.56: ka = 0.46, kb = 0.06.
        let b1 = ex1().bounds_for(0.56).unwrap();
        assert!(close(b1.ka(), 0.46, 1e-14) && close(b1.kb(), 0.06, 1e-12));
    }

    #[test]
    fn two_frequencies_get_a_conservative_range() {
        let s = constant(0.1) + sine(0.3, 1.0, 0.0) + cosine(0.2, 2.0, 0.7);
        let h = s.harmonics().unwrap();
        assert_eq!(h.terms().len(), 2);
        assert_range(s.range(), -0.4, 0.6);
        let (lo, hi) = s.range().unwrap();
        for i in 0..=20_000 {
            let y = s.derivative(i as f64 * 1e-3, 0);
            assert!(lo <= y && y <= hi, "y = {y}");
        }
    }

    #[test]
    fn bounds_for_unknown_range_errors() {
        let p = polynomial([0.0, 0.1]);
        assert_eq!(
            p.bounds_for(1.0),
            Err(ParamError::NonFinite {
                name: "reference range",
                value: f64::INFINITY
            })
        );
        // A sum with an unknown part has no range either.
        assert_eq!((p.clone() + sine(0.1, 1.0, 0.0)).range(), None);
        assert!((sine(0.1, 1.0, 0.0) + p).bounds_for(1.0).is_err());
        // A range too wide for ky is rejected by Bounds::from_output.
        assert!(sine(2.0, 1.0, 0.0).bounds_for(1.0).is_err());
    }

    #[test]
    fn negative_gain_flips_range() {
        assert_range((ex1() * -2.0).range(), -1.0, 0.2);
        assert_range((-ex1()).range(), -0.5, 0.1);
        assert_range((-0.5 * constant(3.0)).range(), -1.5, -1.5);
        // Without harmonics: the range of a closure signal.
        let f = from_fn(|t: f64, _| t.sin().abs())
            .with_range(0.0, 1.0)
            .unwrap();
        assert_range((f * -3.0).range(), -3.0, 0.0);
        assert_range((f * 3.0).range(), 0.0, 3.0);
        let b = (-ex1()).bounds_for(1.0).unwrap();
        assert!(close(b.ka(), 0.5, 1e-14) && close(b.kb(), 0.9, 1e-14));
    }

    #[test]
    fn from_fn_with_and_without_range() {
        let f = from_fn(|t: f64, k| if k == 0 { 0.1 * t.cos() } else { 0.0 });
        assert_eq!(f.range(), None);
        assert_eq!(f.harmonics(), None);
        assert!(matches!(
            f.bounds_for(1.0),
            Err(ParamError::NonFinite {
                name: "reference range",
                ..
            })
        ));
        let g = f.with_range(-0.1, 0.1).unwrap();
        assert_range(g.range(), -0.1, 0.1);
        let b = g.bounds_for(0.5).unwrap();
        assert!(close(b.ka(), 0.4, 1e-14) && close(b.kb(), 0.4, 1e-14));
        // A sum with a part without harmonics adds the parts' ranges.
        assert_range((g + constant(0.2) + sine(0.1, 3.0, 0.0)).range(), 0.0, 0.4);
        assert_eq!((f + constant(0.2)).range(), None);
    }

    #[test]
    fn from_fn_rejects_bad_ranges() {
        assert!(matches!(
            from_fn(|_, _| 0.0).with_range(1.0, 0.0),
            Err(ParamError::NotPositive {
                name: "range width hi - lo",
                ..
            })
        ));
        assert!(matches!(
            from_fn(|_, _| 0.0).with_range(f64::NAN, 0.0),
            Err(ParamError::NonFinite {
                name: "range lo",
                ..
            })
        ));
        assert!(matches!(
            from_fn(|_, _| 0.0).with_range(0.0, f64::INFINITY),
            Err(ParamError::NonFinite {
                name: "range hi",
                ..
            })
        ));
    }

    #[test]
    fn checked_constructors_name_the_parameter() {
        assert!(matches!(
            Constant::new(f64::NAN),
            Err(ParamError::NonFinite {
                name: "constant",
                ..
            })
        ));
        assert!(matches!(
            Sine::new(f64::INFINITY, 1.0, 0.0),
            Err(ParamError::NonFinite {
                name: "amplitude",
                ..
            })
        ));
        assert!(matches!(
            Sine::new(1.0, f64::NAN, 0.0),
            Err(ParamError::NonFinite { name: "omega", .. })
        ));
        assert!(matches!(
            Cosine::new(1.0, 1.0, f64::NEG_INFINITY),
            Err(ParamError::NonFinite { name: "phase", .. })
        ));
        assert!(matches!(
            Polynomial::try_new(vec![1.0, f64::NAN]),
            Err(ParamError::NonFinite {
                name: "polynomial coefficient",
                ..
            })
        ));
        assert!(matches!(
            Scaled::try_new(f64::NAN, constant(1.0)),
            Err(ParamError::NonFinite { name: "gain", .. })
        ));
        assert_eq!(Sine::new(0.3, 1.0, 0.0), Ok(sine(0.3, 1.0, 0.0)));
        assert_eq!(Cosine::new(0.5, 1.0, 0.0), Ok(cosine(0.5, 1.0, 0.0)));
        assert_eq!(Constant::new(0.2), Ok(constant(0.2)));
        assert!(Polynomial::try_new(vec![1.0, 2.0]).is_ok());
    }

    #[test]
    fn harmonics_capacity_and_canonical_form() {
        // Nine sines of the same frequency merge into one term.
        let mut same = Harmonics::constant(0.0);
        for _ in 0..9 {
            same = same.with_term(1.0, 0.1, 0.0).unwrap();
        }
        assert_eq!(same.terms().len(), 1);
        assert!(close(same.terms()[0].a, 0.9, 1e-15));
        // Nine distinct frequencies overflow.
        let eight = (1..=8).fold(Harmonics::constant(0.0), |h, i| {
            h.with_term(i as f64, 0.1, 0.0).unwrap()
        });
        assert_eq!(eight.terms().len(), Harmonics::CAPACITY);
        assert_eq!(eight.with_term(9.0, 0.1, 0.0), None);
        // An existing frequency still merges when full.
        assert!(eight.with_term(3.0, 0.0, 0.1).is_some());
        // The same overflow through signals: harmonics None, range falls back
        // to the sum of the parts' ranges.
        let s = sine(0.1, 1.0, 0.0)
            + sine(0.1, 2.0, 0.0)
            + sine(0.1, 3.0, 0.0)
            + sine(0.1, 4.0, 0.0)
            + sine(0.1, 5.0, 0.0)
            + sine(0.1, 6.0, 0.0)
            + sine(0.1, 7.0, 0.0)
            + sine(0.1, 8.0, 0.0);
        assert_eq!(s.harmonics().map(|h| h.terms().len()), Some(8));
        let s9 = s + sine(0.1, 9.0, 0.0);
        assert_eq!(s9.harmonics(), None);
        assert_range(s9.range(), -0.9, 0.9);
        // ω = 0 goes to the offset; non-finite input is refused.
        let h = Harmonics::constant(1.0).with_term(0.0, 5.0, 0.5).unwrap();
        assert!(h.terms().is_empty() && h.offset() == 1.5);
        assert_eq!(Harmonics::constant(0.0).with_term(f64::NAN, 1.0, 0.0), None);
        assert_eq!(sine(0.3, f64::INFINITY, 0.0).range(), None);
        assert_eq!((sine(0.3, 1.0, 0.0) * f64::NAN).harmonics(), None);
        // Scaling by zero leaves no term.
        assert!(ex2().harmonics().unwrap().scaled(0.0).terms().is_empty());
    }
}
