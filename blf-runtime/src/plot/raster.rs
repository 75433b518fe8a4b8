//! From a picture to a file: the SVG or the PNG (drawn at three times its
//! size and filtered down); the one way every line is stroked; the polyline
//! geometry plotters' rasterizer needs (clipping at the frame, thinning to
//! device pixels).

use std::path::Path;

use image::imageops::thumbnail;
use image::{ImageError, ImageFormat, Rgb, RgbImage};
use plotters::backend::{BitMapBackend, DrawingBackend, RGBPixel, SVGBackend};
use plotters::chart::ChartContext;
use plotters::coord::Shift;
use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::drawing::{DrawingArea, IntoDrawingArea};
use plotters::element::{DashedPathElement, PathElement};
use plotters::style::{Color, RGBColor};

use super::figure::Figure;
use super::heatmap::{self, HeatMap};
use super::layout;
use super::text::ensure_font;
use super::{PlotError, backend};

/// How a picture is drawn: `s` device pixels to a pixel of the figure,
/// into the raster of a PNG (`bitmap`) or as SVG.
#[derive(Debug, Clone, Copy)]
pub(super) struct Scale {
    pub(super) s: u32,
    pub(super) bitmap: bool,
}

impl Scale {
    /// `v` pixels of the figure in device pixels.
    pub(super) fn px(self, v: u32) -> u32 {
        v * self.s
    }
}

/// What [`render`] writes.
#[derive(Clone, Copy)]
pub(super) enum Picture<'a> {
    /// Stacked panels sharing the x axis.
    Figure(&'a Figure),
    /// One metric over a two-parameter grid.
    HeatMap(&'a HeatMap),
}

impl Picture<'_> {
    fn draw<DB: DrawingBackend>(
        self,
        area: DrawingArea<DB, Shift>,
        scale: Scale,
    ) -> Result<(), PlotError> {
        match self {
            Picture::Figure(fig) => layout::draw(area, fig, scale),
            Picture::HeatMap(map) => heatmap::draw(map, area, scale),
        }
    }
}

/// A line's look in device pixels: colour, width and, when dashed, the
/// lengths of a dash and of a gap.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pen {
    pub(super) color: RGBColor,
    pub(super) width: u32,
    pub(super) dash: Option<(u32, u32)>,
}

/// Strokes the polyline `points`, in device pixels of `area`, with `pen`:
/// every line of a figure or heat map but the panel frames is drawn here.
pub(super) fn stroke<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[(i32, i32)],
    pen: Pen,
    scale: Scale,
) -> Result<(), PlotError> {
    let style = pen.color.stroke_width(pen.width);
    if let Some((on, off)) = pen.dash {
        let dashed = DashedPathElement::new(points.iter().copied(), on, off, style);
        return area.draw(&dashed).map_err(backend);
    }
    if !scale.bitmap || pen.width <= 1 {
        return area
            .draw(&PathElement::new(points.to_vec(), style))
            .map_err(backend);
    }
    // plotters' thick bitmap lines throw spikes across the image at steep
    // segments: a disc of 1-px lines instead.
    let r = pen.width as i32 / 2;
    for dx in -r..=r {
        for dy in -r..=r {
            if dx * dx + dy * dy <= r * r {
                let shifted = points.iter().map(|&(x, y)| (x + dx, y + dy));
                area.draw(&PathElement::new(shifted.collect::<Vec<_>>(), pen.color))
                    .map_err(backend)?;
            }
        }
    }
    Ok(())
}

/// A chart with f64 axes, as every panel and heat map has.
pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// [`stroke`] for a polyline in the data coordinates of `chart`.
pub(super) fn stroke_data<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    points: &[(f64, f64)],
    pen: Pen,
    scale: Scale,
) -> Result<(), PlotError> {
    let area = chart.plotting_area();
    let (bx, by) = area.get_base_pixel();
    let pixels: Vec<(i32, i32)> = points
        .iter()
        .map(|p| {
            let (x, y) = area.map_coordinate(p);
            (x - bx, y - by)
        })
        .collect();
    stroke(&area.strip_coord_spec(), &pixels, pen, scale)
}

/// The polylines cut to the rectangle (Liang–Barsky per segment): plotters
/// pins points outside the plotting area to its border instead of clipping.
pub(super) fn clip(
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
pub(super) fn thin(run: Vec<(f64, f64)>, sx: f64, sy: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(run.len());
    for p in run {
        match out.last() {
            Some(q) if ((p.0 - q.0) * sx).abs() < 1.5 && ((p.1 - q.1) * sy).abs() < 1.5 => {}
            _ => out.push(p),
        }
    }
    out
}

/// The file format, by the path's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Format {
    Png,
    Svg,
}

impl Format {
    pub(super) fn of(path: &Path) -> Result<Format, PlotError> {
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

/// Draws `picture`, `w` × `h` pixels, to `path` as `format`, creating
/// missing parent directories.
pub(super) fn render(
    picture: Picture<'_>,
    (w, h): (u32, u32),
    format: Format,
    path: &Path,
) -> Result<(), PlotError> {
    ensure_font()?;
    if let Some(parent) = path.parent()
        && !parent.as_os_str().is_empty()
    {
        std::fs::create_dir_all(parent)?;
    }
    match format {
        Format::Svg => {
            let mut svg = String::new();
            let area = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
            let scale = Scale {
                s: 1,
                bitmap: false,
            };
            picture.draw(area, scale)?;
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
            let mut big = RgbImage::from_pixel(bw, bh, Rgb([255; 3]));
            {
                let b = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut big, (bw, bh))
                    .map_err(backend)?;
                picture.draw(b.into_drawing_area(), Scale { s, bitmap: true })?;
            }
            // image's area-averaging resize: at a whole ratio each pixel is
            // the rounded mean of its s × s block, a box filter (resize's
            // filters, tent to Lanczos, reach past the block and blur).
            thumbnail(&big, w, h)
                .save_with_format(path, ImageFormat::Png)
                .map_err(|e| match e {
                    ImageError::IoError(e) => PlotError::Io(e),
                    e => backend(e),
                })?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn thick_bitmap_lines_stay_on_their_path() {
        // Steep segments, sharp turns and one-pixel steps, 6 device pixels
        // wide: plotters' polygon of a thick line leaves this path by 5.8 px.
        let path = [
            (5, 5),
            (30, 50),
            (31, 50),
            (31, 49),
            (32, 5),
            (33, 6),
            (58, 8),
        ];
        let (w, h) = (64, 64);
        let mut buf = vec![255u8; 3 * w * h];
        {
            let area = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut buf, (64, 64))
                .unwrap()
                .into_drawing_area();
            let pen = Pen {
                color: RGBColor(0, 0, 0),
                width: 6,
                dash: None,
            };
            let scale = Scale { s: 3, bitmap: true };
            stroke(&area, &path, pen, scale).unwrap();
        }
        let distance = |(x, y): (f64, f64)| {
            path.windows(2)
                .map(|s| {
                    let (a, b) = (s[0], s[1]);
                    let (ax, ay) = (f64::from(a.0), f64::from(a.1));
                    let (dx, dy) = (f64::from(b.0) - ax, f64::from(b.1) - ay);
                    let len2 = (dx * dx + dy * dy).max(1e-12);
                    let t = (((x - ax) * dx + (y - ay) * dy) / len2).clamp(0.0, 1.0);
                    (x - ax - t * dx).hypot(y - ay - t * dy)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let inked: Vec<(f64, f64)> = (0..w * h)
            .filter(|&k| buf[3 * k] < 128)
            .map(|k| ((k % w) as f64, (k / w) as f64))
            .collect();
        assert!(inked.len() > 100);
        let (far, p) = inked
            .iter()
            .map(|&p| (distance(p), p))
            .fold((0.0, (0.0, 0.0)), |m, d| if d.0 > m.0 { d } else { m });
        // The disc's radius, and half a pixel of rounding.
        assert!(far <= 3.5, "{p:?} is {far} px off the path");
    }
}
