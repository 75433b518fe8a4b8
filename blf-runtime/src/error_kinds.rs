//! The error kinds every module returns: a parameter out of range
//! ([`ParamError`]) and a law that cannot be evaluated at a point
//! ([`ControlError`]). A leaf: it uses nothing of the crate, so the laws,
//! the simulator and the plotter use it, and the union
//! [`Error`](crate::Error) wraps them and theirs in one direction only.

use core::fmt;

/// A controller parameter (gain or bound) that is out of range.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ParamError {
    /// The gain κ_index (1-based) is not finite or not > 0.
    Gain {
        /// 1-based index i of κ_i.
        index: usize,
        /// The rejected value.
        value: f64,
    },
    /// A named parameter is NaN or infinite.
    NonFinite {
        /// The parameter, e.g. `"ka"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A named parameter is finite but not > 0.
    NotPositive {
        /// The parameter, e.g. `"kb = ky - y_ub"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ParamError::Gain { index, value } => {
                write!(f, "gain kappa{index} must be finite and > 0, got {value}")
            }
            ParamError::NonFinite { name, value } => {
                write!(f, "parameter {name} must be finite, got {value}")
            }
            ParamError::NotPositive { name, value } => {
                write!(f, "parameter {name} must be > 0, got {value}")
            }
        }
    }
}

impl core::error::Error for ParamError {}

/// Why a control law could not be evaluated at a point.
///
/// A generated `control` never returns a NaN or an infinity: it returns one
/// of these instead.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ControlError {
    /// The state x_index (1-based) is NaN or infinite.
    NonFiniteState {
        /// 1-based index i of x_i.
        index: usize,
        /// The rejected value.
        value: f64,
    },
    /// The reference derivative y_d^(order) is NaN or infinite.
    NonFiniteReference {
        /// Derivative order m of y_d^(m) (0 is y_d itself).
        order: usize,
        /// The rejected value.
        value: f64,
    },
    /// The tracking error z1 = x1 − y_d is outside the barrier (−ka, kb).
    OutsideBarrier {
        /// The tracking error.
        z1: f64,
        /// Lower barrier distance.
        ka: f64,
        /// Upper barrier distance.
        kb: f64,
    },
    /// The error z_step (step ≥ 2, one of `barrier(...)`) is outside its
    /// barrier (−ka, kb), the bounds of that step.
    OutsideStepBarrier {
        /// 1-based step i of z_i.
        step: usize,
        /// The error z_i = x_i − α_(i−1).
        z: f64,
        /// Lower barrier distance a_i.
        ka: f64,
        /// Upper barrier distance b_i.
        kb: f64,
    },
    /// The input gain g_index(x) is not finite or |g_index(x)| is below the
    /// law's floor g₀ (Assumption 2 of the paper), so the law would divide
    /// by a (nearly) zero g.
    SingularInputGain {
        /// 1-based index i of g_i.
        index: usize,
        /// The value of g_i at the state.
        value: f64,
        /// The law's floor g₀ (`with_g_floor`).
        floor: f64,
    },
    /// A field of the plant's `Params` that the law reads is NaN or
    /// infinite.
    NonFiniteParameter {
        /// The field, e.g. `"mass"`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The estimate θ̂_index (1-based, in `adapt(...)`'s order) given to an
    /// adaptive law is NaN or infinite.
    NonFiniteEstimate {
        /// 1-based index q of θ̂_q.
        index: usize,
        /// The rejected value.
        value: f64,
    },
    /// A law with `time_varying_bounds` was given a reference without z1's
    /// bounds (`Reference::with_bounds`).
    NoMovingBounds,
    /// A moving bound of the reference is not finite and > 0 (order 0), or
    /// one of its derivatives is not finite.
    InvalidMovingBound {
        /// `"ka"` or `"kb"`.
        bound: &'static str,
        /// Derivative order m of the bound's m-th derivative (0: the bound).
        order: usize,
        /// The rejected value.
        value: f64,
    },
    /// An intermediate or final quantity overflowed or became NaN.
    NonFiniteResult {
        /// Which output, e.g. `"alpha2"`, `"u"`, `"v_dot"`.
        quantity: &'static str,
    },
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ControlError::NonFiniteState { index, value } => {
                write!(f, "state x{index} is not finite ({value})")
            }
            ControlError::NonFiniteReference { order, value } => {
                write!(
                    f,
                    "reference derivative yd^({order}) is not finite ({value})"
                )
            }
            ControlError::OutsideBarrier { z1, ka, kb } => write!(
                f,
                "tracking error z1 = {z1} is outside the barrier (-{ka}, {kb})"
            ),
            ControlError::OutsideStepBarrier { step, z, ka, kb } => write!(
                f,
                "error z{step} = {z} is outside its barrier (-{ka}, {kb})"
            ),
            ControlError::SingularInputGain {
                index,
                value,
                floor,
            } => write!(
                f,
                "input gain g{index}(x) = {value} is not finite or below the floor {floor} in magnitude; the law divides by it"
            ),
            ControlError::NonFiniteParameter { name, value } => {
                write!(f, "plant parameter {name} is not finite ({value})")
            }
            ControlError::NonFiniteEstimate { index, value } => {
                write!(
                    f,
                    "parameter estimate theta_hat{index} is not finite ({value})"
                )
            }
            ControlError::NoMovingBounds => write!(
                f,
                "the law has time-varying bounds and the reference carries none (Reference::with_bounds)"
            ),
            ControlError::InvalidMovingBound {
                bound,
                order: 0,
                value,
            } => write!(f, "moving bound {bound} = {value} is not finite and > 0"),
            ControlError::InvalidMovingBound {
                bound,
                order,
                value,
            } => write!(
                f,
                "derivative {order} of the moving bound {bound} is not finite ({value})"
            ),
            ControlError::NonFiniteResult { quantity } => {
                write!(f, "{quantity} is not finite at this point")
            }
        }
    }
}

impl core::error::Error for ControlError {}
