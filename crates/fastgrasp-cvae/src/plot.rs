//! Loss-curve PNG: train and validation total loss and the train terms (position, rotation,
//! joints, KL) per epoch, log scale (`fastgrasp_core::plot::line_chart`).

use crate::checkpoint::EpochLog;
use crate::error::{CvaeError, Result};
use fastgrasp_core::plot::{LineChart, Series, line_chart};
use plotters::prelude::*;
use std::path::Path;

/// Draw `history` into `path` (PNG, 1200×700).
pub fn loss_curve(path: &Path, history: &[EpochLog]) -> Result<()> {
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
    // A series with no positive value is left out (legend included).
    let lines: Vec<Series> = series
        .into_iter()
        .map(|(name, colour, width, get)| Series {
            name: name.into(),
            colour,
            width,
            points: history
                .iter()
                .filter_map(|h| get(h).filter(|v| *v > 0.0).map(|v| (h.epoch as f64, v)))
                .collect(),
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    let chart = LineChart {
        caption: "CVAE grasp generator: loss per epoch (eq. 1)",
        x_desc: "epoch",
        y_desc: "loss (log scale)",
        x_range: 1f64..x_max,
        y_range: lo..hi,
        log_y: true,
        y_label_area: 80,
        legend: SeriesLabelPosition::UpperRight,
    };
    line_chart(path, &chart, &lines).map_err(|e| CvaeError::Other(e.to_string()))
}
