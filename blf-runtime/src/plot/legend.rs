//! The figure's legend: rows of entries (a line sample and its label),
//! centred under the title, wrapped to the figure's width.
//!
//! Not plotters' series labels (`.label(..)` on a drawn series, then
//! `ChartContext::configure_series_labels()`): plotters 0.3.7 sets those
//! entries as one column, a line of a `MultiLineText` per series, in a box
//! placed relative to the plotting area of one chart. This legend serves
//! stacked panels (`plot_summary` lists the series and y_d once, above all
//! three) and hides no data: the curves and the bound labels fill the
//! panels up to the frame, so a box in a panel covers some. Above the
//! panels, a column takes a row of height per entry (the four initial
//! states of the paper's example 2: 120 px instead of 30), and a row of
//! plotters legends would need a chart per entry.

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::drawing::DrawingArea;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{RGBColor, TextStyle};

use super::figure::Figure;
use super::raster::{Pen, Scale, stroke};
use super::text::{font, plain};
use super::{PlotError, backend};

/// Height of a row, at scale 1.
const ROW: u32 = 30;

/// A legend entry.
struct Entry {
    text: String,
    color: RGBColor,
    dashed: bool,
    /// Sample, gap and text, in device pixels.
    width: u32,
}

/// The legend's entries laid out in rows.
pub(super) struct Legend {
    rows: Vec<Vec<Entry>>,
    style: TextStyle<'static>,
    scale: Scale,
}

impl Legend {
    /// The labelled lines of the panels that show a legend, in rows no
    /// wider than `area` less a margin.
    pub(super) fn lay_out<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        fig: &Figure,
        scale: Scale,
    ) -> Result<Legend, PlotError> {
        let s = scale.s;
        let style = TextStyle::from(font(19 * s)).pos(Pos::new(HPos::Left, VPos::Center));
        let (sample, gap) = (30 * s, 8 * s);
        let max = area.dim_in_pixel().0.saturating_sub(60 * s);
        let mut rows: Vec<Vec<Entry>> = Vec::new();
        let mut used = 0;
        let lines = fig
            .panels
            .iter()
            .filter(|p| p.legend)
            .flat_map(|p| &p.lines);
        for line in lines.filter(|l| !l.label.is_empty()) {
            let text = plain(&line.label);
            let (tw, _) = area.estimate_text_size(&text, &style).map_err(backend)?;
            let width = sample + gap + tw;
            if rows.is_empty() || used + width > max {
                rows.push(Vec::new());
                used = 0;
            }
            used += width + 3 * gap;
            if let Some(r) = rows.last_mut() {
                r.push(Entry {
                    text,
                    color: line.color,
                    dashed: line.dashed,
                    width,
                });
            }
        }
        Ok(Legend { rows, style, scale })
    }

    /// How many rows.
    pub(super) fn rows(&self) -> usize {
        self.rows.len()
    }

    /// The height of all rows, in device pixels.
    pub(super) fn height(&self) -> u32 {
        self.scale.px(ROW) * self.rows.len() as u32
    }

    /// Draws the rows into `area` (the figure's width), the first at `top`.
    pub(super) fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        top: u32,
    ) -> Result<(), PlotError> {
        let s = self.scale.s;
        let (sample, gap) = (30 * s, 8 * s);
        let (w, _) = area.dim_in_pixel();
        for (r, row) in self.rows.iter().enumerate() {
            let total: u32 =
                row.iter().map(|e| e.width).sum::<u32>() + 3 * gap * (row.len() as u32 - 1);
            let mut x = (w.saturating_sub(total) / 2) as i32;
            let y = (top + ROW * s * r as u32 + 14 * s) as i32;
            for e in row {
                // The curve's pen; a dashed sample is dash, gap, dash.
                let pen = Pen {
                    color: e.color,
                    width: 2 * s,
                    dash: e.dashed.then_some((sample / 3, sample / 3)),
                };
                let len = sample as i32;
                stroke(area, &[(x, y), (x + len, y)], pen, self.scale)?;
                area.draw_text(&e.text, &self.style, (x + len + gap as i32, y))
                    .map_err(backend)?;
                x += (e.width + 3 * gap) as i32;
            }
        }
        Ok(())
    }
}
