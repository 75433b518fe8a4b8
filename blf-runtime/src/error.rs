//! Typed errors: bad parameters ([`ParamError`]), a law that cannot be
//! evaluated at a point ([`ControlError`]) and the union of both ([`Error`]).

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
    /// The input gain g_index(x) is zero or not finite, so the law would divide by it.
    SingularInputGain {
        /// 1-based index i of g_i.
        index: usize,
        /// The value of g_i at the state.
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
            ControlError::SingularInputGain { index, value } => write!(
                f,
                "input gain g{index}(x) = {value} is zero or not finite; the law divides by it"
            ),
            ControlError::NonFiniteResult { quantity } => {
                write!(f, "{quantity} is not finite at this point")
            }
        }
    }
}

impl core::error::Error for ControlError {}

/// Any error of blf: what `?` in a user's `main` converts into.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter was rejected.
    Param(ParamError),
    /// A law could not be evaluated.
    Control(ControlError),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Param(e) => write!(f, "invalid parameter: {e}"),
            Error::Control(e) => write!(f, "control law failed: {e}"),
        }
    }
}

impl core::error::Error for Error {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Error::Param(e) => Some(e),
            Error::Control(e) => Some(e),
        }
    }
}

impl From<ParamError> for Error {
    fn from(e: ParamError) -> Self {
        Error::Param(e)
    }
}

impl From<ControlError> for Error {
    fn from(e: ControlError) -> Self {
        Error::Control(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_the_parameter() {
        let e = ParamError::Gain {
            index: 2,
            value: -1.0,
        };
        assert_eq!(e.to_string(), "gain kappa2 must be finite and > 0, got -1");
        let e: Error = ControlError::OutsideBarrier {
            z1: 0.1,
            ka: 0.46,
            kb: 0.06,
        }
        .into();
        assert!(e.to_string().contains("outside the barrier (-0.46, 0.06)"));
        assert!(core::error::Error::source(&e).is_some());
    }
}
