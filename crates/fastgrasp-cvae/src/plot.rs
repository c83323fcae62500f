//! Loss-curve PNG: train and validation total loss and the train terms (position, rotation,
//! joints, KL) per epoch, log scale. Bitmap backend with an embedded font (no system fonts).

use crate::checkpoint::EpochLog;
use crate::error::{CvaeError, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

/// Draw `history` into `path` (PNG, 1200×700).
pub fn loss_curve(path: &Path, history: &[EpochLog]) -> Result<()> {
    register_font();
    let err = |e: String| CvaeError::Other(format!("plotting {}: {e}", path.display()));
    type Get = fn(&EpochLog) -> Option<f64>;
    let series: [(&str, RGBColor, u32, Get); 6] = [
        ("train total", RGBColor(214, 39, 40), 3, |h| {
            Some(h.train.total)
        }),
        ("val total", RGBColor(0, 0, 0), 3, |h| {
            h.val.map(|v| v.total)
        }),
        ("train position", RGBColor(31, 119, 180), 2, |h| {
            Some(h.train.pos)
        }),
        ("train rotation (6-D)", RGBColor(44, 160, 44), 2, |h| {
            Some(h.train.rot)
        }),
        ("train joints", RGBColor(148, 103, 189), 2, |h| {
            Some(h.train.joint)
        }),
        ("train KL", RGBColor(255, 127, 14), 2, |h| Some(h.train.kl)),
    ];
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for h in history {
        for (_, _, _, get) in &series {
            if let Some(v) = get(h).filter(|v| *v > 0.0 && v.is_finite()) {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (1e-3, 1.0);
    }
    let (lo, hi) = (lo * 0.8, hi * 1.25);
    let x_max = history.last().map(|h| h.epoch).unwrap_or(1).max(2) as f64;
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "CVAE grasp generator: loss per epoch (eq. 1)",
            ("sans-serif", 28),
        )
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(1f64..x_max, (lo..hi).log_scale())
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("epoch")
        .y_desc("loss (log scale)")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    for (name, c, w, get) in series {
        let pts: Vec<(f64, f64)> = history
            .iter()
            .filter_map(|h| get(h).filter(|v| *v > 0.0).map(|v| (h.epoch as f64, v)))
            .collect();
        if pts.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(pts, c.stroke_width(w)))
            .map_err(|e| err(e.to_string()))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(w)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}
