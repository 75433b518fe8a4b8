//! Figures of closed-loop runs, as PNG or SVG, in pure Rust, on plotters'
//! chart API (`ChartBuilder`, `configure_mesh`, `configure_series_labels`).
//!
//! Each figure function takes one or more [`Series`] (labelled runs: designs
//! or initial conditions overlaid in one figure), [`PlotOptions`] and a
//! path; the extension picks the format (`.png` or `.svg`, any case) and
//! missing parent directories are created.
//!
//! * [`plot_tracking_error`] draws z1(t) with the barriers −ka and kb;
//! * [`plot_output`] draws y(t) = x1 against y_d(t), with ±ky;
//! * [`plot_control`] draws u(t) ([`PlotOptions::zoom_u`] keeps an initial
//!   spike from flattening the rest);
//! * [`plot_summary`] draws the three above stacked in one figure;
//! * [`plot_states`] and [`plot_errors`] stack x1..xN and z1..zN;
//! * [`plot_lines`] draws any x–y [`Curve`]s, e.g. V(x) against V(−x);
//! * [`plot_heatmap`] draws one metric over a two-parameter sweep.
//!
//! Text is set in DejaVu Sans, bundled and registered with plotters on
//! first use, so nothing depends on the fonts of the system. Curves use the
//! Okabe–Ito colour-blind-safe palette; PNGs are drawn at three times their
//! size and filtered down (plotters draws aliased lines). Labels may write
//! `_` and `^` for a sub- or superscript (`z_1`, `e^{-t}`): they become
//! Unicode sub/superscripts where Unicode has them (`z₁`, `e⁻ᵗ`) and plain
//! text otherwise (`y_d` → `yd`); a combining tilde becomes `~` (`κ̃1` → `κ~1`).
//! Non-finite samples are skipped: a curve is interrupted there.
//!
//! ```
//! use blf_runtime::plot::{Curve, PlotOptions, plot_lines};
//!
//! let x: Vec<f64> = (0..=100).map(|k| -0.4 + 0.008 * f64::from(k)).collect();
//! let v = x.iter().map(|x| x * x).collect();
//! let w = x.iter().map(|x| 0.5 * x * x).collect();
//! let dir = std::env::temp_dir().join(format!("blf-plot-doc-{}", std::process::id()));
//! let path = dir.join("v.svg");
//! plot_lines(
//!     &[Curve::new("V(x)", x.clone(), v), Curve::new("V(−x)", x, w).dashed()],
//!     &PlotOptions::new("Barrier Lyapunov function"),
//!     "x",
//!     "V",
//!     &path,
//! )?;
//! assert!(std::fs::read_to_string(&path)?.contains("Barrier Lyapunov function"));
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::backend::{BitMapBackend, DrawingBackend, RGBPixel, SVGBackend};
use plotters::chart::ChartBuilder;
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, IntoDrawingArea};
use plotters::element::{EmptyElement, PathElement, Rectangle, Text};
use plotters::series::{DashedLineSeries, LineSeries};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, FontStyle, IntoFont, RGBColor, ShapeStyle, TextStyle};

use crate::{Bounds, Trajectory};

mod heatmap;
pub use heatmap::{HeatMap, plot_heatmap};

/// Why a figure could not be made.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotError {
    /// Nothing to draw: no series or curve, or no finite sample in the
    /// plotted time (or x) window.
    Empty,
    /// The path's extension is neither `.png` nor `.svg`.
    UnsupportedExtension(PathBuf),
    /// Invalid input or options: a size outside 100..=8192 px, a
    /// non-finite or non-positive bound, a `t_max` before the first sample,
    /// curves whose x and y differ in length.
    InvalidInput(String),
    /// The drawing backend or the font failed.
    Backend(String),
    /// Creating a directory or writing the file failed.
    Io(io::Error),
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Empty => f.write_str("nothing to plot: no finite sample"),
            PlotError::UnsupportedExtension(p) => write!(
                f,
                "unsupported figure file {}: the extension must be .png or .svg",
                p.display()
            ),
            PlotError::InvalidInput(m) => write!(f, "invalid plot input: {m}"),
            PlotError::Backend(m) => write!(f, "drawing failed: {m}"),
            PlotError::Io(e) => write!(f, "writing the figure failed: {e}"),
        }
    }
}

impl std::error::Error for PlotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PlotError::Io(e) => Some(e),
            _ => None,
        }
    }
}

impl From<io::Error> for PlotError {
    fn from(e: io::Error) -> Self {
        PlotError::Io(e)
    }
}

fn backend(e: impl fmt::Display) -> PlotError {
    PlotError::Backend(e.to_string())
}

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

/// A curve of [`plot_lines`]: points `(x[k], y[k])`.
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
    /// Height in pixels. Stacked figures ([`plot_summary`], [`plot_states`])
    /// want about 1.5 times the height of a single one.
    pub height: u32,
    /// End of the plotted time window (the x window of [`plot_lines`]);
    /// `None`: the last sample. A small value zooms on an initial peak.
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

/// z1(t) of each series, with dashed, labelled lines at −ka and kb (when set).
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_tracking_error<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |s, o| {
        Ok(vec![error_panel(s, o, 0)?])
    })
}

/// u(t) of each series.
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_control<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |s, o| {
        Ok(vec![control_panel(s, o)])
    })
}

/// y(t) = x1 of each series against the reference y_d(t) (dashed black;
/// one per series if their references differ), with lines at ±ky when set.
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_output<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |s, o| {
        Ok(vec![state_panel(s, o, 0)?])
    })
}

/// Three stacked panels sharing the time axis: y against y_d with ±ky, z1
/// with the barriers, u. The legend is in the top panel.
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_summary<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |s, o| {
        let mut error = error_panel(s, o, 0)?;
        let mut control = control_panel(s, o);
        error.legend = false;
        control.legend = false;
        Ok(vec![state_panel(s, o, 0)?, error, control])
    })
}

/// N stacked panels x1..xN (x1 against y_d, with ±ky).
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_states<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |s, o| {
        (0..N).map(|i| state_panel(s, o, i)).collect()
    })
}

/// N stacked panels z1..zN (z1 with the barriers).
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_errors<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |s, o| {
        (0..N).map(|i| error_panel(s, o, i)).collect()
    })
}

fn time_figure<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: &Path,
    panels: impl FnOnce(&[Series<'_, N>], &PlotOptions) -> Result<Vec<Panel>, PlotError>,
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    let x_range = time_window(series, opts)?;
    let mut panels = panels(series, opts)?;
    if N == 0 || panels.is_empty() {
        return Err(PlotError::Empty);
    }
    for (i, p) in panels.iter_mut().enumerate() {
        p.legend &= i == 0;
    }
    let fig = Figure {
        title: opts.title.clone(),
        x_label: "time t [s]".into(),
        x_range,
        panels,
    };
    render(&fig, opts, format, path)
}

/// Any curves y(x), each in its own colour (solid or dashed), with a
/// legend when there are several. `opts.t_max` ends the x window.
///
/// # Errors
///
/// See [`PlotError`]; [`PlotError::InvalidInput`] also when a curve's `x`
/// and `y` differ in length.
pub fn plot_lines(
    curves: &[Curve],
    opts: &PlotOptions,
    x_label: &str,
    y_label: &str,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let format = Format::of(path)?;
    check_options(opts)?;
    if curves.is_empty() {
        return Err(PlotError::Empty);
    }
    if let Some(c) = curves.iter().find(|c| c.x.len() != c.y.len()) {
        return Err(PlotError::InvalidInput(format!(
            "curve {:?} has {} x and {} y values",
            c.label,
            c.x.len(),
            c.y.len()
        )));
    }
    let (lo, hi) =
        finite_range(curves.iter().flat_map(|c| c.x.iter().copied())).ok_or(PlotError::Empty)?;
    let lines: Vec<Line> = curves
        .iter()
        .enumerate()
        .map(|(i, c)| Line {
            label: c.label.clone(),
            runs: runs(c.x.iter().copied().zip(c.y.iter().copied())),
            color: palette(i),
            dashed: c.dashed || i >= PALETTE.len(),
        })
        .collect();
    let fig = Figure {
        title: opts.title.clone(),
        x_label: x_label.into(),
        x_range: window_end(lo, hi, opts.t_max)?,
        panels: vec![Panel {
            legend: lines.len() > 1,
            lines,
            hlines: Vec::new(),
            y_label: y_label.into(),
            y_range: None,
            note: None,
        }],
    };
    render(&fig, opts, format, path)
}

// ---------------------------------------------------------------------------
// From runs to figure descriptions
// ---------------------------------------------------------------------------

/// Okabe & Ito (2008): blue, vermillion, bluish green, reddish purple,
/// orange, sky blue (yellow left out: too light on white; black is kept
/// for the reference).
const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];
const BLACK: RGBColor = RGBColor(0, 0, 0);
const BOUND: RGBColor = RGBColor(80, 80, 80);
const GRID: RGBColor = RGBColor(225, 225, 225);
const WHITE: RGBColor = RGBColor(255, 255, 255);
const MAX_SIDE: u32 = 8192;

fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A figure: stacked panels sharing the x axis.
struct Figure {
    title: String,
    x_label: String,
    x_range: (f64, f64),
    panels: Vec<Panel>,
}

struct Panel {
    lines: Vec<Line>,
    hlines: Vec<HLine>,
    y_label: String,
    legend: bool,
    /// A y range other than that of the data and the bounds (a zoom).
    y_range: Option<(f64, f64)>,
    /// A remark written in the panel's top left corner.
    note: Option<String>,
}

struct Line {
    label: String,
    /// Polylines in data coordinates, split at non-finite samples.
    runs: Vec<Vec<(f64, f64)>>,
    color: RGBColor,
    dashed: bool,
}

/// A dashed horizontal bound with its label.
struct HLine {
    y: f64,
    label: String,
    upper: bool,
}

fn check_options(opts: &PlotOptions) -> Result<(), PlotError> {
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

/// The plotted time window; checks options and trajectories.
fn time_window<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
) -> Result<(f64, f64), PlotError> {
    check_options(opts)?;
    let (lo, hi) = finite_range(series.iter().flat_map(|s| s.traj.t().iter().copied()))
        .ok_or(PlotError::Empty)?;
    window_end(lo, hi, opts.t_max)
}

fn window_end(lo: f64, hi: f64, t_max: Option<f64>) -> Result<(f64, f64), PlotError> {
    let hi = t_max.unwrap_or(hi);
    if hi < lo {
        return Err(PlotError::InvalidInput(format!(
            "t_max = {hi} lies before the first sample at {lo}"
        )));
    }
    if hi > lo && (hi - lo).is_finite() {
        Ok((lo, hi))
    } else if hi == lo {
        // A single instant: a window around it.
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        Ok((lo - d, hi + d))
    } else {
        Err(PlotError::InvalidInput(format!(
            "the x window [{lo}, {hi}] is too wide"
        )))
    }
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Splits samples into polylines at non-finite points.
fn runs(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            if let Some(r) = out.last_mut() {
                r.push((x, y));
            }
        } else if out.last().is_some_and(|r| !r.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

fn series_lines<const N: usize>(
    series: &[Series<'_, N>],
    value: impl Fn(&Trajectory<N>, usize) -> f64,
) -> Vec<Line> {
    series
        .iter()
        .enumerate()
        .map(|(i, s)| Line {
            label: s.label.clone(),
            runs: runs((0..s.traj.len()).map(|k| (s.traj.t()[k], value(s.traj, k)))),
            color: palette(i),
            dashed: i >= PALETTE.len(),
        })
        .collect()
}

/// Up to 4 significant digits, trailing zeros dropped, Unicode minus.
fn fmt_num(v: f64) -> String {
    let s = if v == 0.0 || !v.is_finite() {
        format!("{v}")
    } else if !(1e-4..1e6).contains(&v.abs()) {
        let s = format!("{v:.3e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.')),
            None => s,
        }
    } else {
        let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    s.replace('-', "\u{2212}")
}

fn with_unit(label: &str, unit: &str) -> String {
    if unit.is_empty() {
        label.to_string()
    } else {
        format!("{label} [{unit}]")
    }
}

fn error_panel<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    i: usize,
) -> Result<Panel, PlotError> {
    if i >= N {
        return Err(PlotError::Empty);
    }
    let lines = series_lines(series, |t, k| t.out()[k].z[i]);
    let mut hlines = Vec::new();
    if i == 0 {
        if let Some(kb) = opts.kb {
            hlines.push(HLine {
                y: kb,
                label: format!("kb = {}", fmt_num(kb)),
                upper: true,
            });
        }
        if let Some(ka) = opts.ka {
            hlines.push(HLine {
                y: -ka,
                label: format!("−ka = {}", fmt_num(-ka)),
                upper: false,
            });
        }
    }
    let name = if i == 0 {
        "tracking error z_1".to_string()
    } else {
        format!("error z_{}", i + 1)
    };
    Ok(Panel {
        legend: lines.len() > 1,
        lines,
        hlines,
        y_label: if i == 0 {
            with_unit(&name, &opts.y_unit)
        } else {
            name
        },
        y_range: None,
        note: None,
    })
}

fn control_panel<const N: usize>(series: &[Series<'_, N>], opts: &PlotOptions) -> Panel {
    let lines = series_lines(series, |t, k| t.out()[k].u);
    let (mut y_range, mut note) = (None, None);
    if opts.zoom_u
        && let Some((t0, t1)) = finite_range(
            lines
                .iter()
                .flat_map(|l| l.runs.iter().flatten().map(|p| p.0)),
        )
    {
        let cut = t0 + 0.05 * (t1 - t0);
        let late = lines
            .iter()
            .flat_map(|l| l.runs.iter().flatten())
            .filter(|p| p.0 >= cut);
        y_range = finite_range(late.map(|p| p.1));
        let peak = lines
            .iter()
            .flat_map(|l| l.runs.iter().flatten())
            .fold((0.0f64, t0), |m, p| {
                if p.1.abs() > m.0.abs() { (p.1, p.0) } else { m }
            });
        if y_range.is_some_and(|(lo, hi)| peak.0 < lo || peak.0 > hi) {
            let (u, t) = (fmt_num(peak.0), fmt_num(peak.1));
            note = Some(format!("zoomed: peak u = {u} at t = {t} is off the scale"));
        }
    }
    Panel {
        legend: lines.len() > 1,
        lines,
        hlines: Vec::new(),
        y_label: with_unit("control input u", &opts.u_unit),
        y_range,
        note,
    }
}

fn state_panel<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    i: usize,
) -> Result<Panel, PlotError> {
    if i >= N {
        return Err(PlotError::Empty);
    }
    let mut lines = series_lines(series, |t, k| t.x()[k][i]);
    let mut hlines = Vec::new();
    if i == 0 {
        // One dashed black y_d if all series follow the same reference, else
        // one per series in its colour.
        let same = series.windows(2).all(|w| {
            w[0].traj.t() == w[1].traj.t()
                && w[0]
                    .traj
                    .reference()
                    .iter()
                    .zip(w[1].traj.reference())
                    .all(|(a, b)| a.yd().to_bits() == b.yd().to_bits())
        });
        let yd = |s: &Series<'_, N>| {
            runs((0..s.traj.len()).map(|k| (s.traj.t()[k], s.traj.reference()[k].yd())))
        };
        for (j, s) in series
            .iter()
            .enumerate()
            .take(if same { 1 } else { series.len() })
        {
            lines.push(Line {
                label: match (same, s.label.is_empty()) {
                    (true, _) | (_, true) => "y_d".into(),
                    _ => format!("y_d ({})", s.label),
                },
                runs: yd(s),
                color: if same { BLACK } else { palette(j) },
                dashed: true,
            });
        }
        if let Some(ky) = opts.ky {
            for (y, upper) in [(ky, true), (-ky, false)] {
                let sign = if upper { "" } else { "−" };
                hlines.push(HLine {
                    y,
                    label: format!("{sign}ky = {}", fmt_num(y)),
                    upper,
                });
            }
        }
    }
    let name = if i == 0 {
        "output y".to_string()
    } else {
        format!("state x_{}", i + 1)
    };
    Ok(Panel {
        legend: lines.len() > 1,
        lines,
        hlines,
        y_label: with_unit(&name, &opts.y_unit),
        y_range: None,
        note: None,
    })
}

// ---------------------------------------------------------------------------
// Text, clipping, rendering
// ---------------------------------------------------------------------------

/// `_x` / `_{xy}` and `^x` / `^{xy}` as Unicode sub/superscripts where every
/// character has one, as plain characters otherwise.
fn plain(label: &str) -> String {
    const SUB: (&str, &str) = ("0123456789+-aeiknxtj", "₀₁₂₃₄₅₆₇₈₉₊₋ₐₑᵢₖₙₓₜⱼ");
    const SUP: (&str, &str) = ("0123456789+-−ntip", "⁰¹²³⁴⁵⁶⁷⁸⁹⁺⁻⁻ⁿᵗⁱᵖ");
    let mut out = String::new();
    let mut chars = label.chars().peekable();
    while let Some(c) = chars.next() {
        let (from, to) = match c {
            '_' => SUB,
            '^' => SUP,
            // The font has no combining marks: κ̃ is written κ~.
            '\u{303}' => {
                out.push('~');
                continue;
            }
            _ => {
                out.push(c);
                continue;
            }
        };
        let group: String = if chars.peek() == Some(&'{') {
            chars.next();
            chars.by_ref().take_while(|&c| c != '}').collect()
        } else {
            chars.next().map(String::from).unwrap_or_default()
        };
        let mapped: Option<String> = group
            .chars()
            .map(|g| {
                from.chars()
                    .position(|f| f == g)
                    .and_then(|k| to.chars().nth(k))
            })
            .collect();
        out.push_str(&mapped.unwrap_or(group));
    }
    out
}

/// The polylines cut to the rectangle (Liang–Barsky per segment): plotters
/// pins points outside the plotting area to its border instead of clipping.
fn clip(
    runs: &[Vec<(f64, f64)>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    for run in runs {
        // Whether the last segment ended inside (the polyline goes on).
        let mut open = false;
        for w in run
            .windows(2)
            .chain(if run.len() == 1 { Some(&run[..]) } else { None })
        {
            let (a, b) = (w[0], *w.last().unwrap_or(&w[0]));
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            let inside = [
                (-dx, a.0 - x0),
                (dx, x1 - a.0),
                (-dy, a.1 - y0),
                (dy, y1 - a.1),
            ]
            .iter()
            .all(|&(p, q)| {
                if p == 0.0 {
                    return q >= 0.0;
                }
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r)
                } else {
                    t1 = t1.min(r)
                }
                t0 <= t1
            });
            if !inside {
                open = false;
                continue;
            }
            let p = |t: f64| (a.0 + t * dx, a.1 + t * dy);
            if !open || t0 > 0.0 {
                out.push(vec![p(t0)]);
            }
            // No repeated point: plotters' thick-line rasterizer draws a
            // spike across the whole image for a zero-length segment.
            if let Some(r) = out.last_mut()
                && r.last() != Some(&p(t1))
            {
                r.push(p(t1));
            }
            open = t1 >= 1.0;
        }
    }
    out.retain(|r| r.len() > 1);
    out
}

/// Drops points closer than 1.5 device pixels (in both directions) to the
/// last one kept: plotters' thick-line rasterizer draws a spike across the
/// whole image for a segment whose ends land on one pixel, and thousands of
/// samples per pixel column only cost time.
fn thin(run: Vec<(f64, f64)>, sx: f64, sy: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(run.len());
    for p in run {
        match out.last() {
            Some(q) if ((p.0 - q.0) * sx).abs() < 1.5 && ((p.1 - q.1) * sy).abs() < 1.5 => {}
            _ => out.push(p),
        }
    }
    out
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Png,
    Svg,
}

impl Format {
    fn of(path: &Path) -> Result<Format, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(PlotError::UnsupportedExtension(path.to_path_buf())),
        }
    }
}

fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Backend(
            "the bundled DejaVu Sans font could not be loaded".into(),
        ))
    }
}

fn render(fig: &Figure, opts: &PlotOptions, format: Format, path: &Path) -> Result<(), PlotError> {
    ensure_font()?;
    let (w, h) = (opts.width, opts.height);
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent)?;
    }
    match format {
        Format::Svg => {
            let mut svg = String::new();
            draw(
                SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area(),
                fig,
                1,
            )?;
            std::fs::write(path, svg)?;
        }
        Format::Png => {
            // Three times the size (less for large figures: the buffer
            // stays below about 150 MB), averaged down.
            let s: u32 = match u64::from(w) * u64::from(h) {
                n if n <= 4 << 20 => 3,
                n if n <= 12 << 20 => 2,
                _ => 1,
            };
            let (bw, bh) = (w * s, h * s);
            let mut big = vec![255u8; 3 * bw as usize * bh as usize];
            {
                let b = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut big, (bw, bh))
                    .map_err(backend)?;
                draw(b.into_drawing_area(), fig, s)?;
            }
            let (wu, s) = (w as usize, s as usize);
            let small: Vec<u8> = (0..3 * wu * h as usize)
                .map(|i| {
                    let (y, x, c) = (i / (3 * wu), (i / 3) % wu, i % 3);
                    let sum: usize = (0..s * s)
                        .map(|d| big[3 * ((y * s + d / s) * wu * s + x * s + d % s) + c] as usize)
                        .sum();
                    ((sum + s * s / 2) / (s * s)) as u8
                })
                .collect();
            // Surface I/O problems as such before the encoder sees them.
            drop(std::fs::File::create(path)?);
            let mut bm = BitMapBackend::new(path, (w, h));
            bm.blit_bitmap((0, 0), (w, h), &small)
                .and_then(|()| bm.present())
                .map_err(backend)?;
        }
    }
    Ok(())
}

/// A legend entry: label, colour, dashed, width in pixels.
type Entry = (String, RGBColor, bool, u32);

/// The legend as rows of entries (a line sample and its label) under the
/// title, where it hides no data.
fn legend_rows<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &Figure,
    style: &TextStyle,
    (sample, gap, max): (u32, u32, u32),
) -> Result<Vec<Vec<Entry>>, PlotError> {
    let mut rows: Vec<Vec<Entry>> = Vec::new();
    let mut used = 0;
    let lines = fig
        .panels
        .iter()
        .filter(|p| p.legend)
        .flat_map(|p| &p.lines);
    for line in lines.filter(|l| !l.label.is_empty()) {
        let text = plain(&line.label);
        let (tw, _) = area.estimate_text_size(&text, style).map_err(backend)?;
        let w = sample + gap + tw;
        if rows.is_empty() || used + w > max {
            rows.push(Vec::new());
            used = 0;
        }
        used += w + 3 * gap;
        if let Some(r) = rows.last_mut() {
            r.push((text, line.color, line.dashed, w));
        }
    }
    Ok(rows)
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    s: u32,
) -> Result<(), PlotError> {
    let px = |v: u32| v * s;
    let font = |size: u32| ("sans-serif", f64::from(px(size))).into_font();
    root.fill(&WHITE).map_err(backend)?;
    let (w, _) = root.dim_in_pixel();
    let legend_style = TextStyle::from(font(19)).pos(Pos::new(HPos::Left, VPos::Center));
    let (sample, gap) = (px(30), px(8));
    let rows = legend_rows(
        &root,
        fig,
        &legend_style,
        (sample, gap, w.saturating_sub(px(60))),
    )?;
    let title = if fig.title.is_empty() { px(6) } else { px(46) };
    let head = title + px(30) * rows.len() as u32;
    let (_, total) = root.dim_in_pixel();
    let need = u64::from(head) + u64::from(px(62)) + u64::from(px(60)) * fig.panels.len() as u64;
    if u64::from(total) < need {
        return Err(PlotError::InvalidInput(format!(
            "a height of {} px is too small for {} panel(s), the title and {} legend row(s): give at least {} px",
            total / s,
            fig.panels.len(),
            rows.len(),
            need.div_ceil(u64::from(s))
        )));
    }
    let (top, area) = root.split_vertically(head);
    if !fig.title.is_empty() {
        let style = TextStyle::from(font(26)).pos(Pos::new(HPos::Center, VPos::Center));
        top.draw_text(&plain(&fig.title), &style, ((w / 2) as i32, px(25) as i32))
            .map_err(backend)?;
    }
    for (r, row) in rows.iter().enumerate() {
        let total: u32 = row.iter().map(|e| e.3).sum::<u32>() + 3 * gap * (row.len() as u32 - 1);
        let mut x = (w.saturating_sub(total) / 2) as i32;
        let y = (title + px(30) * r as u32 + px(14)) as i32;
        for (text, color, dashed, width) in row {
            let style = color.stroke_width(px(2));
            let len = sample as i32;
            let dash = len / 3;
            let segments: Vec<(i32, i32)> = if *dashed {
                vec![(0, dash), (2 * dash, len)]
            } else {
                vec![(0, len)]
            };
            for (a, b) in segments {
                top.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], style))
                    .map_err(backend)?;
            }
            top.draw_text(text, &legend_style, (x + len + gap as i32, y))
                .map_err(backend)?;
            x += (*width + 3 * gap) as i32;
        }
    }
    let n = fig.panels.len() as u32;
    // Equal plotting heights: the last panel also carries the time axis.
    let (_, h) = area.dim_in_pixel();
    let axis = px(62);
    let each = h.saturating_sub(axis) / n;
    let breaks: Vec<u32> = (1..n).map(|k| k * each).collect();
    let parts = area.split_by_breakpoints([] as [u32; 0], breaks);
    let (x0, x1) = fig.x_range;
    for (k, (panel, part)) in fig.panels.iter().zip(&parts).enumerate() {
        let last = k + 1 == fig.panels.len();
        let data = finite_range(
            panel
                .lines
                .iter()
                .flat_map(|l| l.runs.iter().flatten())
                .filter(|p| (x0..=x1).contains(&p.0))
                .map(|p| p.1)
                .chain(panel.hlines.iter().map(|h| h.y)),
        )
        .ok_or(PlotError::Empty)?;
        let (lo, hi) = panel.y_range.unwrap_or(data);
        // Room for the bound labels above and below their lines: a share
        // of the plotting height that holds one line of text.
        let (_, ph) = part.dim_in_pixel();
        let plot_h = ph
            .saturating_sub(px(16) + if last { axis } else { 0 })
            .max(1);
        let share = if panel.hlines.is_empty() {
            0.06
        } else {
            (f64::from(px(28)) / f64::from(plot_h)).clamp(0.09, 0.3)
        };
        let pad = if hi > lo {
            (hi - lo) * share / (1.0 - 2.0 * share)
        } else {
            lo.abs().max(1.0) * 0.1
        };
        let (y0, y1) = (lo - pad, hi + pad);
        if !(y1 - y0).is_finite() {
            // plotters' tick search never ends on an infinite range.
            return Err(PlotError::InvalidInput(format!(
                "the y range [{lo:e}, {hi:e}] of '{}' is too wide to draw",
                panel.y_label
            )));
        }
        let mut chart = ChartBuilder::on(part)
            .margin_top(px(8))
            .margin_bottom(if last { 0 } else { px(8) })
            .margin_right(px(18))
            .margin_left(px(6))
            .x_label_area_size(if last { axis } else { 0 })
            .y_label_area_size(px(100))
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(backend)?;
        // A tick at 0 computed as 5.6e-17 is 0.
        let xtick = |v: &f64| fmt_num(if v.abs() < 1e-9 * (x1 - x0) { 0.0 } else { *v });
        let ytick = |v: &f64| fmt_num(if v.abs() < 1e-9 * (y1 - y0) { 0.0 } else { *v });
        chart
            .configure_mesh()
            .x_labels(9)
            .y_labels(6)
            .max_light_lines(0)
            .x_label_formatter(&xtick)
            .y_label_formatter(&ytick)
            .x_desc(if last {
                plain(&fig.x_label)
            } else {
                String::new()
            })
            .y_desc(plain(&panel.y_label))
            .label_style(font(20))
            .axis_desc_style(font(22))
            .bold_line_style(GRID.stroke_width(s))
            .axis_style(BLACK.stroke_width(s))
            .draw()
            .map_err(backend)?;
        if let Some(note) = &panel.note {
            let text = TextStyle::from(font(17))
                .color(&BOUND)
                .pos(Pos::new(HPos::Left, VPos::Top));
            chart
                .draw_series([EmptyElement::at((x0, y1))
                    + Text::new(plain(note), (px(8) as i32, px(6) as i32), text)])
                .map_err(backend)?;
        }
        // The frame: plotters draws the left and bottom axes only.
        chart
            .draw_series([Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(s))])
            .map_err(backend)?;
        for b in &panel.hlines {
            let style = BOUND.stroke_width(px(1) + s / 2);
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, b.y), (x1, b.y)],
                    px(7),
                    px(5),
                    style,
                ))
                .map_err(backend)?;
            let anchor = Pos::new(HPos::Right, if b.upper { VPos::Bottom } else { VPos::Top });
            let dy = if b.upper {
                -(px(3) as i32)
            } else {
                px(7) as i32
            };
            let text = TextStyle::from(font(18)).color(&BOUND).pos(anchor);
            chart
                .draw_series([EmptyElement::at((x1, b.y))
                    + Text::new(plain(&b.label), (-(px(6) as i32), dy), text)])
                .map_err(backend)?;
        }
        // Device pixels per data unit, for thinning the polylines.
        let (pw, _) = part.dim_in_pixel();
        let sx = f64::from(pw.saturating_sub(px(124)).max(1)) / (x1 - x0);
        let sy = f64::from(plot_h) / (y1 - y0);
        for line in &panel.lines {
            let style: ShapeStyle = line.color.stroke_width(px(2));
            for run in clip(&line.runs, (x0, x1), (y0, y1)) {
                let run = thin(run, sx, sy);
                if line.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(run, px(9), px(6), style))
                        .map_err(backend)?;
                } else if s == 1 {
                    chart
                        .draw_series(LineSeries::new(run, style))
                        .map_err(backend)?;
                } else {
                    // plotters' thick bitmap lines throw spikes across the
                    // image at steep segments: a disc of 1-px lines instead.
                    let area = chart.plotting_area();
                    let (bx, by) = area.get_base_pixel();
                    let pixels: Vec<(i32, i32)> = run
                        .iter()
                        .map(|p| {
                            let (x, y) = area.map_coordinate(p);
                            (x - bx, y - by)
                        })
                        .collect();
                    let flat = area.strip_coord_spec();
                    let r = px(2) as i32 / 2;
                    for dx in -r..=r {
                        for dy in -r..=r {
                            if dx * dx + dy * dy <= r * r {
                                let shifted = pixels.iter().map(|&(x, y)| (x + dx, y + dy));
                                flat.draw(&PathElement::new(
                                    shifted.collect::<Vec<_>>(),
                                    line.color,
                                ))
                                .map_err(backend)?;
                            }
                        }
                    }
                }
            }
        }
    }
    area.present().map_err(backend)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Output, Reference};

    /// N = 2: z1 = a·e^(−t)·cos(ωt), u = −b·e^(−t), y_d = 0.1 + 0.2 sin t.
    fn synthetic(a: f64, omega: f64, b: f64) -> Trajectory<2> {
        let mut traj = Trajectory::new();
        for k in 0..=500 {
            let t = f64::from(k) * 0.01;
            let yd = 0.1 + 0.2 * t.sin();
            let z1 = a * (-t).exp() * (omega * t).cos();
            let u = -b * (-t).exp() * (1.0 + 50.0 * (-20.0 * t).exp());
            let out = Output {
                u,
                z: [z1, 0.5 * z1],
                alpha: [0.2 * t.cos() - z1, u],
                v: z1 * z1,
                v_dot: -2.0 * z1 * z1,
            };
            let r = Reference::new(yd, [0.2 * t.cos(), -0.2 * t.sin()]);
            traj.push(t, [yd + z1, 0.2 * t.cos()], r, out);
        }
        traj
    }

    fn temp_dir(name: &str) -> PathBuf {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        std::env::temp_dir().join(format!("blf-plot-test-{}-{name}-{k}", std::process::id()))
    }

    fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        (be(&bytes[16..20]), be(&bytes[20..24]))
    }

    type PlotFn = fn(&[Series<'_, 2>], &PlotOptions, &Path) -> Result<(), PlotError>;

    fn figures() -> [(&'static str, PlotFn); 6] {
        [
            ("tracking_error", |s, o, p| plot_tracking_error(s, o, p)),
            ("control", |s, o, p| plot_control(s, o, p)),
            ("output", |s, o, p| plot_output(s, o, p)),
            ("summary", |s, o, p| plot_summary(s, o, p)),
            ("states", |s, o, p| plot_states(s, o, p)),
            ("errors", |s, o, p| plot_errors(s, o, p)),
        ]
    }

    #[test]
    fn every_figure_as_png_and_svg() {
        let a = synthetic(0.3, 5.0, 10.0);
        let b = synthetic(-0.2, 3.0, 6.0);
        let series = [Series::new("design A", &a), Series::new("design B", &b)];
        let dir = temp_dir("figures");
        for (name, f) in figures() {
            let (w, h) = if ["summary", "states", "errors"].contains(&name) {
                (900, 1000)
            } else {
                (800, 500)
            };
            let opts = PlotOptions::new(format!("Figure {}", name.replace('_', " ")))
                .barriers(0.4, 0.35)
                .output_bound(0.6)
                .units("rad", "V")
                .zoom_u()
                .size(w, h);
            let png = dir.join(format!("{name}.png"));
            f(&series, &opts, &png).unwrap();
            assert_eq!(png_size(&std::fs::read(&png).unwrap()), (w, h), "{name}");
            let svg_path = dir.join(format!("sub/{name}.svg"));
            f(&series, &opts, &svg_path).unwrap();
            let svg = std::fs::read_to_string(&svg_path).unwrap();
            assert!(
                svg.contains(&format!("width=\"{w}\" height=\"{h}\"")),
                "{name}"
            );
            for text in [opts.title.as_str(), "design A", "design B", "time t [s]"] {
                assert!(svg.contains(text), "{name}: {text}");
            }
        }
        let svg = std::fs::read_to_string(dir.join("sub/summary.svg")).unwrap();
        for text in [
            "output y [rad]",
            "tracking error z₁ [rad]",
            "control input u [V]",
            "zoomed: peak u = −510 at t = 0 is off the scale",
            "kb = 0.35",
            "−ka = −0.4",
            "yd",
        ] {
            assert!(svg.contains(text), "summary: {text}");
        }
        let svg = std::fs::read_to_string(dir.join("sub/states.svg")).unwrap();
        assert!(svg.contains("state x₂ [rad]"));
        let svg = std::fs::read_to_string(dir.join("sub/errors.svg")).unwrap();
        assert!(svg.contains("error z₂"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn plot_lines_png_and_svg() {
        let x: Vec<f64> = (0..=200).map(|k| -0.4 + 0.004 * f64::from(k)).collect();
        let v: Vec<f64> = x.iter().map(|x| x * x / (0.45 - x).max(1e-9)).collect();
        let w: Vec<f64> = x.iter().map(|x| x * x / (0.45 + x).max(1e-9)).collect();
        let curves = [
            Curve::new("V(x)", x.clone(), v),
            Curve::new("V(−x)", x, w).dashed(),
        ];
        let dir = temp_dir("lines");
        let opts = PlotOptions::new("Asymmetry").size(640, 480);
        plot_lines(&curves, &opts, "x", "V", dir.join("v.PNG")).unwrap();
        assert_eq!(
            png_size(&std::fs::read(dir.join("v.PNG")).unwrap()),
            (640, 480)
        );
        plot_lines(&curves, &opts, "x", "V", dir.join("v.svg")).unwrap();
        let svg = std::fs::read_to_string(dir.join("v.svg")).unwrap();
        assert!(svg.contains("Asymmetry") && svg.contains("V(x)") && svg.contains("V(−x)"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn errors() {
        let a = synthetic(0.3, 5.0, 10.0);
        let dir = temp_dir("errors");
        let opts = PlotOptions::default();
        let s = [Series::new("a", &a)];
        for (name, f) in figures() {
            let none: [Series<'_, 2>; 0] = [];
            assert!(
                matches!(f(&none, &opts, &dir.join("e.png")), Err(PlotError::Empty)),
                "{name}"
            );
            let jpg = dir.join("e.jpg");
            assert!(
                matches!(f(&s, &opts, &jpg), Err(PlotError::UnsupportedExtension(p)) if p == jpg)
            );
            assert!(matches!(
                f(&s, &opts, &dir.join("noext")),
                Err(PlotError::UnsupportedExtension(_))
            ));
            let empty = Trajectory::<2>::new();
            assert!(matches!(
                f(&[Series::new("e", &empty)], &opts, &dir.join("e.svg")),
                Err(PlotError::Empty)
            ));
            for bad in [
                opts.clone().size(0, 100),
                opts.clone().size(100, 9000),
                opts.clone().barriers(f64::NAN, 0.1),
                opts.clone().output_bound(-1.0),
                opts.clone().t_max(-1.0),
                opts.clone().size(60, 40),
            ] {
                assert!(
                    matches!(
                        f(&s, &bad, &dir.join("e.svg")),
                        Err(PlotError::InvalidInput(_))
                    ),
                    "{name} {bad:?}"
                );
            }
        }
        assert!(matches!(
            plot_lines(&[], &opts, "x", "y", dir.join("e.svg")),
            Err(PlotError::Empty)
        ));
        let short = [Curve::new("c", vec![0.0, 1.0], vec![1.0])];
        assert!(matches!(
            plot_lines(&short, &opts, "x", "y", dir.join("e.svg")),
            Err(PlotError::InvalidInput(_))
        ));
        // A y range that overflows, a figure too small for its parts: errors,
        // not a hang or a broken layout.
        let wide = [Curve::new("c", vec![0.0, 1.0], vec![0.0, 1.7e308])];
        let r = plot_lines(&wide, &opts, "x", "y", dir.join("w.svg"));
        assert!(matches!(r, Err(PlotError::InvalidInput(_))), "{r:?}");
        let two = [Series::new("a", &a), Series::new("b", &a)];
        let r = plot_summary(
            &two,
            &opts.clone().title("t").size(100, 100),
            dir.join("s.png"),
        );
        assert!(
            matches!(&r, Err(PlotError::InvalidInput(m)) if m.contains("too small")),
            "{r:?}"
        );
        // A directory where the file should go: an I/O error.
        std::fs::create_dir_all(dir.join("taken.png")).unwrap();
        assert!(matches!(
            plot_control(&s, &opts, dir.join("taken.png")),
            Err(PlotError::Io(_))
        ));
        assert!(matches!(
            plot_control(&s, &opts, dir.join("taken.png/x.svg")),
            Ok(())
        ));
        let e = plot_control(&s, &opts, dir.join("x.gif")).unwrap_err();
        assert!(e.to_string().contains(".png or .svg"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn non_finite_samples_are_skipped() {
        let mut a = synthetic(0.3, 5.0, 10.0);
        for k in (10..a.len()).step_by(37) {
            a.out[k].z[0] = f64::NAN;
            a.out[k].u = if k % 2 == 0 {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            };
            a.x[k][0] = f64::NAN;
        }
        a.t[3] = f64::NAN;
        a.out[5].u = 1e300;
        a.out[6].u = -1e300;
        let series = [Series::new("a", &a)];
        let dir = temp_dir("nonfinite");
        for (name, f) in figures() {
            f(
                &series,
                &PlotOptions::default(),
                &dir.join(format!("{name}.png")),
            )
            .unwrap();
        }
        let mut b = synthetic(0.3, 5.0, 10.0);
        for o in &mut b.out {
            o.u = f64::NAN;
        }
        let r = plot_control(
            &[Series::new("b", &b)],
            &PlotOptions::default(),
            dir.join("b.svg"),
        );
        assert!(matches!(r, Err(PlotError::Empty)));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn labels_become_unicode_or_plain_text() {
        assert_eq!(plain("z_1"), "z₁");
        assert_eq!(plain("y_d"), "yd");
        assert_eq!(plain("k_{b1}"), "kb1");
        assert_eq!(plain("e^{-t}"), "e⁻ᵗ");
        assert_eq!(plain("x_{12} and u"), "x₁₂ and u");
        assert_eq!(plain("κ\u{303}_1"), "κ~₁");
        assert_eq!(fmt_num(-0.46), "−0.46");
        assert_eq!(fmt_num(119.157485), "119.2");
        assert_eq!(fmt_num(2.5e-7), "2.5e−7");
    }

    #[test]
    fn clipping_cuts_at_the_frame() {
        let r = vec![vec![(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, 0.5)]];
        let c = clip(&r, (0.0, 2.5), (-1.0, 1.0));
        // Up to y = 1 at x = 0.5, back in at x = 1.5, out at x = 2.5.
        assert_eq!(c.len(), 2, "{c:?}");
        assert_eq!(c[0], vec![(0.0, 0.0), (0.5, 1.0)]);
        assert_eq!(c[1][0], (1.5, 1.0));
        assert!((c[1].last().unwrap().0 - 2.5).abs() < 1e-12);
        assert!(clip(&[vec![(0.0, 5.0), (1.0, 6.0)]], (0.0, 1.0), (0.0, 1.0)).is_empty());
    }
}
