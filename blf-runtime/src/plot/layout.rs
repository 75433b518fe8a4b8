//! The page of a time or x–y figure: the title and the legend on top,
//! then the panels, stacked with equal plotting heights, each a plotters
//! chart with its mesh, frame, bounds, note and curves.

use plotters::backend::DrawingBackend;
use plotters::chart::{ChartBuilder, LabelAreaPosition};
use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::element::{EmptyElement, Rectangle, Text};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, TextStyle};

use super::figure::{BLACK, BOUND, Figure, GRID, WHITE, finite_range};
use super::legend::Legend;
use super::raster::{Pen, Scale, clip, stroke_data, thin};
use super::text::{fmt_num, font, plain};
use super::{PlotError, backend};

/// Draws `fig` on `root`.
pub(super) fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    scale: Scale,
) -> Result<(), PlotError> {
    let s = scale.s;
    let px = |v: u32| scale.px(v);
    let font = |size: u32| font(px(size));
    root.fill(&WHITE).map_err(backend)?;
    let (w, _) = root.dim_in_pixel();
    let legend = Legend::lay_out(&root, fig, scale)?;
    let title = if fig.title.is_empty() { px(6) } else { px(46) };
    let head = title + legend.height();
    let (_, total) = root.dim_in_pixel();
    let need = u64::from(head) + u64::from(px(62)) + u64::from(px(60)) * fig.panels.len() as u64;
    if u64::from(total) < need {
        return Err(PlotError::InvalidInput(format!(
            "a height of {} px is too small for {} panel(s), the title and {} legend row(s): give at least {} px",
            total / s,
            fig.panels.len(),
            legend.rows(),
            need.div_ceil(u64::from(s))
        )));
    }
    let (top, area) = root.split_vertically(head);
    if !fig.title.is_empty() {
        let style = TextStyle::from(font(26)).pos(Pos::new(HPos::Center, VPos::Center));
        top.draw_text(&plain(&fig.title), &style, ((w / 2) as i32, px(25) as i32))
            .map_err(backend)?;
    }
    legend.draw(&top, title)?;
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
        // A note (the zoom's) takes the top band of one line of text: the
        // curves stay below it.
        let note_share = if panel.note.is_some() {
            (f64::from(px(30)) / f64::from(plot_h)).clamp(0.05, 0.3)
        } else {
            0.0
        };
        let (y0, y1) = padded((lo, hi), share, note_share);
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
        let ytick = |v: &f64| y_tick(if v.abs() < 1e-9 * (y1 - y0) { 0.0 } else { *v });
        chart
            .configure_mesh()
            .x_labels(9)
            .y_labels(6)
            .max_light_lines(0)
            .x_label_formatter(&xtick)
            .y_label_formatter(&ytick)
            // The grid marks the y ticks; a tick mark beside the label
            // would read as a decimal point.
            .set_tick_mark_size(LabelAreaPosition::Left, 0)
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
            // Top right, in the band kept free above the data: what a zoom
            // leaves off the scale lies in the first 5 % of the run, left.
            let text = TextStyle::from(font(17))
                .color(&BOUND)
                .pos(Pos::new(HPos::Right, VPos::Top));
            chart
                .draw_series([EmptyElement::at((x1, y1))
                    + Text::new(plain(note), (-(px(8) as i32), px(6) as i32), text)])
                .map_err(backend)?;
        }
        // The frame: plotters draws the left and bottom axes only.
        chart
            .draw_series([Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(s))])
            .map_err(backend)?;
        let bound = Pen {
            color: BOUND,
            width: px(1) + s / 2,
            dash: Some((px(7), px(5))),
        };
        for b in &panel.hlines {
            stroke_data(&chart, &[(x0, b.y), (x1, b.y)], bound, scale)?;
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
            let pen = Pen {
                color: line.color,
                width: px(2),
                dash: line.dashed.then_some((px(9), px(6))),
            };
            for run in clip(&line.runs, (x0, x1), (y0, y1)) {
                stroke_data(&chart, &thin(run, sx, sy), pen, scale)?;
            }
        }
    }
    area.present().map_err(backend)
}

/// The y window for data in [lo, hi]: a share `share` of the height free
/// below and above it (for the bound labels), and the top `note` share
/// free above that (for a note).
fn padded((lo, hi): (f64, f64), share: f64, note: f64) -> (f64, f64) {
    let pad = if hi > lo {
        (hi - lo) * share / (1.0 - 2.0 * share)
    } else {
        lo.abs().max(1.0) * 0.1
    };
    let (y0, y1) = (lo - pad, hi + pad);
    (y0, y1 + (y1 - y0) * note / (1.0 - note))
}

/// A y tick's label: the number and a space. The y axis draws no tick
/// marks (a short one beside the label read as a decimal point, "10." for
/// 10; the grid marks the ticks), and the space keeps the label off the
/// axis line.
fn y_tick(v: f64) -> String {
    format!("{} ", fmt_num(v))
}

#[cfg(test)]
mod tick_tests {
    use super::y_tick;

    #[test]
    fn a_note_gets_a_band_above_the_data() {
        use super::padded;
        // Without a note the data fill all but 6 % above and below.
        let (y0, y1) = padded((0.0, 1.0), 0.06, 0.0);
        assert!(((1.0 - y1) / (y1 - y0) + 0.06).abs() < 1e-12);
        // With one, the top 10 % of the window is above every data point.
        let (y0, y1) = padded((0.0, 1.0), 0.06, 0.1);
        assert!((y1 - 1.0) / (y1 - y0) >= 0.1, "{y0} {y1}");
        assert!((-y0 / (y1 - y0) - 0.06 * 0.9).abs() < 1e-12);
    }

    #[test]
    fn y_tick_labels_keep_clear_of_the_tick_mark() {
        assert_eq!(y_tick(10.0), "10 ");
        assert_eq!(y_tick(-0.5), "\u{2212}0.5 ");
    }
}
