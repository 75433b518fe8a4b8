//! The union of blf's errors ([`Error`]): what `?` in a user's `main`
//! converts into. It wraps the leaf error kinds ([`ParamError`],
//! [`ControlError`]) and the simulator's and plotter's errors; none of them
//! imports it.

use core::fmt;

use crate::error_kinds::{ControlError, ParamError};

/// Any error of blf: what `?` in a user's `main` converts into, from
/// building a law to simulating, plotting and writing CSV.
///
/// Not `Clone`/`PartialEq`: it can carry an `std::io::Error`. Match on the
/// variant, or keep the specific error (`ParamError`, `ControlError`,
/// `SimError`, …) where one is needed.
///
/// ```
/// use blf_runtime::prelude::*;
/// use blf_runtime::signal::constant;
/// use blf_runtime::sim::{Settings, simulate};
///
/// #[blf_controller]
/// pub mod ex1 {
///     pub fn f1(x1: f64) -> f64 { 0.1 * x1 * x1 }
///     pub fn g1(_x1: f64) -> f64 { 1.0 }
///     pub fn f2(x1: f64, x2: f64) -> f64 { 0.1 * x1 * x2 - 0.2 * x1 }
///     pub fn g2(x1: f64, _x2: f64) -> f64 { 1.0 + x1.powi(2) }
/// }
///
/// fn run() -> Result<(), blf_runtime::Error> {
///     let law = ex1::Unified::new(Gains::new([1.0, 1.0])?, Bounds::new(0.46, 0.06)?);
///     let run = simulate(&ex1::Plant, &law, &constant(0.2), [0.1, 0.0], &Settings::new(2.0, 0.1)?)?;
///     assert_eq!(run.len(), 21);
///     Ok(())
/// }
/// # run().unwrap();
/// ```
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// A parameter was rejected.
    Param(ParamError),
    /// A law could not be evaluated.
    Control(ControlError),
    /// A simulation stopped early or could not start (its partial
    /// trajectory is dropped; keep the `SimFailure` to look at it).
    #[cfg(feature = "sim")]
    Sim(crate::sim::SimError),
    /// A sweep's shard could not be set or read from the environment.
    #[cfg(feature = "sim")]
    Shard(crate::sim::ShardError),
    /// A figure could not be made.
    #[cfg(feature = "plot")]
    Plot(crate::plot::PlotError),
    /// Reading or writing a file (e.g. CSV) failed.
    #[cfg(feature = "std")]
    Io(std::io::Error),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Param(e) => write!(f, "invalid parameter: {e}"),
            Error::Control(e) => write!(f, "control law failed: {e}"),
            #[cfg(feature = "sim")]
            Error::Sim(e) => write!(f, "simulation failed: {e}"),
            #[cfg(feature = "sim")]
            Error::Shard(e) => write!(f, "invalid shard: {e}"),
            #[cfg(feature = "plot")]
            Error::Plot(e) => write!(f, "plot failed: {e}"),
            #[cfg(feature = "std")]
            Error::Io(e) => write!(f, "i/o failed: {e}"),
        }
    }
}

impl core::error::Error for Error {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Error::Param(e) => Some(e),
            Error::Control(e) => Some(e),
            #[cfg(feature = "sim")]
            Error::Sim(e) => Some(e),
            #[cfg(feature = "sim")]
            Error::Shard(e) => Some(e),
            #[cfg(feature = "plot")]
            Error::Plot(e) => Some(e),
            #[cfg(feature = "std")]
            Error::Io(e) => Some(e),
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

#[cfg(feature = "sim")]
impl From<crate::sim::SimError> for Error {
    fn from(e: crate::sim::SimError) -> Self {
        Error::Sim(e)
    }
}

#[cfg(feature = "sim")]
impl From<crate::sim::ShardError> for Error {
    fn from(e: crate::sim::ShardError) -> Self {
        Error::Shard(e)
    }
}

/// What `simulate` returns on failure; the trajectory is dropped.
#[cfg(feature = "sim")]
impl<const N: usize> From<std::boxed::Box<crate::sim::SimFailure<N>>> for Error {
    fn from(f: std::boxed::Box<crate::sim::SimFailure<N>>) -> Self {
        Error::Sim(f.error)
    }
}

/// What `simulate_adaptive` returns on failure; the trajectory is dropped.
#[cfg(feature = "sim")]
impl<const N: usize, const Q: usize> From<std::boxed::Box<crate::sim::AdaptiveFailure<N, Q>>>
    for Error
{
    fn from(f: std::boxed::Box<crate::sim::AdaptiveFailure<N, Q>>) -> Self {
        Error::Sim(f.error)
    }
}

#[cfg(feature = "plot")]
impl From<crate::plot::PlotError> for Error {
    fn from(e: crate::plot::PlotError) -> Self {
        Error::Plot(e)
    }
}

#[cfg(feature = "std")]
impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Error::Io(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `?` carries the simulator's, the plotter's and file errors into
    /// `blf_runtime::Error`.
    #[cfg(feature = "plot")]
    #[test]
    fn question_mark_through_sim_plot_and_io() {
        fn plot() -> Result<(), Error> {
            crate::plot::plot_lines(&[], &crate::plot::PlotOptions::new("t"), "x", "y", "a.png")?;
            Ok(())
        }
        fn io() -> Result<(), Error> {
            std::fs::read("/nonexistent/blf/file")?;
            Ok(())
        }
        fn sim() -> Result<(), Error> {
            crate::sim::Settings::new(-1.0, 0.1)?;
            Ok(())
        }
        assert!(matches!(
            plot(),
            Err(Error::Plot(crate::plot::PlotError::Empty))
        ));
        assert!(matches!(io(), Err(Error::Io(_))));
        let e = sim().unwrap_err();
        assert!(matches!(
            e,
            Error::Sim(crate::sim::SimError::InvalidSetting { name: "t_end", .. })
        ));
        assert!(e.to_string().starts_with("simulation failed"));
        assert!(core::error::Error::source(&e).is_some());
    }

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
