//! From runs and options to the description of a figure: panels of
//! labelled polylines in data coordinates, bounds, the x window.

use plotters::style::RGBColor;

use super::PlotError;
use super::options::{PlotOptions, Series, check_options};
use super::text::{fmt_num, with_unit};
use crate::Trajectory;

/// Okabe & Ito (2008): blue, vermillion, bluish green, reddish purple,
/// orange, sky blue (yellow left out: too light on white; black is kept
/// for the reference).
pub(super) const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];
pub(super) const BLACK: RGBColor = RGBColor(0, 0, 0);
pub(super) const BOUND: RGBColor = RGBColor(80, 80, 80);
pub(super) const GRID: RGBColor = RGBColor(225, 225, 225);
pub(super) const WHITE: RGBColor = RGBColor(255, 255, 255);

pub(super) fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// A figure: stacked panels sharing the x axis.
pub(super) struct Figure {
    pub(super) title: String,
    pub(super) x_label: String,
    pub(super) x_range: (f64, f64),
    pub(super) panels: Vec<Panel>,
}

pub(super) struct Panel {
    pub(super) lines: Vec<Line>,
    pub(super) hlines: Vec<HLine>,
    pub(super) y_label: String,
    pub(super) legend: bool,
    /// A y range other than that of the data and the bounds (a zoom).
    pub(super) y_range: Option<(f64, f64)>,
    /// A remark written in the panel's top right corner, above the data.
    pub(super) note: Option<String>,
}

pub(super) struct Line {
    pub(super) label: String,
    /// Polylines in data coordinates, split at non-finite samples.
    pub(super) runs: Vec<Vec<(f64, f64)>>,
    pub(super) color: RGBColor,
    pub(super) dashed: bool,
}

/// A dashed horizontal bound with its label.
pub(super) struct HLine {
    pub(super) y: f64,
    pub(super) label: String,
    pub(super) upper: bool,
}

impl Panel {
    /// A panel of `lines` and bounds, with a legend when it has more than
    /// one line, no zoom and no note.
    pub(super) fn new(lines: Vec<Line>, hlines: Vec<HLine>, y_label: String) -> Panel {
        Panel {
            legend: lines.len() > 1,
            lines,
            hlines,
            y_label,
            y_range: None,
            note: None,
        }
    }
}

impl HLine {
    /// The bound at `y`, labelled `name = y`, the label above the line if
    /// `upper`.
    fn bound(name: &str, y: f64, upper: bool) -> HLine {
        HLine {
            y,
            label: format!("{name} = {}", fmt_num(y)),
            upper,
        }
    }
}

/// The plotted time window; checks options and trajectories.
pub(super) fn time_window<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
) -> Result<(f64, f64), PlotError> {
    check_options(opts)?;
    let (lo, hi) = finite_range(series.iter().flat_map(|s| s.traj.t().iter().copied()))
        .ok_or(PlotError::Empty)?;
    window_end(lo, hi, opts.t_max)
}

pub(super) fn window_end(lo: f64, hi: f64, t_max: Option<f64>) -> Result<(f64, f64), PlotError> {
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

pub(super) fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Splits samples into polylines at non-finite points.
pub(super) fn runs(points: impl Iterator<Item = (f64, f64)>) -> Vec<Vec<(f64, f64)>> {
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

/// z_{i+1}(t) of each series (`i < N`), z1 with the barriers.
pub(super) fn error_panel<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    i: usize,
) -> Panel {
    let lines = series_lines(series, |t, k| t.out()[k].z[i]);
    let mut hlines = Vec::new();
    if i == 0 {
        hlines.extend(opts.kb.map(|kb| HLine::bound("kb", kb, true)));
        hlines.extend(opts.ka.map(|ka| HLine::bound("−ka", -ka, false)));
    }
    let y_label = if i == 0 {
        with_unit("tracking error z_1", &opts.y_unit)
    } else {
        format!("error z_{}", i + 1)
    };
    Panel::new(lines, hlines, y_label)
}

/// u(t) of each series, zoomed past the first 5 % if asked.
pub(super) fn control_panel<const N: usize>(series: &[Series<'_, N>], opts: &PlotOptions) -> Panel {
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
    let y_label = with_unit("control input u", &opts.u_unit);
    Panel {
        y_range,
        note,
        ..Panel::new(lines, Vec::new(), y_label)
    }
}

/// x_{i+1}(t) of each series (`i < N`), x1 = y against y_d with ±ky.
pub(super) fn state_panel<const N: usize>(
    series: &[Series<'_, N>],
    opts: &PlotOptions,
    i: usize,
) -> Panel {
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
            hlines.push(HLine::bound("ky", ky, true));
            hlines.push(HLine::bound("−ky", -ky, false));
        }
    }
    let name = if i == 0 {
        "output y".to_string()
    } else {
        format!("state x_{}", i + 1)
    };
    Panel::new(lines, hlines, with_unit(&name, &opts.y_unit))
}
