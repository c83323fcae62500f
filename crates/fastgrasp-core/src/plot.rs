//! Plotting plumbing shared by the crates that draw PNGs (plotters' bitmap backend, embedded
//! fonts, no system font libraries): the fonts, a PNG canvas whose drawing errors come back
//! as one message, the line chart of named series (the PPO reward and CVAE loss curves) and
//! the three equal-scale orthographic views (the point-cloud and grasp pictures).

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::ops::Range;
use std::path::Path;

use crate::Error;

/// A drawing error of plotters (any backend or chart error converts with `?`).
pub type DrawError = Box<dyn std::error::Error>;

/// The canvas a [`png`] body draws on.
pub type Canvas<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// The chart of one orthographic view (both axes in m).
pub type ViewChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The family every picture's text is set in (plotters' default for axis and tick labels).
const FAMILY: &str = "sans-serif";

/// The embedded fonts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Font {
    /// Ubuntu Light (`epaint_default_fonts`): the training curves ([`line_chart`]).
    UbuntuLight,
    /// DejaVu Sans (`dejavu`): the orthographic views ([`three_views`]).
    DejaVuSans,
}

impl Font {
    fn bytes(self) -> &'static [u8] {
        match self {
            Font::UbuntuLight => epaint_default_fonts::UBUNTU_LIGHT,
            Font::DejaVuSans => dejavu::sans::regular(),
        }
    }

    /// Make this font plotters' `sans-serif`. [`png`] does it for every picture: plotters
    /// holds one font per family for the whole process and the pictures use two (two
    /// pictures of different fonts drawn at the same time on two threads would mix them).
    pub fn register(self) {
        // The embedded font parses; a failure would only lose the labels.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, self.bytes());
    }
}

/// Draw a `size` (px) PNG into `path`: registers `font`, fills the canvas white, runs `draw`
/// on it and writes the file; a plotting error comes back as [`Error::Output`] naming `path`.
pub fn png(
    path: &Path,
    size: (u32, u32),
    font: Font,
    draw: impl FnOnce(&Canvas<'_>) -> Result<(), DrawError>,
) -> crate::Result<()> {
    font.register();
    let root = BitMapBackend::new(path, size).into_drawing_area();
    let run = || -> Result<(), DrawError> {
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
        Ok(())
    };
    run().map_err(|e| Error::Output {
        path: path.to_path_buf(),
        msg: e.to_string(),
    })
}

/// One line of a [`line_chart`]: legend name, colour, stroke width (px) and points.
pub struct Series {
    pub name: String,
    pub colour: RGBColor,
    pub width: u32,
    pub points: Vec<(f64, f64)>,
}

/// A [`line_chart`]'s axes and labels.
pub struct LineChart<'a> {
    pub caption: &'a str,
    pub x_desc: &'a str,
    pub y_desc: &'a str,
    pub x_range: Range<f64>,
    pub y_range: Range<f64>,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Width of the y tick-label area (px).
    pub y_label_area: u32,
    pub legend: SeriesLabelPosition,
}

/// The largest font size (px) of at most `max` and at least 10 at which `caption` fits the
/// canvas's width with a 15 px margin on each side (a long run title is shrunk, not cut off).
fn caption_size(root: &Canvas<'_>, caption: &str, max: f64) -> f64 {
    let width = root.dim_in_pixel().0;
    let mut size = max;
    while size > 10.0 {
        match root.estimate_text_size(caption, &(FAMILY, size).into_text_style(root)) {
            Ok((w, _)) if w + 30 > width => size -= 1.0,
            _ => break,
        }
    }
    size
}

/// Draw `series` (in order, each with a legend entry) into `path`: a 1200 × 700 PNG in Ubuntu
/// Light, caption 28 px (smaller when a long one would not fit), labels 16 px, the legend on a
/// translucent white box.
pub fn line_chart(path: &Path, chart: &LineChart<'_>, series: &[Series]) -> crate::Result<()> {
    png(path, (1200, 700), Font::UbuntuLight, |root| {
        if chart.log_y {
            draw_lines(root, chart, chart.y_range.clone().log_scale(), series)
        } else {
            draw_lines(root, chart, chart.y_range.clone(), series)
        }
    })
}

fn draw_lines<Y>(
    root: &Canvas<'_>,
    c: &LineChart<'_>,
    y: Y,
    series: &[Series],
) -> Result<(), DrawError>
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let font = FAMILY;
    let mut chart = ChartBuilder::on(root)
        .caption(c.caption, (font, caption_size(root, c.caption, 28.0)))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(c.y_label_area)
        .build_cartesian_2d(c.x_range.clone(), y)?;
    chart
        .configure_mesh()
        .x_desc(c.x_desc)
        .y_desc(c.y_desc)
        .label_style((font, 16))
        .draw()?;
    for s in series {
        let (colour, width) = (s.colour, s.width);
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                colour.stroke_width(width),
            ))?
            .label(s.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((font, 16))
        .position(c.legend.clone())
        .draw()?;
    Ok(())
}

/// Text sizes and label areas (px) of a [`three_views`] picture.
pub struct ViewStyle {
    pub title: u32,
    pub caption: u32,
    pub x_label_area: u32,
    pub y_label_area: u32,
}

/// Draw top (x–y), front (x–z) and side (y–z) views side by side into `path` (1200 × 420 px,
/// DejaVu Sans, `title` above), every view with the same scale: centred on `bounds`' box
/// (on the origin when empty), 1.1 × its largest side (at least 1.1 cm) across.
/// `draw(chart, a, b)` draws a view whose horizontal axis is coordinate `a`, vertical `b`.
pub fn three_views<'p>(
    path: &Path,
    title: &str,
    style: &ViewStyle,
    bounds: impl IntoIterator<Item = &'p [f64; 3]>,
    mut draw: impl FnMut(&mut ViewChart<'_, '_>, usize, usize) -> Result<(), DrawError>,
) -> crate::Result<()> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut empty = true;
    for p in bounds {
        empty = false;
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.01f64, f64::max) * 0.55;
    let views = [
        (0usize, 1usize, "top: x-y (m)"),
        (0, 2, "front: x-z (m)"),
        (1, 2, "side: y-z (m)"),
    ];
    png(path, (1200, 420), Font::DejaVuSans, |root| {
        let font = FAMILY;
        let root = root.titled(title, (font, style.title))?;
        for (panel, (a, b, name)) in root.split_evenly((1, 3)).iter().zip(views) {
            let (ca, cb) = if empty {
                (0.0, 0.0)
            } else {
                ((lo[a] + hi[a]) / 2.0, (lo[b] + hi[b]) / 2.0)
            };
            let mut chart = ChartBuilder::on(panel)
                .caption(name, (font, style.caption))
                .margin(10)
                .x_label_area_size(style.x_label_area)
                .y_label_area_size(style.y_label_area)
                .build_cartesian_2d(ca - span..ca + span, cb - span..cb + span)?;
            chart.configure_mesh().x_labels(5).y_labels(5).draw()?;
            draw(&mut chart, a, b)?;
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_caption_is_shrunk_to_the_canvas_width_and_a_short_one_kept() {
        Font::UbuntuLight.register();
        let mut buf = vec![0u8; 1200 * 700 * 3];
        let root = BitMapBackend::with_buffer(&mut buf, (1200, 700)).into_drawing_area();
        assert_eq!(caption_size(&root, "ours-full", 28.0), 28.0);
        let long = "ours-follower-modifiers — Ours (TS+ES), full point cloud, new robot, PPO on \
                    four corrections (palm offset, squeeze) of the reach follower";
        let size = caption_size(&root, long, 28.0);
        assert!((10.0..28.0).contains(&size), "{size}");
        let (w, _) = root
            .estimate_text_size(long, &(FAMILY, size).into_text_style(&root))
            .unwrap();
        assert!(w + 30 <= 1200, "{w} px at {size} px does not fit 1200 px");
    }
}
