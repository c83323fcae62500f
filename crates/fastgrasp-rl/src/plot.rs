//! Reward-curve PNG like the paper's Fig. 3: the total (mean episode return) in red, each
//! reward term's mean per-episode sum in its own colour, against environment steps
//! (`fastgrasp_core::plot::line_chart`).

use crate::checkpoint::HistoryPoint;
use fastgrasp_core::Result;
use fastgrasp_core::plot::{LineChart, Series, line_chart};
use plotters::prelude::*;
use std::path::Path;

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
    let pts: Vec<&HistoryPoint> = history.iter().filter(|h| h.mean_return.is_some()).collect();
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
    let mut series: Vec<Series> = term_names
        .iter()
        .enumerate()
        .map(|(k, name)| Series {
            name: name.clone(),
            colour: TERM_COLOURS[k % TERM_COLOURS.len()],
            width: 2,
            points: pts
                .iter()
                .filter_map(|h| h.terms.get(k).map(|&v| (h.env_steps as f64, v)))
                .collect(),
        })
        .collect();
    series.push(Series {
        name: "total (episode return)".into(),
        colour: RED,
        width: 3,
        points: pts
            .iter()
            .map(|h| (h.env_steps as f64, h.mean_return.unwrap()))
            .collect(),
    });
    let caption = format!("{title}: reward over training");
    let chart = LineChart {
        caption: &caption,
        x_desc: "environment steps",
        y_desc: "mean per-episode sum",
        x_range: 0f64..x_max,
        y_range: (lo - pad)..(hi + pad),
        log_y: false,
        y_label_area: 70,
        legend: SeriesLabelPosition::LowerRight,
    };
    line_chart(path, &chart, &series)
}
