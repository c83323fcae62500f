//! PNG pictures of grasps for a person to check: the object cloud (grey) and the hand (box
//! corners and face centres coloured per finger, fingertip pads as large dots) in three
//! orthographic views of the object frame (plotters bitmap backend, embedded DejaVu Sans).

use std::path::Path;

use fastgrasp_grasp::{Grasp, ObjectFrame};
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::error::SynthError;
use crate::hand::{HAND_GEOMS, HandModel};

fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

const FINGER_COLORS: [RGBColor; 5] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 140, 30),
    RGBColor(30, 60, 200),
    RGBColor(200, 120, 0),
    RGBColor(90, 90, 90),
];

/// Draw grasp `g` over `cloud` (object frame, m) into `path` (1200 × 420 px) titled `title`.
pub fn render_grasp(
    path: &Path,
    hand: &mut HandModel,
    cloud: &[[f64; 3]],
    g: &Grasp<ObjectFrame>,
    title: &str,
) -> Result<(), SynthError> {
    ensure_font();
    let err = |e: String| SynthError::io(path, format!("cannot draw: {e}"));
    let shape = hand.shape(&g.qpos);
    let r = g.rotation_matrix();
    let mut hand_pts: Vec<([f64; 3], usize)> = Vec::new();
    let mut pts = Vec::new();
    hand.sample_points(&shape, &mut pts);
    for (i, p) in pts.iter().enumerate() {
        let x = r * p + g.pos;
        hand_pts.push(([x.x, x.y, x.z], HAND_GEOMS[i / 14].1));
    }
    let pads: Vec<[f64; 3]> = hand
        .pad_points(&shape)
        .iter()
        .map(|(p, _)| {
            let x = r * p + g.pos;
            [x.x, x.y, x.z]
        })
        .collect();
    let root = BitMapBackend::new(path, (1200, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 18))
        .map_err(|e| err(e.to_string()))?;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in cloud.iter().chain(hand_pts.iter().map(|(p, _)| p)) {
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
    for (panel, (a, b, name)) in root.split_evenly((1, 3)).iter().zip(views) {
        let (ca, cb) = ((lo[a] + hi[a]) / 2.0, (lo[b] + hi[b]) / 2.0);
        let mut chart = ChartBuilder::on(panel)
            .caption(name, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(28)
            .y_label_area_size(48)
            .build_cartesian_2d(ca - span..ca + span, cb - span..cb + span)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_labels(5)
            .y_labels(5)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(
                cloud
                    .iter()
                    .map(|p| Circle::new((p[a], p[b]), 1, RGBColor(170, 170, 170).filled())),
            )
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(
                hand_pts
                    .iter()
                    .map(|(p, f)| Circle::new((p[a], p[b]), 2, FINGER_COLORS[*f].filled())),
            )
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(
                pads.iter()
                    .enumerate()
                    .map(|(f, p)| Circle::new((p[a], p[b]), 5, FINGER_COLORS[f].filled())),
            )
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
}
