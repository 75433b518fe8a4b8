//! Figures of closed-loop runs, as PNG or SVG, in pure Rust.
//!
//! Each figure function takes one or more [`Series`] (labelled runs: designs
//! or initial conditions overlaid in one figure), [`PlotOptions`] and a
//! path; the extension picks the format (`.png` or `.svg`, any case) and
//! missing parent directories are created.
//!
//! * [`plot_tracking_error`] draws z1(t) with the barriers −ka and kb;
//! * [`plot_output`] draws y(t) = x1 against y_d(t), with ±ky;
//! * [`plot_control`] draws u(t);
//! * [`plot_summary`] draws the three above stacked in one figure;
//! * [`plot_lines`] draws any x–y [`Curve`]s, e.g. V(x) against V(−x).
//!
//! Text is set in DejaVu Sans, bundled and registered with plotters on
//! first use, so nothing depends on the fonts of the system. Curves use the
//! Okabe–Ito colour-blind-safe palette, at least 2 px wide on PNG; PNGs are
//! rendered at up to three times their size and filtered down
//! (anti-aliasing).
//! SVG text names `DejaVu Sans` first in its font list, which the layout
//! is measured with.
//!
//! Labels, titles and axis names may use `_` and `^` for a subscript or a
//! superscript of one character (`y_d`, `e^t`) or of a braced group
//! (`k_{b1}`, `e^{-t}`); `\_`, `\^` and `\\` stand for the characters
//! themselves.
//!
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
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, IntoDrawingArea};
use plotters::element::{PathElement, Rectangle};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{
    Color, FontDesc, FontFamily, FontStyle, FontTransform, RGBAColor, RGBColor, ShapeStyle,
    TextStyle,
};

use crate::{Bounds, Trajectory};

mod heatmap;
pub use heatmap::{HeatMap, plot_heatmap};

// ---------------------------------------------------------------------------
// Public API
// ---------------------------------------------------------------------------

/// Why a figure could not be made.
#[derive(Debug)]
#[non_exhaustive]
pub enum PlotError {
    /// Nothing to draw: no series or curve, or no finite sample in the
    /// plotted time (or x) window.
    Empty,
    /// The path's extension is neither `.png` nor `.svg`.
    UnsupportedExtension(PathBuf),
    /// Invalid input or options: a size of 0 or above 8192 px, a figure too
    /// small for its labels, a non-finite or non-positive bound, a `t_max`
    /// before the first sample, vectors of different lengths.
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
    /// The legend entry (may use `_` / `^`; empty: no legend entry).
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
    /// The legend entry (may use `_` / `^`; empty: no legend entry).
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

/// Title, bounds, size and time window of a figure.
///
/// ```
/// use blf_runtime::{Bounds, plot::PlotOptions};
/// let opts = PlotOptions::new("Example 1")
///     .bounds(&Bounds::new(0.46, 0.06)?)
///     .output_bound(0.56)
///     .size(1200, 700)
///     .t_max(5.0);
/// assert_eq!((opts.ka, opts.kb, opts.ky), (Some(0.46), Some(0.06), Some(0.56)));
/// assert_eq!((opts.width, opts.height, opts.t_max), (1200, 700, Some(5.0)));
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
    /// Height in pixels. [`plot_summary`] stacks three panels: give it
    /// about 1.5 times the height of a single figure.
    pub height: u32,
    /// End of the plotted time window (the x window of [`plot_lines`]);
    /// `None`: the last sample. A small value zooms on an initial peak.
    pub t_max: Option<f64>,
}

impl Default for PlotOptions {
    /// No title and no bounds, 1000 × 600 px, the whole run.
    fn default() -> Self {
        PlotOptions {
            title: String::new(),
            ka: None,
            kb: None,
            ky: None,
            width: 1000,
            height: 600,
            t_max: None,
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

/// z1(t) of each series, with dashed, labelled lines at −ka and kb (when
/// set) inside the y range.
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_tracking_error<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |series, opts| {
        Ok(vec![error_panel(series, opts)?])
    })
}

/// u(t) of each series (linear scale; to read a sharp initial peak, set
/// [`PlotOptions::t_max`]).
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_control<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |series, _| {
        Ok(vec![control_panel(series)?])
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
    time_figure(series, opts, path.as_ref(), |series, opts| {
        Ok(vec![output_panel(series, opts)?])
    })
}

/// Three stacked panels sharing the time axis: y against y_d with ±ky, z1
/// with the barriers, u. The legend (series and y_d) is in the top panel.
///
/// # Errors
///
/// See [`PlotError`].
pub fn plot_summary<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    time_figure(series, opts, path.as_ref(), |series, opts| {
        let mut error = error_panel(series, opts)?;
        let mut control = control_panel(series)?;
        error.legend = false;
        control.legend = false;
        Ok(vec![output_panel(series, opts)?, error, control])
    })
}

/// A figure over time: format from the path, the shared time window, the
/// panels `panels` builds, rendered.
fn time_figure<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    path: &Path,
    panels: impl FnOnce(&[Series<'_, N>], &PlotOptions) -> Result<Vec<Panel>, PlotError>,
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    let x_range = time_window(series, opts)?;
    let fig = Figure {
        title: opts.title.clone(),
        x_label: TIME_LABEL.into(),
        x_range,
        panels: panels(series, opts)?,
    };
    render(&fig, opts, format, path)
}

/// Any curves y(x), each in its own colour (solid or dashed), with a
/// legend when there are several. `opts.t_max` ends the x window;
/// `ka`, `kb` and `ky` are not used.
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
    for c in curves {
        if c.x.len() != c.y.len() {
            return Err(PlotError::InvalidInput(format!(
                "curve {:?} has {} x and {} y values",
                c.label,
                c.x.len(),
                c.y.len()
            )));
        }
    }
    let (lo, hi) =
        finite_range(curves.iter().flat_map(|c| c.x.iter().copied())).ok_or(PlotError::Empty)?;
    let x_range = window_end(lo, hi, opts.t_max)?;
    let lines = curves
        .iter()
        .enumerate()
        .map(|(i, c)| Line {
            label: c.label.clone(),
            runs: runs(c.x.iter().copied().zip(c.y.iter().copied())),
            color: palette(i),
            dashed: c.dashed || i >= PALETTE.len(),
        })
        .collect::<Vec<_>>();
    let legend = lines.len() > 1;
    let fig = Figure {
        title: opts.title.clone(),
        x_label: x_label.into(),
        x_range,
        panels: vec![Panel {
            lines,
            hlines: Vec::new(),
            y_label: y_label.into(),
            legend,
        }],
    };
    render(&fig, opts, format, path)
}

// ---------------------------------------------------------------------------
// From runs to figure descriptions
// ---------------------------------------------------------------------------

const TIME_LABEL: &str = "time t [s]";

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
const TEXT: RGBColor = RGBColor(0, 0, 0);
const REFERENCE: RGBColor = RGBColor(0, 0, 0);
const BOUND: RGBColor = RGBColor(80, 80, 80);
const GRID: RGBColor = RGBColor(222, 222, 222);
const FRAME: RGBColor = RGBColor(40, 40, 40);
const LEGEND_BORDER: RGBColor = RGBColor(170, 170, 170);
const WHITE: RGBColor = RGBColor(255, 255, 255);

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
    /// Whether to draw a legend of the labelled lines.
    legend: bool,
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
    /// Upper bound (label preferably above it) or lower one.
    upper: bool,
}

fn check_options(opts: &PlotOptions) -> Result<(), PlotError> {
    for (name, v) in [(" width", opts.width), (" height", opts.height)] {
        if v == 0 || v > MAX_SIDE {
            return Err(PlotError::InvalidInput(format!(
                "the{name} must be within 1..={MAX_SIDE} px, not {v}"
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
    if let Some(t) = opts.t_max
        && !t.is_finite()
    {
        return Err(PlotError::InvalidInput(format!(
            "t_max must be finite, not {t}"
        )));
    }
    Ok(())
}

/// The plotted time window; checks options and trajectories.
fn time_window<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
) -> Result<(f64, f64), PlotError> {
    check_options(opts)?;
    if series.is_empty() {
        return Err(PlotError::Empty);
    }
    for s in series {
        let t = s.traj;
        if t.x().len() != t.t().len()
            || t.out().len() != t.t().len()
            || t.reference().len() != t.t().len()
        {
            return Err(PlotError::InvalidInput(format!(
                "series {:?}: {} times, {} states, {} references, {} outputs",
                s.label,
                t.t().len(),
                t.x().len(),
                t.reference().len(),
                t.out().len()
            )));
        }
    }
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
    if hi - lo > 0.0 && (hi - lo).is_finite() {
        Ok((lo, hi))
    } else if hi == lo {
        // A single instant: show a unit window around it.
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
    let mut out = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for (x, y) in points {
        if x.is_finite() && y.is_finite() {
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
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

/// Formats a bound for a label: up to 4 significant digits, Unicode minus.
fn fmt_bound(v: f64) -> String {
    let s = format!("{}", SigDigits(v, 4));
    s.replace('-', "\u{2212}")
}

struct SigDigits(f64, usize);

impl fmt::Display for SigDigits {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let SigDigits(v, digits) = *self;
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{v}");
        }
        let exp = v.abs().log10().floor() as i32;
        if !(-4..6).contains(&exp) {
            let s = format!("{:.*e}", digits.saturating_sub(1), v);
            // Trim zeros of the mantissa: 1.500e3 -> 1.5e3.
            return match s.split_once('e') {
                Some((m, e)) if m.contains('.') => {
                    write!(f, "{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
                }
                _ => f.write_str(&s),
            };
        }
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            f.write_str(s.trim_end_matches('0').trim_end_matches('.'))
        } else {
            f.write_str(&s)
        }
    }
}

fn error_panel<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
) -> Result<Panel, PlotError> {
    if N == 0 {
        return Err(PlotError::Empty);
    }
    let lines = series_lines(series, |t, k| t.out()[k].z[0]);
    let mut hlines = Vec::new();
    if let Some(kb) = opts.kb {
        hlines.push(HLine {
            y: kb,
            label: format!("k_b = {}", fmt_bound(kb)),
            upper: true,
        });
    }
    if let Some(ka) = opts.ka {
        hlines.push(HLine {
            y: -ka,
            label: format!("\u{2212}k_a = {}", fmt_bound(-ka)),
            upper: false,
        });
    }
    Ok(Panel {
        legend: lines.len() > 1,
        lines,
        hlines,
        y_label: "tracking error z_1".into(),
    })
}

fn control_panel<const N: usize>(series: &[Series<'_, N>]) -> Result<Panel, PlotError> {
    let lines = series_lines(series, |t, k| t.out()[k].u);
    Ok(Panel {
        legend: lines.len() > 1,
        lines,
        hlines: Vec::new(),
        y_label: "control input u".into(),
    })
}

fn output_panel<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
) -> Result<Panel, PlotError> {
    if N == 0 {
        return Err(PlotError::Empty);
    }
    let mut lines = series_lines(series, |t, k| t.x()[k][0]);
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
    let yd_runs = |s: &Series<'_, N>| {
        runs((0..s.traj.len()).map(|k| (s.traj.t()[k], s.traj.reference()[k].yd())))
    };
    if same {
        lines.push(Line {
            label: "y_d".into(),
            runs: yd_runs(&series[0]),
            color: REFERENCE,
            dashed: true,
        });
    } else {
        for (i, s) in series.iter().enumerate() {
            lines.push(Line {
                label: if s.label.is_empty() {
                    "y_d".into()
                } else {
                    format!("y_d ({})", s.label)
                },
                runs: yd_runs(s),
                color: palette(i),
                dashed: true,
            });
        }
    }
    let mut hlines = Vec::new();
    if let Some(ky) = opts.ky {
        hlines.push(HLine {
            y: ky,
            label: format!("k_y = {}", fmt_bound(ky)),
            upper: true,
        });
        hlines.push(HLine {
            y: -ky,
            label: format!("\u{2212}k_y = {}", fmt_bound(-ky)),
            upper: false,
        });
    }
    Ok(Panel {
        legend: lines.len() > 1,
        lines,
        hlines,
        y_label: "output y".into(),
    })
}

// ---------------------------------------------------------------------------
// Text: rich labels, metrics of DejaVu Sans
// ---------------------------------------------------------------------------

/// Ascender and descender of DejaVu Sans (of `k` and `g`), per em.
const ASCENT: f64 = 0.76;
const DESCENT: f64 = 0.24;
/// Height of capitals and digits, per em.
const CAP: f64 = 0.73;
/// plotters' ab_glyph size for one em of DejaVu Sans: (ascent − descent of
/// the hhea table) / units per em = (1901 + 483) / 2048.
const AB_GLYPH_SIZE_PER_EM: f64 = 2384.0 / 2048.0;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Script {
    Normal,
    Sub,
    Sup,
}

impl Script {
    fn scale(self) -> f64 {
        match self {
            Script::Normal => 1.0,
            Script::Sub | Script::Sup => 0.72,
        }
    }

    /// Baseline shift downwards, in em of the surrounding text.
    fn shift(self) -> f64 {
        match self {
            Script::Normal => 0.0,
            Script::Sub => 0.2,
            Script::Sup => -0.38,
        }
    }
}

/// A label split into runs of normal, subscript and superscript text.
#[derive(Debug, Clone, PartialEq)]
struct Rich(Vec<(String, Script)>);

impl Rich {
    fn parse(s: &str) -> Rich {
        fn push(segs: &mut Vec<(String, Script)>, text: String, script: Script) {
            if text.is_empty() {
                return;
            }
            match segs.last_mut() {
                Some((t, s)) if *s == script => t.push_str(&text),
                _ => segs.push((text, script)),
            }
        }
        let mut segs = Vec::new();
        let mut cur = String::new();
        let mut chars = s.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '\\' => cur.push(chars.next().unwrap_or('\\')),
                '_' | '^' if chars.peek().is_some() => {
                    let script = if c == '_' { Script::Sub } else { Script::Sup };
                    let mut group = String::new();
                    if chars.peek() == Some(&'{') {
                        chars.next();
                        for n in chars.by_ref() {
                            if n == '}' {
                                break;
                            }
                            group.push(n);
                        }
                    } else if let Some(n) = chars.next() {
                        group.push(n);
                    }
                    push(&mut segs, std::mem::take(&mut cur), Script::Normal);
                    push(&mut segs, group, script);
                }
                _ => cur.push(c),
            }
        }
        push(&mut segs, cur, Script::Normal);
        Rich(segs)
    }

    /// The text without markup.
    #[cfg(test)]
    fn plain(&self) -> String {
        self.0.iter().map(|(t, _)| t.as_str()).collect()
    }

    fn width(&self, em: f64) -> Result<f64, PlotError> {
        self.0
            .iter()
            .try_fold(0.0, |w, (t, s)| Ok(w + text_width(t, em * s.scale())?))
    }

    /// Extent above and below the baseline.
    fn extent(&self, em: f64) -> (f64, f64) {
        let mut up = ASCENT * em;
        let mut down = DESCENT * em;
        for (_, s) in &self.0 {
            up = up.max((ASCENT * s.scale() - s.shift()) * em);
            down = down.max((DESCENT * s.scale() + s.shift()) * em);
        }
        (up, down)
    }
}

/// `em`, or less (down to half) so that `text` is at most `len` long.
fn fit(text: &Rich, em: f64, len: f64) -> Result<f64, PlotError> {
    let w = text.width(em)?;
    Ok(if w > len && w > 0.0 {
        (em * len / w).max(0.5 * em)
    } else {
        em
    })
}

/// Width of `s` in DejaVu Sans at `em` px per em (as ab_glyph lays it out).
fn text_width(s: &str, em: f64) -> Result<f64, PlotError> {
    const REF_EM: f64 = 1000.0;
    if s.is_empty() {
        return Ok(0.0);
    }
    let font = FontDesc::new(
        FontFamily::SansSerif,
        REF_EM * AB_GLYPH_SIZE_PER_EM,
        FontStyle::Normal,
    );
    let (w, _) = font
        .box_size(s)
        .map_err(|e| PlotError::Backend(format!("font: {e}")))?;
    Ok(f64::from(w) * em / REF_EM)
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

// ---------------------------------------------------------------------------
// Geometry
// ---------------------------------------------------------------------------

type Pt = (f64, f64);

#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

impl Rect {
    fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Rect {
        Rect { x0, y0, x1, y1 }
    }

    fn inflate(self, d: f64) -> Rect {
        Rect::new(self.x0 - d, self.y0 - d, self.x1 + d, self.y1 + d)
    }

    fn overlaps(&self, o: &Rect) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }

    fn contains(&self, o: &Rect) -> bool {
        o.x0 >= self.x0 && o.x1 <= self.x1 && o.y0 >= self.y0 && o.y1 <= self.y1
    }

    fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    fn height(&self) -> f64 {
        self.y1 - self.y0
    }
}

/// Liang–Barsky: the part of segment a–b inside `r`.
fn clip(a: Pt, b: Pt, r: &Rect) -> Option<(Pt, Pt)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - r.x0),
        (dx, r.x1 - a.0),
        (-dy, a.1 - r.y0),
        (dy, r.y1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return None;
            }
        }
    }
    Some((
        (a.0 + t0 * dx, a.1 + t0 * dy),
        (a.0 + t1 * dx, a.1 + t1 * dy),
    ))
}

/// Clips a polyline to `r`, splitting it where it leaves.
fn clip_polyline(pts: &[Pt], r: &Rect) -> Vec<Vec<Pt>> {
    let mut out: Vec<Vec<Pt>> = Vec::new();
    let mut cur: Vec<Pt> = Vec::new();
    if pts.len() == 1 {
        let p = pts[0];
        if p.0 >= r.x0 && p.0 <= r.x1 && p.1 >= r.y0 && p.1 <= r.y1 {
            out.push(vec![p]);
        }
        return out;
    }
    for w in pts.windows(2) {
        match clip(w[0], w[1], r) {
            Some((a, b)) => {
                if cur.last() != Some(&a) {
                    if cur.len() > 1 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur.clear();
                    cur.push(a);
                }
                cur.push(b);
            }
            None => {
                if cur.len() > 1 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

/// Drops points closer than `tol` to the last kept one (keeps the ends).
fn simplify(pts: Vec<Pt>, tol: f64) -> Vec<Pt> {
    if pts.len() <= 2 {
        return pts;
    }
    let last = pts[pts.len() - 1];
    let mut out = Vec::with_capacity(pts.len().min(4096));
    for p in pts {
        match out.last() {
            Some(&q) if dist2(p, q) < tol * tol => {}
            _ => out.push(p),
        }
    }
    if out.last() != Some(&last) {
        if out.len() > 1 {
            out.pop();
        }
        out.push(last);
    }
    out
}

fn dist2(a: Pt, b: Pt) -> f64 {
    (a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)
}

/// Cuts a polyline into dashes of `on` px separated by `off` px.
fn dashes(pts: &[Pt], on: f64, off: f64) -> Vec<Vec<Pt>> {
    let mut out = Vec::new();
    let mut cur: Vec<Pt> = Vec::new();
    let mut drawing = true;
    let mut left = on;
    if let Some(&p) = pts.first() {
        cur.push(p);
    }
    for w in pts.windows(2) {
        let (mut a, b) = (w[0], w[1]);
        let mut len = dist2(a, b).sqrt();
        while len > 0.0 {
            let step = left.min(len);
            let t = step / len;
            let p = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            if drawing {
                cur.push(p);
            }
            left -= step;
            len -= step;
            a = p;
            if left <= 1e-9 {
                if drawing {
                    out.push(std::mem::take(&mut cur));
                } else {
                    cur.push(p);
                }
                drawing = !drawing;
                left = if drawing { on } else { off };
            }
        }
    }
    if drawing && cur.len() > 1 {
        out.push(cur);
    }
    out
}

// ---------------------------------------------------------------------------
// Axes and ticks
// ---------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct Axis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
    labels: Vec<String>,
}

impl Axis {
    /// Maps `v` to pixels, `lo` at `p0` and `hi` at `p1`.
    fn map(&self, v: f64, p0: f64, p1: f64) -> f64 {
        p0 + (v - self.lo) / (self.hi - self.lo) * (p1 - p0)
    }
}

/// Round ticks in [lo, hi], about `target` of them, with their labels.
fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, Vec<String>) {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return (Vec::new(), Vec::new());
    }
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let r = raw / mag;
    let m = if r < 1.5 {
        1.0
    } else if r < 2.25 {
        2.0
    } else if r < 3.5 {
        2.5
    } else if r < 7.5 {
        5.0
    } else {
        10.0
    };
    let step = m * mag;
    let first = (lo / step - 1e-9).ceil();
    let mut ticks = Vec::new();
    for k in 0..200 {
        let v = (first + f64::from(k)) * step;
        if v > hi + step * 1e-9 {
            break;
        }
        ticks.push(if v.abs() < step * 1e-9 { 0.0 } else { v });
    }
    let labels = tick_labels(&ticks, step);
    (ticks, labels)
}

fn tick_labels(ticks: &[f64], step: f64) -> Vec<String> {
    let max = ticks.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let minus = |s: String| s.replace('-', "\u{2212}");
    if max >= 1e6 || step < 1e-4 {
        // Scientific notation with the fewest significant digits that
        // tell the ticks apart exactly.
        let label = |v: f64, d: usize| {
            if v == 0.0 {
                "0".to_string()
            } else {
                format!("{}", SigDigits(v, d))
            }
        };
        let exact = |d: usize| {
            ticks.iter().all(|&v| {
                label(v, d)
                    .parse::<f64>()
                    .is_ok_and(|p| (p - v).abs() <= 1e-6 * step)
            })
        };
        let d = (1..=8).find(|&d| exact(d)).unwrap_or(8);
        return ticks.iter().map(|&v| minus(label(v, d))).collect();
    }
    let mut decimals = 0;
    while decimals < 10 {
        let s = step * 10f64.powi(decimals);
        if (s - s.round()).abs() <= 1e-6 * s.max(1.0) {
            break;
        }
        decimals += 1;
    }
    let d = decimals as usize;
    ticks
        .iter()
        .map(|&v| {
            if v == 0.0 {
                "0".into()
            } else {
                minus(format!("{v:.d$}"))
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------
// Layout
// ---------------------------------------------------------------------------

const MAX_SIDE: u32 = 8192;

/// Sizes in pixels of the output, scaled with the figure.
struct Metrics {
    title: f64,
    label: f64,
    tick: f64,
    legend: f64,
    annot: f64,
    margin: f64,
    gap: f64,
    tick_len: f64,
    line: f64,
    bound_line: f64,
    grid: f64,
    frame: f64,
    dash: (f64, f64),
    bound_dash: (f64, f64),
}

impl Metrics {
    fn new(w: f64, h: f64, panels: usize) -> Metrics {
        let h_ref = 600.0 + 200.0 * (panels.max(1) - 1) as f64;
        let f = (w / 1000.0).min(h / h_ref).clamp(0.5, 8.0);
        Metrics {
            title: 24.0 * f,
            label: 21.0 * f,
            tick: 18.5 * f,
            legend: 18.5 * f,
            annot: 17.0 * f,
            margin: 12.0 * f,
            gap: 7.0 * f,
            tick_len: 6.0 * f,
            line: (2.25 * f).max(2.0),
            bound_line: (1.5 * f).max(1.25),
            grid: f.max(1.0),
            frame: (1.1 * f).max(1.0),
            dash: (8.0 * f, 5.0 * f),
            bound_dash: (11.0 * f, 6.0 * f),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LegendMode {
    /// In the plot area, where it hides no curve.
    Inside,
    /// In one row between the title and the (top) plot area.
    Top,
    /// In a column right of the plot area.
    Right,
}

struct Layout {
    frames: Vec<Rect>,
    x: Axis,
    ys: Vec<Axis>,
    /// Baseline and size of the title.
    title_y: f64,
    title_em: f64,
    /// Vertical centre of the legend row (Top mode).
    legend_row_y: f64,
    /// Left edge of the legend column (Right mode).
    legend_col_x: f64,
}

/// The legend's entries of a panel.
fn legend_entries(p: &Panel) -> Vec<&Line> {
    if !p.legend {
        return Vec::new();
    }
    p.lines.iter().filter(|l| !l.label.is_empty()).collect()
}

struct LegendBox {
    w: f64,
    h: f64,
    row: f64,
    pad: f64,
    sample: f64,
    texts: Vec<(Rich, f64)>,
}

fn legend_box(entries: &[&Line], m: &Metrics) -> Result<LegendBox, PlotError> {
    let em = m.legend;
    let texts = entries
        .iter()
        .map(|l| {
            let r = Rich::parse(&l.label);
            let w = r.width(em)?;
            Ok((r, w))
        })
        .collect::<Result<Vec<_>, PlotError>>()?;
    let pad = 0.6 * em;
    let sample = 2.2 * em;
    let row = 1.35 * em;
    let text_w = texts.iter().fold(0.0f64, |a, (_, w)| a.max(*w));
    Ok(LegendBox {
        w: 2.0 * pad + sample + 0.5 * em + text_w,
        h: 0.5 * em + row * texts.len() as f64,
        row,
        pad,
        sample,
        texts,
    })
}

/// Width of a one-row legend.
fn legend_row_width(lb: &LegendBox, m: &Metrics) -> f64 {
    let n = lb.texts.len() as f64;
    lb.texts.iter().map(|(_, w)| w).sum::<f64>()
        + n * (lb.sample + 0.5 * m.legend)
        + (n - 1.0).max(0.0) * 1.5 * m.legend
}

fn layout(
    fig: &Figure,
    m: &Metrics,
    w: f64,
    h: f64,
    mode: LegendMode,
    legend: Option<&LegendBox>,
) -> Result<Layout, PlotError> {
    let too_small = || {
        PlotError::InvalidInput(format!(
            "a figure of {w} × {h} px is too small for its labels"
        ))
    };
    let n = fig.panels.len().max(1);
    let title = Rich::parse(&fig.title);
    let mut top = m.margin;
    let mut title_y = top;
    let title_em = fit(&title, m.title, w - 2.0 * m.margin)?;
    if !fig.title.is_empty() {
        let (up, down) = title.extent(title_em);
        title_y = top + up;
        top += up + down + m.gap;
    }
    let legend_row_y = top + 0.675 * m.legend;
    if mode == LegendMode::Top {
        top += 1.35 * m.legend + m.gap;
    }
    // Room for half of a tick label at the top edge.
    top += 0.5 * CAP * m.tick + 0.5 * m.gap;
    let (xl_up, xl_down) = Rich::parse(&fig.x_label).extent(m.label);
    let bottom = m.tick_len + m.gap + CAP * m.tick + 1.2 * m.gap + xl_up + xl_down + m.margin;
    let panel_gap = 1.3 * m.tick + m.gap;
    let ph = (h - top - bottom - (n - 1) as f64 * panel_gap) / n as f64;
    if ph < 40.0 {
        return Err(too_small());
    }
    let (x_lo, x_hi) = fig.x_range;

    // y axes, and the widest of their labels
    let mut ys = Vec::with_capacity(n);
    let mut tick_w = 0.0f64;
    let mut label_block = 0.0f64;
    for p in &fig.panels {
        let y = y_axis(p, x_lo, x_hi, ph, m)?;
        for l in &y.labels {
            tick_w = tick_w.max(text_width(l, m.tick)?);
        }
        if !p.y_label.is_empty() {
            let (up, down) = Rich::parse(&p.y_label).extent(m.label);
            label_block = label_block.max(up + down + 1.2 * m.gap);
        }
        ys.push(y);
    }
    let left = m.margin + label_block + tick_w + m.gap + m.tick_len;
    let legend_col = match (mode, legend) {
        (LegendMode::Right, Some(lb)) => lb.w + 2.0 * m.gap,
        _ => 0.0,
    };

    // x axis: the last tick label may need room on the right
    let mut right = m.margin + legend_col;
    let mut x = Axis {
        lo: x_lo,
        hi: x_hi,
        ticks: Vec::new(),
        labels: Vec::new(),
    };
    for _ in 0..3 {
        let pw = w - left - right;
        if pw < 60.0 {
            return Err(too_small());
        }
        x = x_axis(x_lo, x_hi, pw, m)?;
        let mut need = m.margin + legend_col;
        if let (Some(&t), Some(l)) = (x.ticks.last(), x.labels.last()) {
            let px = x.map(t, left, left + pw);
            let half = 0.5 * text_width(l, m.tick)?;
            need += (half - (left + pw - px)).max(0.0);
        }
        if need <= right + 0.5 {
            break;
        }
        right = need;
    }
    let pw = w - left - right;
    if pw < 60.0 {
        return Err(too_small());
    }
    let frames = (0..n)
        .map(|i| {
            let y0 = top + i as f64 * (ph + panel_gap);
            Rect::new(
                left.round(),
                y0.round(),
                (left + pw).round(),
                (y0 + ph).round(),
            )
        })
        .collect();
    Ok(Layout {
        frames,
        x,
        ys,
        title_y,
        title_em,
        legend_row_y,
        legend_col_x: w - m.margin - legend.map_or(0.0, |lb| lb.w),
    })
}

fn x_axis(lo: f64, hi: f64, pw: f64, m: &Metrics) -> Result<Axis, PlotError> {
    let mut target = ((pw / (5.5 * m.tick)).round() as usize).clamp(3, 10);
    loop {
        // An end within 1 % of a round tick (a run to 9.99995 s) is taken
        // to that tick.
        let (mut lo, mut hi) = (lo, hi);
        let (ticks, _) = nice_ticks(lo, hi, target);
        if let (Some(&a), Some(&b)) = (ticks.first(), ticks.get(1)) {
            let step = b - a;
            let span = hi - lo;
            let next = ticks[ticks.len() - 1] + step;
            if next - hi < 0.01 * span {
                hi = next;
            }
            let prev = a - step;
            if lo - prev < 0.01 * span {
                lo = prev;
            }
        }
        let (ticks, labels) = nice_ticks(lo, hi, target);
        // Labels must not touch: widest label plus one em per tick step.
        let spacing = if ticks.len() > 1 {
            (ticks[1] - ticks[0]) / (hi - lo) * pw
        } else {
            pw
        };
        let mut widest = 0.0f64;
        for l in &labels {
            widest = widest.max(text_width(l, m.tick)?);
        }
        if widest + m.tick <= spacing || target <= 2 {
            return Ok(Axis {
                lo,
                hi,
                ticks,
                labels,
            });
        }
        target -= 1;
    }
}

fn y_axis(p: &Panel, x_lo: f64, x_hi: f64, ph: f64, m: &Metrics) -> Result<Axis, PlotError> {
    let in_window = p.lines.iter().flat_map(|l| {
        l.runs
            .iter()
            .flatten()
            .filter(|(x, _)| *x >= x_lo && *x <= x_hi)
            .map(|&(_, y)| y)
    });
    let (d_lo, d_hi) = finite_range(in_window).ok_or(PlotError::Empty)?;
    let (mut lo, mut hi) = (d_lo, d_hi);
    for hl in &p.hlines {
        lo = lo.min(hl.y);
        hi = hi.max(hl.y);
    }
    if !(hi - lo).is_finite() {
        return Err(PlotError::InvalidInput(
            "values too large to plot".to_string(),
        ));
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()) {
        let d = if hi == 0.0 { 1.0 } else { 0.1 * hi.abs() };
        lo -= d;
        hi += d;
    }
    // Padding in pixels; where a bound is the extreme, room for its label
    // outside the admissible band.
    let annot_h = {
        let (up, down) = (ASCENT * m.annot, DESCENT * m.annot + 0.2 * m.annot);
        up + down + 1.6 * m.gap
    };
    let base = 0.04 * ph;
    let bound_top = p.hlines.iter().any(|hl| hl.y >= hi && hl.y > d_hi);
    let bound_bottom = p.hlines.iter().any(|hl| hl.y <= lo && hl.y < d_lo);
    let mut pad_top = if bound_top { base.max(annot_h) } else { base };
    let mut pad_bottom = if bound_bottom {
        base.max(annot_h)
    } else {
        base
    };
    if pad_top + pad_bottom > 0.6 * ph {
        let s = 0.6 * ph / (pad_top + pad_bottom);
        pad_top *= s;
        pad_bottom *= s;
    }
    let per_px = (hi - lo) / (ph - pad_top - pad_bottom);
    let (lo, hi) = (lo - pad_bottom * per_px, hi + pad_top * per_px);
    let target = ((ph / (4.2 * m.tick)).round() as usize).clamp(3, 8);
    let (ticks, labels) = nice_ticks(lo, hi, target);
    Ok(Axis {
        lo,
        hi,
        ticks,
        labels,
    })
}

// ---------------------------------------------------------------------------
// Scene: primitives in output pixels
// ---------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct Glyphs {
    text: String,
    /// Start of the baseline.
    x: f64,
    y: f64,
    em: f64,
}

#[derive(Debug, Clone)]
enum Prim {
    Rect(Rect, RGBAColor),
    Path(Vec<Pt>, RGBColor, f64),
    Text {
        glyphs: Vec<Glyphs>,
        /// For a text of one run: the point it is aligned on, so that an
        /// SVG viewer aligns it even with another font.
        anchor: Option<(f64, f64, Align)>,
        rotated: bool,
        color: RGBColor,
        /// Bounding box (for checks).
        #[cfg_attr(not(test), allow(dead_code))]
        bbox: Rect,
    },
}

#[derive(Debug, Clone, Copy)]
enum Align {
    Left,
    Center,
    Right,
}

#[derive(Default)]
struct Scene {
    prims: Vec<Prim>,
}

impl Scene {
    fn rect(&mut self, r: Rect, color: RGBColor) {
        self.prims.push(Prim::Rect(r, color.to_rgba()));
    }

    /// A horizontal line snapped to whole pixels (crisp on PNG).
    fn hline(&mut self, x0: f64, x1: f64, y: f64, width: f64, color: RGBColor) {
        let w = width.round().max(1.0);
        let a = (y - 0.5 * w).round();
        self.rect(Rect::new(x0.round(), a, x1.round(), a + w), color);
    }

    /// A vertical line snapped to whole pixels.
    fn vline(&mut self, x: f64, y0: f64, y1: f64, width: f64, color: RGBColor) {
        let w = width.round().max(1.0);
        let a = (x - 0.5 * w).round();
        self.rect(Rect::new(a, y0.round(), a + w, y1.round()), color);
    }

    fn rect_alpha(&mut self, r: Rect, color: RGBColor, alpha: f64) {
        self.prims.push(Prim::Rect(r, color.mix(alpha)));
    }

    fn path(&mut self, pts: Vec<Pt>, color: RGBColor, width: f64, dash: Option<(f64, f64)>) {
        match dash {
            None => self.prims.push(Prim::Path(pts, color, width)),
            Some((on, off)) => {
                for d in dashes(&pts, on, off) {
                    self.prims.push(Prim::Path(d, color, width));
                }
            }
        }
    }

    /// Lays out `text` with its baseline through `(x, y)`; horizontal text
    /// is aligned on `x`, rotated text (reading upwards) centred on `y`.
    /// Returns the bounding box.
    #[allow(clippy::too_many_arguments)]
    fn text(
        &mut self,
        text: &Rich,
        x: f64,
        y: f64,
        em: f64,
        align: Align,
        rotated: bool,
        color: RGBColor,
    ) -> Result<Rect, PlotError> {
        let w = text.width(em)?;
        let (up, down) = text.extent(em);
        let start = match align {
            Align::Left => 0.0,
            Align::Center => -0.5 * w,
            Align::Right => -w,
        };
        let mut adv = start;
        let mut glyphs = Vec::with_capacity(text.0.len());
        for (t, s) in &text.0 {
            let sem = em * s.scale();
            let shift = s.shift() * em;
            // SVG viewers drop the leading and trailing spaces of a text
            // element (even no-break ones, some): place the run after them.
            let body = t.trim_start_matches(' ');
            adv += text_width(&t[..t.len() - body.len()], sem)?;
            let trimmed = body.trim_end_matches(' ');
            if !trimmed.is_empty() {
                let (gx, gy) = if rotated {
                    (x + shift, y - adv)
                } else {
                    (x + adv, y + shift)
                };
                glyphs.push(Glyphs {
                    text: trimmed.to_string(),
                    x: gx,
                    y: gy,
                    em: sem,
                });
            }
            adv += text_width(body, sem)?;
        }
        let bbox = if rotated {
            Rect::new(x - up, y - start - w, x + down, y - start)
        } else {
            Rect::new(x + start, y - up, x + start + w, y + down)
        };
        let anchor = (glyphs.len() == 1).then_some((x, y, align));
        self.prims.push(Prim::Text {
            glyphs,
            anchor,
            rotated,
            color,
            bbox,
        });
        Ok(bbox)
    }
}

/// A panel's curves in pixels: the strokes and the segments a label must
/// not cover.
struct Obstacles {
    segments: Vec<(Pt, Pt)>,
    boxes: Vec<Rect>,
}

impl Obstacles {
    fn score(&self, r: &Rect) -> usize {
        let hits = self
            .segments
            .iter()
            .filter(|(a, b)| clip(*a, *b, r).is_some())
            .count();
        hits + 1000 * self.boxes.iter().filter(|b| b.overlaps(r)).count()
    }
}

/// Builds the whole figure; in `Inside` mode fails (returns `None`) when a
/// legend cannot be placed without hiding a curve.
fn build(
    fig: &Figure,
    m: &Metrics,
    w: f64,
    h: f64,
    mode: LegendMode,
) -> Result<Option<Scene>, PlotError> {
    // The legend shown outside is the first panel's that has one.
    let legends = fig
        .panels
        .iter()
        .map(|p| {
            let e = legend_entries(p);
            if e.len() > 1 {
                legend_box(&e, m).map(Some)
            } else {
                Ok(None)
            }
        })
        .collect::<Result<Vec<_>, PlotError>>()?;
    let outside = legends.iter().flatten().next();
    let lay = layout(fig, m, w, h, mode, outside)?;
    let mut sc = Scene::default();
    sc.rect(Rect::new(0.0, 0.0, w, h), WHITE);
    let n = fig.panels.len();
    let mut outside_drawn = false;
    for (i, p) in fig.panels.iter().enumerate() {
        let fr = lay.frames[i];
        let ya = &lay.ys[i];
        let xa = &lay.x;
        let to_px = |(x, y): Pt| (xa.map(x, fr.x0, fr.x1), ya.map(y, fr.y1, fr.y0));
        // grid
        for &t in &xa.ticks {
            sc.vline(xa.map(t, fr.x0, fr.x1), fr.y0, fr.y1, m.grid, GRID);
        }
        for &v in &ya.ticks {
            sc.hline(fr.x0, fr.x1, ya.map(v, fr.y1, fr.y0), m.grid, GRID);
        }
        let mut obstacles = Obstacles {
            segments: Vec::new(),
            boxes: Vec::new(),
        };
        // bounds
        for hl in &p.hlines {
            let py = ya.map(hl.y, fr.y1, fr.y0);
            if py >= fr.y0 && py <= fr.y1 {
                sc.path(
                    vec![(fr.x0, py), (fr.x1, py)],
                    BOUND,
                    m.bound_line,
                    Some(m.bound_dash),
                );
                obstacles.segments.push(((fr.x0, py), (fr.x1, py)));
            }
        }
        // curves
        for l in &p.lines {
            for run in &l.runs {
                let px: Vec<Pt> = run.iter().map(|&q| to_px(q)).collect();
                // Pixels of huge values may overflow: split there too.
                for part in runs(px.into_iter()) {
                    for piece in clip_polyline(&part, &fr) {
                        let piece = simplify(piece, 0.3);
                        obstacles
                            .segments
                            .extend(piece.windows(2).map(|s| (s[0], s[1])));
                        if piece.len() == 1 {
                            obstacles.segments.push((piece[0], piece[0]));
                        }
                        sc.path(
                            piece,
                            l.color,
                            m.line,
                            if l.dashed { Some(m.dash) } else { None },
                        );
                    }
                }
            }
        }
        // frame and ticks
        let fw = m.frame.round().max(1.0);
        sc.rect(Rect::new(fr.x0 - fw, fr.y0 - fw, fr.x1 + fw, fr.y0), FRAME);
        sc.rect(Rect::new(fr.x0 - fw, fr.y1, fr.x1 + fw, fr.y1 + fw), FRAME);
        sc.rect(Rect::new(fr.x0 - fw, fr.y0, fr.x0, fr.y1), FRAME);
        sc.rect(Rect::new(fr.x1, fr.y0, fr.x1 + fw, fr.y1), FRAME);
        let last = i + 1 == n;
        for (k, &t) in xa.ticks.iter().enumerate() {
            let px = xa.map(t, fr.x0, fr.x1);
            sc.vline(px, fr.y1, fr.y1 + m.tick_len, fw, FRAME);
            if last {
                sc.text(
                    &Rich::parse(&xa.labels[k]),
                    px,
                    fr.y1 + m.tick_len + m.gap + CAP * m.tick,
                    m.tick,
                    Align::Center,
                    false,
                    TEXT,
                )?;
            }
        }
        for (k, &v) in ya.ticks.iter().enumerate() {
            let py = ya.map(v, fr.y1, fr.y0);
            sc.hline(fr.x0 - m.tick_len, fr.x0, py, fw, FRAME);
            sc.text(
                &Rich::parse(&ya.labels[k]),
                fr.x0 - m.tick_len - m.gap,
                py + 0.5 * CAP * m.tick,
                m.tick,
                Align::Right,
                false,
                TEXT,
            )?;
        }
        if !p.y_label.is_empty() {
            let r = Rich::parse(&p.y_label);
            let (up, _) = r.extent(m.label);
            let em = fit(&r, m.label, fr.height())?;
            sc.text(
                &r,
                m.margin + up,
                0.5 * (fr.y0 + fr.y1),
                em,
                Align::Center,
                true,
                TEXT,
            )?;
        }
        // bound labels, preferably outside the band, where no curve runs
        for hl in &p.hlines {
            let py = ya.map(hl.y, fr.y1, fr.y0);
            if !(py >= fr.y0 && py <= fr.y1) {
                continue;
            }
            let r = Rich::parse(&hl.label);
            let tw = r.width(m.annot)?;
            let (up, down) = r.extent(m.annot);
            let g = 0.6 * m.gap;
            let inset = 0.6 * m.annot;
            let above = py - g - down;
            let below = py + g + up;
            let (first, second) = if hl.upper {
                (above, below)
            } else {
                (below, above)
            };
            let mut best: Option<(usize, f64, f64)> = None;
            for base in [first, second] {
                for x_left in [fr.x1 - inset - tw, fr.x0 + inset] {
                    let b = Rect::new(x_left, base - up, x_left + tw, base + down);
                    if !fr.contains(&b) {
                        continue;
                    }
                    let s = obstacles.score(&b.inflate(0.2 * m.annot));
                    if best.is_none_or(|(bs, _, _)| s < bs) {
                        best = Some((s, x_left, base));
                    }
                }
            }
            let (_, x_left, base) = best.unwrap_or((0, fr.x1 - inset - tw, first));
            let bg = Rect::new(x_left, base - up, x_left + tw, base + down).inflate(0.15 * m.annot);
            sc.rect_alpha(bg, WHITE, 0.85);
            let b = sc.text(&r, x_left, base, m.annot, Align::Left, false, TEXT)?;
            obstacles.boxes.push(b);
        }
        // legend
        if let Some(lb) = &legends[i] {
            let entries = legend_entries(p);
            match mode {
                LegendMode::Inside => {
                    let inset = 0.6 * m.legend;
                    let (left, right) = (fr.x0 + inset, fr.x1 - inset - lb.w);
                    let center = 0.5 * (fr.x0 + fr.x1 - lb.w);
                    let (top, bottom) = (fr.y0 + inset, fr.y1 - inset - lb.h);
                    let middle = 0.5 * (fr.y0 + fr.y1 - lb.h);
                    // Corners first (also those between a bound and the
                    // frame's edge), then the middles of the edges.
                    let mut rows = vec![top, bottom];
                    for hl in &p.hlines {
                        let py = ya.map(hl.y, fr.y1, fr.y0);
                        rows.push(py + inset);
                        rows.push(py - inset - lb.h);
                    }
                    let mut cands: Vec<(f64, f64)> = Vec::new();
                    for &y0 in &rows {
                        cands.push((right, y0));
                        cands.push((left, y0));
                    }
                    cands.extend(rows.iter().map(|&y0| (center, y0)));
                    cands.extend([(right, middle), (left, middle), (center, middle)]);
                    let mut best: Option<(usize, f64, f64)> = None;
                    for (x0, y0) in cands {
                        let b = Rect::new(x0, y0, x0 + lb.w, y0 + lb.h);
                        if !fr.contains(&b) {
                            continue;
                        }
                        let s = obstacles.score(&b.inflate(0.4 * m.legend));
                        if best.is_none_or(|(bs, _, _)| s < bs) {
                            best = Some((s, x0, y0));
                        }
                    }
                    match best {
                        Some((0, x0, y0)) => legend_inside(&mut sc, lb, &entries, x0, y0, m)?,
                        _ => return Ok(None),
                    }
                }
                LegendMode::Top if !outside_drawn => {
                    let cx = 0.5 * (fr.x0 + fr.x1);
                    legend_row(&mut sc, lb, &entries, cx, lay.legend_row_y, m)?;
                    outside_drawn = true;
                }
                LegendMode::Right if !outside_drawn => {
                    legend_inside(&mut sc, lb, &entries, lay.legend_col_x, fr.y0, m)?;
                    outside_drawn = true;
                }
                _ => {}
            }
        }
    }
    // x label and title
    if let (Some(first), Some(last)) = (lay.frames.first(), lay.frames.last()) {
        let cx = 0.5 * (first.x0 + first.x1);
        if !fig.x_label.is_empty() {
            let r = Rich::parse(&fig.x_label);
            let (up, _) = r.extent(m.label);
            let y = last.y1 + m.tick_len + m.gap + CAP * m.tick + 1.2 * m.gap + up;
            sc.text(&r, cx, y, m.label, Align::Center, false, TEXT)?;
        }
        if !fig.title.is_empty() {
            // Centred over the plot, but whole on the canvas.
            let r = Rich::parse(&fig.title);
            let half = 0.5 * r.width(lay.title_em)?;
            let cx = cx.min(w - m.margin - half).max(m.margin + half);
            sc.text(
                &r,
                cx,
                lay.title_y,
                lay.title_em,
                Align::Center,
                false,
                TEXT,
            )?;
        }
    }
    Ok(Some(sc))
}

/// A boxed legend with its top-left corner at (x0, y0).
fn legend_inside(
    sc: &mut Scene,
    lb: &LegendBox,
    entries: &[&Line],
    x0: f64,
    y0: f64,
    m: &Metrics,
) -> Result<(), PlotError> {
    let b = Rect::new(x0, y0, x0 + lb.w, y0 + lb.h);
    let bw = (0.8 * m.frame).max(1.0);
    sc.rect(b, LEGEND_BORDER);
    sc.rect(b.inflate(-bw), WHITE);
    for (k, (line, (text, _))) in entries.iter().zip(&lb.texts).enumerate() {
        let cy = y0 + 0.25 * m.legend + (k as f64 + 0.5) * lb.row;
        let sx = x0 + lb.pad;
        sample(sc, line, sx, sx + lb.sample, cy, m);
        sc.text(
            text,
            sx + lb.sample + 0.5 * m.legend,
            cy + 0.5 * CAP * m.legend,
            m.legend,
            Align::Left,
            false,
            TEXT,
        )?;
    }
    Ok(())
}

/// A legend in one row centred on (cx, cy), without a box.
fn legend_row(
    sc: &mut Scene,
    lb: &LegendBox,
    entries: &[&Line],
    cx: f64,
    cy: f64,
    m: &Metrics,
) -> Result<(), PlotError> {
    let mut x = cx - 0.5 * legend_row_width(lb, m);
    for (line, (text, w)) in entries.iter().zip(&lb.texts) {
        sample(sc, line, x, x + lb.sample, cy, m);
        x += lb.sample + 0.5 * m.legend;
        sc.text(
            text,
            x,
            cy + 0.5 * CAP * m.legend,
            m.legend,
            Align::Left,
            false,
            TEXT,
        )?;
        x += w + 1.5 * m.legend;
    }
    Ok(())
}

/// A legend's sample of `line`, from x0 to x1 at height y.
fn sample(sc: &mut Scene, line: &Line, x0: f64, x1: f64, y: f64, m: &Metrics) {
    let dash = line.dashed.then_some(m.dash);
    sc.path(vec![(x0, y), (x1, y)], line.color, m.line, dash);
}

/// The scene of a figure: legends inside if possible, else in a row above
/// the plot if it fits, else in a column on the right.
fn scene(fig: &Figure, w: f64, h: f64) -> Result<Scene, PlotError> {
    let m = Metrics::new(w, h, fig.panels.len());
    if let Some(sc) = build(fig, &m, w, h, LegendMode::Inside)? {
        return Ok(sc);
    }
    let lay = layout(fig, &m, w, h, LegendMode::Top, None)?;
    let fits = fig.panels.iter().zip(&lay.frames).all(|(p, fr)| {
        let e = legend_entries(p);
        e.len() < 2 || legend_box(&e, &m).is_ok_and(|lb| legend_row_width(&lb, &m) <= fr.width())
    });
    let mode = if fits {
        LegendMode::Top
    } else {
        LegendMode::Right
    };
    build(fig, &m, w, h, mode)?.ok_or_else(|| PlotError::Backend("legend placement failed".into()))
}

// ---------------------------------------------------------------------------
// Output
// ---------------------------------------------------------------------------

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

/// Supersampling of PNGs: 3 × 3, or less for large images, so that the
/// buffer stays below about 128 MB.
fn png_scale(w: u32, h: u32) -> u32 {
    let px = u64::from(w) * u64::from(h) * 3;
    [3u32, 2]
        .into_iter()
        .find(|&s| px * u64::from(s * s) <= 128 << 20)
        .unwrap_or(1)
}
/// Resolution of SVG coordinates: 1/4 px.
const SVG_SCALE: u32 = 4;

fn render(fig: &Figure, opts: &PlotOptions, format: Format, path: &Path) -> Result<(), PlotError> {
    ensure_font()?;
    let (w, h) = (opts.width, opts.height);
    let sc = scene(fig, f64::from(w), f64::from(h))?;
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent)?;
    }
    match format {
        Format::Svg => {
            let svg = render_svg(&sc, w, h)?;
            std::fs::write(path, svg)?;
        }
        Format::Png => {
            let rgb = render_rgb(&sc, w, h)?;
            // Surface I/O problems as such before the encoder sees them.
            drop(std::fs::File::create(path)?);
            let mut bm = BitMapBackend::new(path, (w, h));
            bm.blit_bitmap((0, 0), (w, h), &rgb)
                .and_then(|()| bm.present())
                .map_err(|e| PlotError::Backend(e.to_string()))?;
        }
    }
    Ok(())
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Bitmap,
    Svg,
}

fn render_svg(sc: &Scene, w: u32, h: u32) -> Result<String, PlotError> {
    let s = SVG_SCALE;
    let mut buf = String::new();
    {
        let area = SVGBackend::with_string(&mut buf, (w * s, h * s)).into_drawing_area();
        replay(&area, sc, f64::from(s), Kind::Svg)?;
        area.present()
            .map_err(|e| PlotError::Backend(e.to_string()))?;
    }
    // Nominal size in pixels, the drawing in quarter pixels; the font the
    // layout was measured with; round joins.
    let buf = buf.replacen(
        &format!("width=\"{}\" height=\"{}\"", w * s, h * s),
        &format!("width=\"{w}\" height=\"{h}\""),
        1,
    );
    let buf = buf.replace(
        "font-family=\"sans-serif\"",
        "font-family=\"DejaVu Sans, Bitstream Vera Sans, Verdana, sans-serif\"",
    );
    Ok(buf.replace(
        "<polyline fill=\"none\"",
        "<polyline fill=\"none\" stroke-linecap=\"round\" stroke-linejoin=\"round\"",
    ))
}

/// Renders at [`png_scale`] times the size and filters down: RGB bytes.
fn render_rgb(sc: &Scene, w: u32, h: u32) -> Result<Vec<u8>, PlotError> {
    let s = png_scale(w, h);
    let (bw, bh) = (w * s, h * s);
    let mut big = vec![255u8; 3 * bw as usize * bh as usize];
    {
        let backend = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut big, (bw, bh))
            .map_err(|e| PlotError::Backend(e.to_string()))?;
        let area = backend.into_drawing_area();
        replay(&area, sc, f64::from(s), Kind::Bitmap)?;
        area.present()
            .map_err(|e| PlotError::Backend(e.to_string()))?;
    }
    let (w, h, s) = (w as usize, h as usize, s as usize);
    let bw = bw as usize;
    let mut small = vec![0u8; 3 * w * h];
    let n = (s * s) as u32;
    for y in 0..h {
        for x in 0..w {
            let mut acc = [0u32; 3];
            for dy in 0..s {
                let row = (y * s + dy) * bw;
                for dx in 0..s {
                    let i = 3 * (row + x * s + dx);
                    acc[0] += u32::from(big[i]);
                    acc[1] += u32::from(big[i + 1]);
                    acc[2] += u32::from(big[i + 2]);
                }
            }
            let o = 3 * (y * w + x);
            for c in 0..3 {
                small[o + c] = ((acc[c] + n / 2) / n) as u8;
            }
        }
    }
    Ok(small)
}

fn replay<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    sc: &Scene,
    s: f64,
    kind: Kind,
) -> Result<(), PlotError> {
    let err = |e: plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| {
        PlotError::Backend(e.to_string())
    };
    let (dw, dh) = area.dim_in_pixel();
    let px = |v: f64| (v * s).round() as i32;
    for p in &sc.prims {
        match p {
            Prim::Rect(r, c) => {
                let (x0, y0, x1, y1) = (px(r.x0), px(r.y0), px(r.x1), px(r.y1));
                let (x1, y1) = (x1.max(x0 + 1), y1.max(y0 + 1));
                area.draw(&Rectangle::new([(x0, y0), (x1, y1)], c.filled()))
                    .map_err(err)?;
            }
            Prim::Path(pts, c, width) => match kind {
                Kind::Svg => {
                    let pts: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| (px(x), px(y))).collect();
                    let sw = (width * s).round().max(1.0) as u32;
                    let style = ShapeStyle::from(c).stroke_width(sw);
                    area.draw(&PathElement::new(pts, style)).map_err(err)?;
                }
                Kind::Bitmap => {
                    let r = 0.5 * width * s;
                    let dev: Vec<Pt> = pts.iter().map(|&(x, y)| (x * s, y * s)).collect();
                    if dev.len() == 1 {
                        capsule(area, dev[0], dev[0], r, c, (dw, dh)).map_err(err)?;
                    }
                    for seg in dev.windows(2) {
                        capsule(area, seg[0], seg[1], r, c, (dw, dh)).map_err(err)?;
                    }
                }
            },
            Prim::Text {
                glyphs,
                anchor,
                rotated,
                color,
                ..
            } => {
                // plotters places the top-left corner of the layout box; its
                // baseline lies size/2 below (ab_glyph) or 0.76 em (SVG).
                let (size_per_em, base_per_em) = match kind {
                    Kind::Bitmap => (AB_GLYPH_SIZE_PER_EM, 0.5 * AB_GLYPH_SIZE_PER_EM),
                    Kind::Svg => (1.24, 0.76),
                };
                for g in glyphs {
                    let off = g.em * base_per_em;
                    let (gx, gy, h_pos) = match anchor {
                        Some((ax, ay, Align::Center)) => (*ax, *ay, HPos::Center),
                        Some((ax, ay, Align::Right)) => (*ax, *ay, HPos::Right),
                        _ => (g.x, g.y, HPos::Left),
                    };
                    let (x, y) = if *rotated {
                        (gx - off, gy)
                    } else {
                        (gx, gy - off)
                    };
                    let font = FontDesc::new(
                        FontFamily::SansSerif,
                        g.em * size_per_em * s,
                        FontStyle::Normal,
                    );
                    let style = TextStyle::from(font)
                        .color(color)
                        .pos(Pos::new(h_pos, VPos::Top))
                        .transform(if *rotated {
                            FontTransform::Rotate270
                        } else {
                            FontTransform::None
                        });
                    area.draw_text(&g.text, &style, (px(x), px(y)))
                        .map_err(err)?;
                }
            }
        }
    }
    Ok(())
}

/// Fills the pixels whose centres lie within `r` of the segment a–b.
fn capsule<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    a: Pt,
    b: Pt,
    r: f64,
    color: &RGBColor,
    (w, h): (u32, u32),
) -> Result<(), plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>> {
    let clamp_x = |v: f64| v.clamp(0.0, f64::from(w) - 1.0) as i32;
    let clamp_y = |v: f64| v.clamp(0.0, f64::from(h) - 1.0) as i32;
    let (x0, x1) = (
        clamp_x((a.0.min(b.0) - r).floor()),
        clamp_x((a.0.max(b.0) + r).ceil()),
    );
    let (y0, y1) = (
        clamp_y((a.1.min(b.1) - r).floor()),
        clamp_y((a.1.max(b.1) + r).ceil()),
    );
    let d = (b.0 - a.0, b.1 - a.1);
    let l2 = d.0 * d.0 + d.1 * d.1;
    let r2 = r * r;
    for py in y0..=y1 {
        let cy = f64::from(py) + 0.5;
        for px in x0..=x1 {
            let cx = f64::from(px) + 0.5;
            let t = if l2 > 0.0 {
                (((cx - a.0) * d.0 + (cy - a.1) * d.1) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = (a.0 + t * d.0, a.1 + t * d.1);
            if dist2((cx, cy), q) <= r2 {
                area.draw_pixel((px, py), color)?;
            }
        }
    }
    Ok(())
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
            let u = -b * (-t).exp();
            let out = Output {
                u,
                z: [z1, 0.5 * z1],
                alpha: [0.2 * t.cos() - z1, u],
                v: z1 * z1,
                v_dot: -2.0 * z1 * z1,
            };
            traj.push(
                t,
                [yd + z1, 0.2 * t.cos()],
                Reference::new(yd, [0.2 * t.cos(), -0.2 * t.sin()]),
                out,
            );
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
        assert!(bytes.len() > 24);
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&bytes[12..16], b"IHDR");
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        (be(&bytes[16..20]), be(&bytes[20..24]))
    }

    type PlotFn = fn(&[Series<'_, 2>], &PlotOptions, &Path) -> Result<(), PlotError>;

    fn figures() -> [(&'static str, PlotFn); 4] {
        [
            ("tracking_error", |s, o, p| plot_tracking_error(s, o, p)),
            ("control", |s, o, p| plot_control(s, o, p)),
            ("output", |s, o, p| plot_output(s, o, p)),
            ("summary", |s, o, p| plot_summary(s, o, p)),
        ]
    }

    #[test]
    fn every_figure_as_png_and_svg() {
        let a = synthetic(0.3, 5.0, 10.0);
        let b = synthetic(-0.2, 3.0, 6.0);
        let series = [Series::new("design A", &a), Series::new("design B", &b)];
        let dir = temp_dir("figures");
        for (name, f) in figures() {
            let (w, h) = if name == "summary" {
                (900, 1000)
            } else {
                (800, 500)
            };
            let opts = PlotOptions::new(format!("Figure {}", name.replace('_', " ")))
                .barriers(0.4, 0.35)
                .output_bound(0.6)
                .size(w, h);
            let png = dir.join(format!("{name}.png"));
            f(&series, &opts, &png).unwrap();
            assert_eq!(png_size(&std::fs::read(&png).unwrap()), (w, h), "{name}");
            let svg_path = dir.join(format!("sub/{name}.svg"));
            f(&series, &opts, &svg_path).unwrap();
            let svg = std::fs::read_to_string(&svg_path).unwrap();
            assert!(svg.starts_with("<svg"), "{name}");
            assert!(
                svg.contains(&format!("width=\"{w}\" height=\"{h}\"")),
                "{name}"
            );
            assert!(svg.contains(&opts.title), "{name}");
            assert!(svg.contains("design A"), "{name}");
            assert!(svg.contains("design B"), "{name}");
        }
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
        plot_lines(&curves, &opts, "x", "V", dir.join("v.png")).unwrap();
        assert_eq!(
            png_size(&std::fs::read(dir.join("v.png")).unwrap()),
            (640, 480)
        );
        plot_lines(&curves, &opts, "x", "V", dir.join("v.SVG")).unwrap();
        plot_lines(&curves, &opts, "x", "V", dir.join("upper.PNG")).unwrap();
        assert_eq!(
            png_size(&std::fs::read(dir.join("upper.PNG")).unwrap()),
            (640, 480)
        );
        let svg = std::fs::read_to_string(dir.join("v.SVG")).unwrap();
        assert!(svg.contains("Asymmetry") && svg.contains("V(x)") && svg.contains("V(−x)"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn errors() {
        let a = synthetic(0.3, 5.0, 10.0);
        let dir = temp_dir("errors");
        let opts = PlotOptions::default();
        for (name, f) in figures() {
            let none: [Series<'_, 2>; 0] = [];
            assert!(
                matches!(f(&none, &opts, &dir.join("e.png")), Err(PlotError::Empty)),
                "{name}"
            );
            let s = [Series::new("a", &a)];
            let jpg = dir.join("e.jpg");
            assert!(
                matches!(f(&s, &opts, &jpg), Err(PlotError::UnsupportedExtension(p)) if p == jpg),
                "{name}"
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
        assert!(matches!(
            plot_lines(
                &[Curve::new("c", vec![0.0, 1.0], vec![1.0])],
                &opts,
                "x",
                "y",
                dir.join("e.svg")
            ),
            Err(PlotError::InvalidInput(_))
        ));
        // A directory where the file should go: an I/O error.
        std::fs::create_dir_all(dir.join("taken.png")).unwrap();
        let s = [Series::new("a", &a)];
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
        // All samples non-finite: nothing to plot.
        let mut b = synthetic(0.3, 5.0, 10.0);
        for o in &mut b.out {
            o.u = f64::NAN;
        }
        assert!(matches!(
            plot_control(
                &[Series::new("b", &b)],
                &PlotOptions::default(),
                dir.join("b.svg")
            ),
            Err(PlotError::Empty)
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// No text leaves the canvas and no two texts overlap, for every figure
    /// at several sizes, with one and with three series.
    #[test]
    fn text_is_inside_and_does_not_overlap() {
        ensure_font().unwrap();
        let trajs: Vec<Trajectory<2>> = (0..7)
            .map(|k| {
                let k = f64::from(k);
                synthetic(0.3 - 0.1 * k, 3.0 + k, 10.0 * (k + 1.0))
            })
            .collect();
        let labels = [
            "design A",
            "design B (κ_1 = 2)",
            "x_0 = (0.1, 0)",
            "a rather long label for the fourth run",
            "e",
            "f",
            "g",
        ];
        let many: Vec<Series<'_, 2>> = trajs
            .iter()
            .zip(labels)
            .map(|(t, l)| Series::new(l, t))
            .collect();
        for n in [1, 3, 7] {
            for (name, _) in figures() {
                for (w, h) in [
                    (1000, 600),
                    (640, 480),
                    (1600, 900),
                    (800, 1000),
                    (2000, 1200),
                ] {
                    let title = if n == 7 {
                        "A title much too long to fit on one line of a figure this narrow: it shrinks"
                    } else {
                        "Closed loop, y_d = 0.1 + 0.2 sin t"
                    };
                    let opts = PlotOptions::new(title)
                        .barriers(0.4, 0.35)
                        .output_bound(0.6)
                        .size(w, h);
                    let window = time_window(&many[..n], &opts).unwrap();
                    let s = &many[..n];
                    let panels = match name {
                        "tracking_error" => vec![error_panel(s, &opts).unwrap()],
                        "control" => vec![control_panel(s).unwrap()],
                        "output" => vec![output_panel(s, &opts).unwrap()],
                        _ => vec![
                            output_panel(s, &opts).unwrap(),
                            error_panel(s, &opts).unwrap(),
                            control_panel(s).unwrap(),
                        ],
                    };
                    let fig = Figure {
                        title: opts.title.clone(),
                        x_label: TIME_LABEL.into(),
                        x_range: window,
                        panels,
                    };
                    let sc = scene(&fig, f64::from(w), f64::from(h)).unwrap();
                    let canvas = Rect::new(0.0, 0.0, f64::from(w), f64::from(h));
                    let boxes: Vec<Rect> = sc
                        .prims
                        .iter()
                        .filter_map(|p| match p {
                            Prim::Text { bbox, .. } => Some(*bbox),
                            _ => None,
                        })
                        .collect();
                    for (i, b) in boxes.iter().enumerate() {
                        assert!(canvas.contains(b), "{name} {w}x{h} n={n}: {b:?} outside");
                        for o in &boxes[i + 1..] {
                            assert!(!b.overlaps(o), "{name} {w}x{h} n={n}: {b:?} and {o:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn supersampling_is_bounded() {
        assert_eq!(png_scale(1000, 600), 3);
        assert_eq!(png_scale(2000, 1200), 3);
        assert_eq!(png_scale(4000, 3000), 1);
        assert!(png_scale(8192, 8192) == 1);
    }

    #[test]
    fn ticks() {
        let (t, l) = nice_ticks(0.0, 5.0, 6);
        assert_eq!(t, [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(l, ["0", "1", "2", "3", "4", "5"]);
        let (t, l) = nice_ticks(-0.43, 0.38, 5);
        assert_eq!(l, ["\u{2212}0.4", "\u{2212}0.2", "0", "0.2"]);
        assert_eq!(t.len(), 4);
        let (_, l) = nice_ticks(-0.1, 0.1, 4);
        assert_eq!(l, ["\u{2212}0.10", "\u{2212}0.05", "0", "0.05", "0.10"]);
        let (_, l) = nice_ticks(0.0, 1e7, 4);
        assert_eq!(l, ["0", "2.5e6", "5e6", "7.5e6", "1e7"]);
        let (_, l) = nice_ticks(0.0, 0.75, 3);
        assert_eq!(l, ["0", "0.25", "0.50", "0.75"]);
        let (t, l) = nice_ticks(1.0, 1.0001, 4);
        assert_eq!(l.len(), t.len());
        for (t, l) in t.iter().zip(&l) {
            assert!((l.parse::<f64>().unwrap() - t).abs() < 1e-12, "{l}");
        }
        assert!(nice_ticks(0.0, f64::INFINITY, 3).0.is_empty());
        assert!(nice_ticks(1.0, 1.0, 3).0.is_empty());
        assert_eq!(fmt_bound(-0.45999999999999996), "\u{2212}0.46");
        assert_eq!(fmt_bound(0.06), "0.06");
        assert_eq!(fmt_bound(1234.5678), "1235");
        assert_eq!(fmt_bound(1.5e-7), "1.5e\u{2212}7");
    }

    #[test]
    fn rich_text() {
        let r = Rich::parse("y_d and k_{b1}^2 e^{-t} a\\_b");
        assert_eq!(
            r.0,
            [
                ("y".into(), Script::Normal),
                ("d".into(), Script::Sub),
                (" and k".into(), Script::Normal),
                ("b1".into(), Script::Sub),
                ("2".into(), Script::Sup),
                (" e".into(), Script::Normal),
                ("-t".into(), Script::Sup),
                (" a_b".into(), Script::Normal),
            ]
        );
        assert_eq!(Rich::parse("end_").plain(), "end_");
        assert_eq!(Rich::parse("").0, []);
    }

    #[test]
    fn geometry() {
        let r = Rect::new(0.0, 0.0, 10.0, 10.0);
        assert_eq!(
            clip((-5.0, 5.0), (15.0, 5.0), &r),
            Some(((0.0, 5.0), (10.0, 5.0)))
        );
        assert_eq!(clip((-5.0, -5.0), (-1.0, 20.0), &r), None);
        let parts = clip_polyline(&[(1.0, 1.0), (5.0, 20.0), (9.0, 1.0)], &r);
        assert_eq!(parts.len(), 2);
        let d = dashes(&[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)], 3.0, 2.0);
        assert_eq!(d.len(), 4);
        assert_eq!(d[0], [(0.0, 0.0), (3.0, 0.0)]);
        assert_eq!(d[1], [(5.0, 0.0), (8.0, 0.0)]);
        assert_eq!(d[2], [(10.0, 0.0), (10.0, 3.0)]);
        let s = simplify((0..100).map(|k| (f64::from(k) * 0.01, 0.0)).collect(), 0.3);
        assert_eq!(s.first(), Some(&(0.0, 0.0)));
        assert_eq!(s.last(), Some(&(0.99, 0.0)));
        assert!(s.len() < 10);
    }
}
