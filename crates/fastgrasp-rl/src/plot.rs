//! Reward-curve PNG like the paper's Fig. 3: the total (mean episode return) in red, each
//! reward term's mean per-episode sum in its own colour, against environment steps.
//! Bitmap backend with an embedded font (no system font libraries).

use crate::checkpoint::HistoryPoint;
use fastgrasp_core::{Error, Result};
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

const TERM_COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Draw `history` into `path` (PNG, 1200×700); `title` names the task.
pub fn reward_curve(
    path: &Path,
    title: &str,
    term_names: &[String],
    history: &[HistoryPoint],
) -> Result<()> {
    register_font();
    let pts: Vec<&HistoryPoint> = history.iter().filter(|h| h.mean_return.is_some()).collect();
    let err = |e: String| Error::Other(format!("plotting {}: {e}", path.display()));
    let root = BitMapBackend::new(path, (1200, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let x_max = pts
        .last()
        .map(|h| h.env_steps as f64)
        .unwrap_or(1.0)
        .max(1.0);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for h in &pts {
        for v in std::iter::once(h.mean_return.unwrap()).chain(h.terms.iter().copied()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{title}: reward over training"), ("sans-serif", 28))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..x_max, (lo - pad)..(hi + pad))
        .map_err(|e| err(e.to_string()))?;
    chart
        .configure_mesh()
        .x_desc("environment steps")
        .y_desc("mean per-episode sum")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| err(e.to_string()))?;
    for (k, name) in term_names.iter().enumerate() {
        let c = TERM_COLOURS[k % TERM_COLOURS.len()];
        let series = pts
            .iter()
            .filter_map(|h| h.terms.get(k).map(|&v| (h.env_steps as f64, v)));
        chart
            .draw_series(LineSeries::new(series, c.stroke_width(2)))
            .map_err(|e| err(e.to_string()))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    let total = pts
        .iter()
        .map(|h| (h.env_steps as f64, h.mean_return.unwrap()));
    chart
        .draw_series(LineSeries::new(total, RED.stroke_width(3)))
        .map_err(|e| err(e.to_string()))?
        .label("total (episode return)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(3)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))?;
    Ok(())
}
