//! PNG pictures of grasps for a person to check: the object cloud (grey) and the hand (box
//! corners and face centres coloured per finger, fingertip pads as large dots) in three
//! orthographic views of the object frame (`fastgrasp_core::plot::three_views`).

use std::path::Path;

use fastgrasp_core::plot::{ViewStyle, three_views};
use fastgrasp_grasp::{Grasp, ObjectFrame};
use plotters::prelude::*;

use crate::error::SynthError;
use crate::hand::{HAND_GEOMS, HandModel};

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
    let style = ViewStyle {
        title: 18,
        caption: 15,
        x_label_area: 28,
        y_label_area: 48,
    };
    let bounds = cloud.iter().chain(hand_pts.iter().map(|(p, _)| p));
    three_views(path, title, &style, bounds, |chart, a, b| {
        chart.draw_series(
            cloud
                .iter()
                .map(|p| Circle::new((p[a], p[b]), 1, RGBColor(170, 170, 170).filled())),
        )?;
        chart.draw_series(
            hand_pts
                .iter()
                .map(|(p, f)| Circle::new((p[a], p[b]), 2, FINGER_COLORS[*f].filled())),
        )?;
        chart.draw_series(
            pads.iter()
                .enumerate()
                .map(|(f, p)| Circle::new((p[a], p[b]), 5, FINGER_COLORS[f].filled())),
        )?;
        Ok(())
    })
    .map_err(|e| SynthError::io(path, format!("cannot draw: {}", e.detail())))
}
