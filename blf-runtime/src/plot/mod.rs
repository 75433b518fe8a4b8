//! Figures of closed-loop runs, as PNG or SVG, in pure Rust, on plotters'
//! chart API (`ChartBuilder`, `configure_mesh`; the legend is a row under
//! the title, drawn here, where it hides no data).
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
//! A backslash writes the next `_`, `^` or `\` as itself (`u\_max` →
//! `u_max`).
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

mod figure;
mod heatmap;
mod layout;
mod legend;
mod options;
mod raster;
mod text;

use figure::{Figure, Line, PALETTE, Panel, finite_range, palette, runs, window_end};
use figure::{control_panel, error_panel, state_panel, time_window};
pub use heatmap::{HeatMap, plot_heatmap, plot_heatmap_sized};
use options::check_options;
pub use options::{Curve, PlotOptions, Series};
use raster::{Format, Picture, render};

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

/// A plotters or font error as a [`PlotError::Backend`].
fn backend(e: impl fmt::Display) -> PlotError {
    PlotError::Backend(e.to_string())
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
        vec![error_panel(s, o, 0)]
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
        vec![control_panel(s, o)]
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
        vec![state_panel(s, o, 0)]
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
        vec![
            state_panel(s, o, 0),
            error_panel(s, o, 0),
            control_panel(s, o),
        ]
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
    panels: impl FnOnce(&[Series<'_, N>], &PlotOptions) -> Vec<Panel>,
) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    let x_range = time_window(series, opts)?;
    // No state, nothing to draw: the panels read x and z from index 0.
    if N == 0 {
        return Err(PlotError::Empty);
    }
    let mut panels = panels(series, opts);
    // The legend, drawn above all panels, lists the top panel's lines.
    for (i, p) in panels.iter_mut().enumerate() {
        p.legend &= i == 0;
    }
    let fig = Figure {
        title: opts.title.clone(),
        x_label: "time t [s]".into(),
        x_range,
        panels,
    };
    render(
        Picture::Figure(&fig),
        (opts.width, opts.height),
        format,
        path,
    )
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
        panels: vec![Panel::new(lines, Vec::new(), y_label.into())],
    };
    render(
        Picture::Figure(&fig),
        (opts.width, opts.height),
        format,
        path,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Output, Reference, Trajectory};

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
}
