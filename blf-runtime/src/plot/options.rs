//! What a figure is given: the labelled runs ([`Series`]), the curves of
//! [`plot_lines`](super::plot_lines) ([`Curve`]) and the options
//! ([`PlotOptions`]), with the checks of the options.

use super::PlotError;
use crate::{Bounds, Trajectory};

/// One labelled run in a figure.
///
/// ```
/// use blf_runtime::{Trajectory, plot::Series};
/// let traj = Trajectory::<2>::new();
/// let s = Series::new("unified law", &traj);
/// assert_eq!(s.label, "unified law");
/// ```
#[derive(Debug, Clone)]
pub struct Series<'a, const N: usize> {
    /// The legend entry (empty: no legend entry).
    pub label: String,
    /// The samples.
    pub traj: &'a Trajectory<N>,
}

impl<'a, const N: usize> Series<'a, N> {
    /// A series named `label`.
    pub fn new(label: impl Into<String>, traj: &'a Trajectory<N>) -> Self {
        Series {
            label: label.into(),
            traj,
        }
    }
}

/// A curve of [`plot_lines`](super::plot_lines): points `(x[k], y[k])`.
///
/// ```
/// use blf_runtime::plot::Curve;
/// let c = Curve::new("V(−x)", vec![0.0, 1.0], vec![0.0, 2.0]).dashed();
/// assert!(c.dashed);
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Curve {
    /// The legend entry (empty: no legend entry).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates; as many as `x`.
    pub y: Vec<f64>,
    /// Dashed instead of solid.
    pub dashed: bool,
}

impl Curve {
    /// A solid curve.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Curve {
            label: label.into(),
            x,
            y,
            dashed: false,
        }
    }

    /// The same curve, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// Title, bounds, units, size and time window of a figure.
///
/// ```
/// use blf_runtime::{Bounds, plot::PlotOptions};
/// let opts = PlotOptions::new("Example 1")
///     .bounds(&Bounds::new(0.46, 0.06)?)
///     .output_bound(0.56)
///     .units("rad", "V")
///     .zoom_u()
///     .size(1200, 700)
///     .t_max(5.0);
/// assert_eq!((opts.ka, opts.kb, opts.ky), (Some(0.46), Some(0.06), Some(0.56)));
/// assert_eq!((opts.width, opts.height, opts.t_max), (1200, 700, Some(5.0)));
/// assert_eq!((opts.y_unit.as_str(), opts.u_unit.as_str(), opts.zoom_u), ("rad", "V", true));
/// # Ok::<(), blf_runtime::ParamError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Title above the figure; empty: none.
    pub title: String,
    /// Lower barrier distance: a line at z1 = −ka.
    pub ka: Option<f64>,
    /// Upper barrier distance: a line at z1 = kb.
    pub kb: Option<f64>,
    /// Output bound: lines at y = ±ky.
    pub ky: Option<f64>,
    /// Width in pixels (of the PNG; the SVG's nominal width).
    pub width: u32,
    /// Height in pixels. Stacked figures
    /// ([`plot_summary`](super::plot_summary),
    /// [`plot_states`](super::plot_states)) want about 1.5 times the height
    /// of a single one.
    pub height: u32,
    /// End of the plotted time window (the x window of
    /// [`plot_lines`](super::plot_lines)); `None`: the last sample. A small
    /// value zooms on an initial peak.
    pub t_max: Option<f64>,
    /// Unit of the states and of y, z (empty: none shown).
    pub y_unit: String,
    /// Unit of u (empty: none shown).
    pub u_unit: String,
    /// Scale the u axis to the run after its first 5 % (the peak, cut off,
    /// is named in the axis label) instead of to the whole run.
    pub zoom_u: bool,
}

impl Default for PlotOptions {
    /// No title, no bounds, no units, 1000 × 600 px, the whole run.
    fn default() -> Self {
        PlotOptions {
            title: String::new(),
            ka: None,
            kb: None,
            ky: None,
            width: 1000,
            height: 600,
            t_max: None,
            y_unit: String::new(),
            u_unit: String::new(),
            zoom_u: false,
        }
    }
}

impl PlotOptions {
    /// The defaults with a title.
    pub fn new(title: impl Into<String>) -> Self {
        PlotOptions {
            title: title.into(),
            ..PlotOptions::default()
        }
    }

    /// Sets the title.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = title.into();
        self
    }

    /// Sets the barriers −ka and kb of z1.
    pub fn barriers(mut self, ka: f64, kb: f64) -> Self {
        self.ka = Some(ka);
        self.kb = Some(kb);
        self
    }

    /// Sets the barriers from the law's [`Bounds`].
    pub fn bounds(self, bounds: &Bounds) -> Self {
        self.barriers(bounds.ka(), bounds.kb())
    }

    /// Sets the output bound ±ky.
    pub fn output_bound(mut self, ky: f64) -> Self {
        self.ky = Some(ky);
        self
    }

    /// Sets the units of the states (and y, z) and of u, shown on the axes.
    pub fn units(mut self, y: impl Into<String>, u: impl Into<String>) -> Self {
        self.y_unit = y.into();
        self.u_unit = u.into();
        self
    }

    /// Scales the u axis to the run after its first 5 % (see [`PlotOptions::zoom_u`]).
    pub fn zoom_u(mut self) -> Self {
        self.zoom_u = true;
        self
    }

    /// Sets the size in pixels.
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// Ends the time window at `t_max`.
    pub fn t_max(mut self, t_max: f64) -> Self {
        self.t_max = Some(t_max);
        self
    }
}
/// The largest width or height in pixels.
const MAX_SIDE: u32 = 8192;

/// Sizes within 100..=[`MAX_SIDE`] px, bounds finite and > 0, a finite `t_max`.
pub(super) fn check_options(opts: &PlotOptions) -> Result<(), PlotError> {
    for (name, v) in [("width", opts.width), ("height", opts.height)] {
        if !(100..=MAX_SIDE).contains(&v) {
            return Err(PlotError::InvalidInput(format!(
                "the {name} must be within 100..={MAX_SIDE} px, not {v}"
            )));
        }
    }
    for (name, v) in [("ka", opts.ka), ("kb", opts.kb), ("ky", opts.ky)] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            return Err(PlotError::InvalidInput(format!(
                "{name} must be finite and > 0, not {v}"
            )));
        }
    }
    match opts.t_max {
        Some(t) if !t.is_finite() => Err(PlotError::InvalidInput(format!(
            "t_max must be finite, not {t}"
        ))),
        _ => Ok(()),
    }
}
