//! From a figure to a file: the SVG or the PNG (drawn at three times its
//! size and filtered down), and the polyline geometry plotters' rasterizer
//! needs (clipping at the frame, thinning to device pixels).

use std::path::Path;

use image::imageops::thumbnail;
use image::{ImageError, ImageFormat, Rgb, RgbImage};
use plotters::backend::{BitMapBackend, RGBPixel, SVGBackend};
use plotters::drawing::IntoDrawingArea;

use super::figure::Figure;
use super::layout::draw;
use super::options::PlotOptions;
use super::text::ensure_font;
use super::{PlotError, backend};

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

/// Draws `fig` to `path` as `format`, creating missing parent directories.
pub(super) fn render(
    fig: &Figure,
    opts: &PlotOptions,
    format: Format,
    path: &Path,
) -> Result<(), PlotError> {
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
            let mut big = RgbImage::from_pixel(bw, bh, Rgb([255; 3]));
            {
                let b = BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut big, (bw, bh))
                    .map_err(backend)?;
                draw(b.into_drawing_area(), fig, s)?;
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
}
