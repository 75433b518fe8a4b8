//! A heat map of one metric over a two-parameter sweep, on plotters' chart
//! API (`ChartBuilder`, `configure_mesh`).

use std::path::Path;

use plotters::backend::DrawingBackend;
use plotters::chart::ChartBuilder;
use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::element::{Rectangle, Text};
use plotters::style::colors::colormaps::ViridisRGB;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{BLACK, Color, RGBColor, TextStyle, WHITE};

use super::raster::{Format, Pen, Picture, Scale, render, stroke_data};
use super::text::{font, plain};
use super::{PlotError, backend};

/// One metric over a grid of two swept parameters: `values[j][i]` is the
/// cell at (`x[i]`, `y[j]`); `None` where the run gave no value (it failed).
/// `marked[j][i]` crosses a cell out (e.g. the constraint was violated).
///
/// ```no_run
/// use blf_runtime::plot::{HeatMap, plot_heatmap};
/// let map = HeatMap {
///     title: "peak |u|".into(),
///     x_label: "x1(0)".into(),
///     y_label: "κ1".into(),
///     x: vec![-0.2, 0.0, 0.2],
///     y: vec![1.0, 2.0],
///     values: vec![vec![Some(90.0), Some(3.0), None], vec![Some(180.0), Some(5.0), None]],
///     marked: vec![vec![false, false, true], vec![false, false, true]],
///     log: true,
/// };
/// plot_heatmap(&map, "peak_u.png")?;
/// # Ok::<(), blf_runtime::plot::PlotError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    /// Figure title (says what the colour is).
    pub title: String,
    /// Label of the x parameter.
    pub x_label: String,
    /// Label of the y parameter.
    pub y_label: String,
    /// The x values, one per column.
    pub x: Vec<f64>,
    /// The y values, one per row.
    pub y: Vec<f64>,
    /// `values[j][i]` at (`x[i]`, `y[j]`).
    pub values: Vec<Vec<Option<f64>>>,
    /// Cells to cross out.
    pub marked: Vec<Vec<bool>>,
    /// Colour by log10 of the value (for values spanning decades; needs them > 0).
    pub log: bool,
}

/// Draws `map` to a `.png` or `.svg` file: coloured cells (viridis), each
/// with its value printed, failed cells grey with "–", marked cells
/// crossed out in red, and the colour scale at the right with its lowest
/// and highest value. The title and the axis labels take the markup of
/// the other figures (`κ_1` → `κ₁`, see the module).
///
/// # Errors
///
/// [`PlotError::InvalidInput`] when the grid's sizes disagree or it is
/// empty, or with `log` a value ≤ 0; the others as for every figure.
pub fn plot_heatmap(map: &HeatMap, path: impl AsRef<Path>) -> Result<(), PlotError> {
    plot_heatmap_sized(map, None, path)
}

/// [`plot_heatmap`] at `size` = (width, height) pixels (each within
/// 100..=8192) instead of the size the grid gives (90 × 60 px a cell and
/// room for the labels and the colour scale).
///
/// # Errors
///
/// As [`plot_heatmap`], and [`PlotError::InvalidInput`] for a size out of
/// range.
///
/// ```no_run
/// use blf_runtime::plot::{HeatMap, plot_heatmap_sized};
/// # let map = HeatMap { title: "t".into(), x_label: "x".into(), y_label: "y".into(), x: vec![0.0], y: vec![0.0], values: vec![vec![Some(1.0)]], marked: vec![vec![false]], log: false };
/// plot_heatmap_sized(&map, Some((1600, 900)), "map.png")?;
/// # Ok::<(), blf_runtime::plot::PlotError>(())
/// ```
pub fn plot_heatmap_sized(
    map: &HeatMap,
    size: Option<(u32, u32)>,
    path: impl AsRef<Path>,
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let format = Format::of(path)?;
    let (nx, ny) = (map.x.len(), map.y.len());
    let rows_ok =
        |rows: usize, cols: &dyn Fn(usize) -> usize| rows == ny && (0..ny).all(|j| cols(j) == nx);
    if nx == 0
        || ny == 0
        || !rows_ok(map.values.len(), &|j| map.values[j].len())
        || !rows_ok(map.marked.len(), &|j| map.marked[j].len())
    {
        return Err(PlotError::InvalidInput(format!(
            "a heat map needs {ny} rows of {nx} values and marks"
        )));
    }
    let mut known = map.values.iter().flatten().flatten();
    if map.log && known.any(|&v| v.is_nan() || v <= 0.0) {
        return Err(PlotError::InvalidInput(
            "a log-coloured heat map needs values > 0".into(),
        ));
    }
    if nx > 80 || ny > 120 {
        return Err(PlotError::InvalidInput(format!(
            "a heat map of {nx} × {ny} cells is too large to print its values (at most 80 × 120)"
        )));
    }
    // The cells, and 90 px for the colour scale.
    let size = size.unwrap_or((230 + 90 * nx as u32, 130 + 60 * ny as u32));
    let checked = super::PlotOptions::new("").size(size.0, size.1);
    super::options::check_options(&checked)?;
    render(Picture::HeatMap(map), size, format, path)
}

impl HeatMap {
    /// The value as the colour scale sees it.
    fn shade(&self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }
}

/// Draws `map` on `area`.
pub(super) fn draw<DB: DrawingBackend>(
    map: &HeatMap,
    area: DrawingArea<DB, Shift>,
    scale: Scale,
) -> Result<(), PlotError> {
    let px = |v: u32| scale.px(v);
    let (lo, hi) = map
        .values
        .iter()
        .flatten()
        .flatten()
        .map(|&v| map.shade(v))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    area.fill(&WHITE).map_err(backend)?;
    // The title as plotters' caption sets it, but with its padding
    // scaled: plotters pads a caption by at most 5 device pixels.
    let area = area.margin(px(12), px(12), px(12), px(12));
    let title = TextStyle::from(font(px(20))).pos(Pos::new(HPos::Center, VPos::Top));
    let (w, _) = area.dim_in_pixel();
    let heading = plain(&map.title);
    let (_, th) = area.estimate_text_size(&heading, &title).map_err(backend)?;
    let (top, body) = area.split_vertically(th + px(10));
    top.draw_text(&heading, &title, ((w / 2) as i32, px(5) as i32))
        .map_err(backend)?;
    let (bw, _) = body.dim_in_pixel();
    let (body, bar) = body.split_horizontally(bw.saturating_sub(px(90)));
    colour_scale(map, &bar, (lo, hi), scale)?;
    let (nx, ny) = (map.x.len(), map.y.len());
    let mut chart = ChartBuilder::on(&body)
        .x_label_area_size(px(44))
        .y_label_area_size(px(64))
        .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
        .map_err(backend)?;
    let label = |values: &[f64], v: f64| {
        let k = v.floor() as usize;
        match values.get(k) {
            Some(x) if (v - k as f64 - 0.5).abs() < 1e-9 => format!("{x}"),
            _ => String::new(),
        }
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(2 * nx + 1)
        .y_labels(2 * ny + 1)
        .x_label_formatter(&|v| label(&map.x, *v))
        .y_label_formatter(&|v| label(&map.y, *v))
        .x_desc(plain(&map.x_label))
        .y_desc(plain(&map.y_label))
        .label_style(font(px(14)))
        .axis_desc_style(font(px(16)))
        .axis_style(BLACK.stroke_width(scale.s))
        // plotters' default is at most 5 device pixels: a third at 3x.
        .set_all_tick_mark_size(px(5))
        .draw()
        .map_err(backend)?;
    let grey = RGBColor(200, 200, 200);
    let cross = Pen {
        color: RGBColor(200, 0, 0),
        width: px(3),
        dash: None,
    };
    for j in 0..ny {
        for i in 0..nx {
            let (x0, y0) = (i as f64, j as f64);
            let cell = [(x0, y0), (x0 + 1.0, y0 + 1.0)];
            let (fill, text, ink) = match map.values[j][i] {
                Some(v) => {
                    let h = if hi > lo {
                        (map.shade(v) - lo) / (hi - lo)
                    } else {
                        0.5
                    };
                    let ink = if h < 0.6 { WHITE } else { BLACK };
                    (ViridisRGB::get_color(h), format_value(v), ink)
                }
                None => (grey, "–".to_string(), BLACK),
            };
            let style = TextStyle::from(font(px(14)))
                .color(&ink)
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart
                .draw_series([Rectangle::new(cell, fill.filled())])
                .map_err(backend)?;
            chart
                .draw_series([Text::new(text, (x0 + 0.5, y0 + 0.5), style)])
                .map_err(backend)?;
            if map.marked[j][i] {
                let (a, b) = (0.15, 0.85);
                for diagonal in [[(a, a), (b, b)], [(a, b), (b, a)]] {
                    let line = diagonal.map(|(dx, dy)| (x0 + dx, y0 + dy));
                    stroke_data(&chart, &line, cross, scale)?;
                }
            }
        }
    }
    area.present().map_err(backend)
}

/// The colour scale of the cells: viridis from `lo` (bottom) to `hi`
/// (top), as the cells shade their values, with those two values written
/// beside it (in the map's units also when coloured by log10).
fn colour_scale<DB: DrawingBackend>(
    map: &HeatMap,
    bar: &DrawingArea<DB, Shift>,
    (lo, hi): (f64, f64),
    scale: Scale,
) -> Result<(), PlotError> {
    let px = |v: u32| scale.px(v);
    let (_, h) = bar.dim_in_pixel();
    let (top, bottom) = (px(10) as i32, h as i32 - px(50) as i32);
    if !(lo.is_finite() && hi.is_finite()) || bottom <= top {
        return Ok(());
    }
    let (x0, x1) = (px(12) as i32, px(30) as i32);
    let steps = 64;
    for k in 0..steps {
        let (a, b) = (
            top + (bottom - top) * k / steps,
            top + (bottom - top) * (k + 1) / steps,
        );
        let shade = 1.0 - (f64::from(k) + 0.5) / f64::from(steps);
        bar.draw(&Rectangle::new(
            [(x0, a), (x1, b)],
            ViridisRGB::get_color(shade).filled(),
        ))
        .map_err(backend)?;
    }
    bar.draw(&Rectangle::new(
        [(x0, top), (x1, bottom)],
        BLACK.stroke_width(scale.s),
    ))
    .map_err(backend)?;
    let value = |s: f64| format_value(if map.log { 10f64.powf(s) } else { s });
    let style = TextStyle::from(font(px(14))).pos(Pos::new(HPos::Left, VPos::Center));
    for (y, v) in [(top, hi), (bottom, lo)] {
        bar.draw(&Text::new(value(v), (x1 + px(6) as i32, y), style.clone()))
            .map_err(backend)?;
    }
    Ok(())
}

/// Three significant digits, plainly.
fn format_value(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> HeatMap {
        HeatMap {
            title: "peak |u|".into(),
            x_label: "x1(0)".into(),
            y_label: "κ1".into(),
            x: vec![-0.2, 0.0, 0.2],
            y: vec![1.0, 2.0],
            values: vec![
                vec![Some(90.0), Some(3.0), None],
                vec![Some(1.8e5), Some(5.0), None],
            ],
            marked: vec![vec![false, false, true], vec![false, true, true]],
            log: true,
        }
    }

    #[test]
    fn draws_png_and_svg() {
        let dir = std::env::temp_dir().join(format!("blf-heatmap-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        plot_heatmap(&map(), dir.join("m.png")).unwrap();
        plot_heatmap(&map(), dir.join("m.svg")).unwrap();
        let png = std::fs::read(dir.join("m.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(dir.join("m.svg")).unwrap();
        // Every value is printed, the failed cells as "–".
        for text in ["90.0", "3.00", "1.80e5", "5.00", "–"] {
            assert!(svg.contains(text), "{text} missing");
        }
        // The colour scale: 64 shades, and its ends (3 and 1.8e5, log).
        assert!(svg.matches("<rect").count() >= 64 + 6, "no colour scale");
        assert!(
            svg.matches("\n3.00\n").count() >= 2,
            "the scale's lowest value"
        );
        assert!(
            svg.matches("\n1.80e5\n").count() >= 2,
            "the scale's highest value"
        );
        // Label markup, as in the other figures.
        let mut m = map();
        m.y_label = "κ_1".into();
        plot_heatmap(&m, dir.join("k.svg")).unwrap();
        let svg = std::fs::read_to_string(dir.join("k.svg")).unwrap();
        assert!(svg.contains("κ₁") && !svg.contains("κ_1"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_heat_map_takes_a_size() {
        let dir = std::env::temp_dir().join(format!("blf-heatmap-size-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        plot_heatmap_sized(&map(), Some((1234, 567)), dir.join("m.svg")).unwrap();
        let svg = std::fs::read_to_string(dir.join("m.svg")).unwrap();
        assert!(
            svg.starts_with(r#"<svg width="1234" height="567""#),
            "{}",
            &svg[..60]
        );
        assert!(matches!(
            plot_heatmap_sized(&map(), Some((50, 567)), dir.join("m.svg")),
            Err(PlotError::InvalidInput(_))
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rejects_bad_grids() {
        let dir = std::env::temp_dir();
        let mut m = map();
        m.values.pop();
        assert!(matches!(
            plot_heatmap(&m, dir.join("x.png")),
            Err(PlotError::InvalidInput(_))
        ));
        let mut m = map();
        m.values[0][0] = Some(0.0);
        assert!(matches!(
            plot_heatmap(&m, dir.join("x.png")),
            Err(PlotError::InvalidInput(_))
        ));
        assert!(matches!(
            plot_heatmap(&map(), dir.join("x.jpg")),
            Err(PlotError::UnsupportedExtension(_))
        ));
        assert_eq!(format_value(119.157), "119");
        assert_eq!(format_value(0.5), "0.50");
    }
}
