//! Write an [`Episode`] as a rerun `.rrd` file (feature `rerun`), on the timeline `sim_time`
//! (s, one frame per 15 Hz policy step):
//!
//! - `world/robot/<body>`: each robot body's world pose per step, its primitive geoms (static,
//!   body frame) and a labelled origin point; `world/scene/table` likewise;
//! - `world/object`: the object's pose per step, `world/object/mesh` its surface mesh;
//! - `world/cloud`: the episode point cloud the grasp pipeline saw (at t = 0);
//! - `world/candidates` (palm centres) + `world/candidates/approach` (palm normals), and
//!   `world/candidates/chosen`: the pipeline's pick; `world/guidance` (+ `/approach`): the
//!   guidance the env used;
//! - `world/paths/palm`, `world/paths/object`: the whole episode's paths;
//! - `tactile/<bit>` (0 / 1), `reward/<term>`, `reward/total`, `state/base_speed`,
//!   `state/object_height` as scalars; `episode`: a text summary.

use std::path::{Path, PathBuf};

use fastgrasp_core::Error;
use rerun::{
    Arrows3D, Boxes3D, Capsules3D, Color, Cylinders3D, Ellipsoids3D, FillMode, LineStrips3D,
    Mesh3D, Points3D, Quaternion, RecordingStream, RecordingStreamBuilder, Scalars, TextDocument,
    Transform3D, ViewCoordinates,
};

use crate::bodies::{GeomInfo, Pose, Shape};
use crate::candidates::HandPose;
use crate::episode::{Episode, TACTILE_NAMES};
use crate::out_path::{check_out, partial_path};

/// The timeline of every temporal entity (seconds of simulated time).
pub const TIMELINE: &str = "sim_time";

/// What was written.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RrdInfo {
    pub path: PathBuf,
    /// File size (bytes).
    pub bytes: u64,
    /// Frames on the timeline (reset + one per policy step).
    pub frames: usize,
    /// Entity paths logged.
    pub entities: usize,
}

type Res<T> = Result<T, String>;

fn f3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

/// MuJoCo (w, x, y, z) → rerun (x, y, z, w).
fn quat(q: [f64; 4]) -> Quaternion {
    Quaternion::from_xyzw([q[1] as f32, q[2] as f32, q[3] as f32, q[0] as f32])
}

fn rgba(c: [f32; 4]) -> Color {
    let u = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color::from_unmultiplied_rgba(u(c[0]), u(c[1]), u(c[2]), u(c[3]))
}

fn transform(p: &Pose) -> Transform3D {
    Transform3D::from_translation_rotation(f3(p.pos), quat(p.quat))
}

/// Counts the entity paths it logs to.
struct Logger {
    rec: RecordingStream,
    paths: std::collections::BTreeSet<String>,
}

impl Logger {
    fn log<A: rerun::AsComponents>(&mut self, path: &str, a: &A) -> Res<()> {
        self.paths.insert(path.to_string());
        self.rec
            .log(path, a)
            .map_err(|e| format!("rerun log `{path}`: {e}"))
    }
    fn log_static<A: rerun::AsComponents>(&mut self, path: &str, a: &A) -> Res<()> {
        self.paths.insert(path.to_string());
        self.rec
            .log_static(path, a)
            .map_err(|e| format!("rerun log `{path}`: {e}"))
    }
    fn scalar(&mut self, path: &str, v: f64) -> Res<()> {
        self.log(path, &Scalars::single(v))
    }
}

/// The static geoms of one body, one archetype batch per shape kind.
fn log_geoms(l: &mut Logger, base: &str, geoms: &[GeomInfo]) -> Res<()> {
    let of = |pick: fn(&Shape) -> bool| geoms.iter().filter(move |g| pick(&g.shape));
    let boxes: Vec<_> = of(|s| matches!(s, Shape::Box { .. })).collect();
    if !boxes.is_empty() {
        let half = boxes.iter().map(|g| match g.shape {
            Shape::Box { half } => f3(half),
            _ => unreachable!(),
        });
        l.log_static(
            &format!("{base}/geoms/boxes"),
            &Boxes3D::from_half_sizes(half)
                .with_centers(boxes.iter().map(|g| f3(g.local.pos)))
                .with_quaternions(boxes.iter().map(|g| quat(g.local.quat)))
                .with_colors(boxes.iter().map(|g| rgba(g.rgba)))
                .with_fill_mode(FillMode::Solid),
        )?;
    }
    let ell: Vec<_> = of(|s| matches!(s, Shape::Sphere { .. } | Shape::Ellipsoid { .. })).collect();
    if !ell.is_empty() {
        let half = ell.iter().map(|g| match g.shape {
            Shape::Sphere { radius } => f3([radius; 3]),
            Shape::Ellipsoid { half } => f3(half),
            _ => unreachable!(),
        });
        l.log_static(
            &format!("{base}/geoms/ellipsoids"),
            &Ellipsoids3D::from_half_sizes(half)
                .with_centers(ell.iter().map(|g| f3(g.local.pos)))
                .with_quaternions(ell.iter().map(|g| quat(g.local.quat)))
                .with_colors(ell.iter().map(|g| rgba(g.rgba)))
                .with_fill_mode(FillMode::Solid),
        )?;
    }
    let cyl: Vec<_> = of(|s| matches!(s, Shape::Cylinder { .. })).collect();
    if !cyl.is_empty() {
        let (len, rad): (Vec<f32>, Vec<f32>) = cyl
            .iter()
            .map(|g| match g.shape {
                Shape::Cylinder {
                    radius,
                    half_length,
                } => (2.0 * half_length as f32, radius as f32),
                _ => unreachable!(),
            })
            .unzip();
        l.log_static(
            &format!("{base}/geoms/cylinders"),
            &Cylinders3D::from_lengths_and_radii(len, rad)
                .with_centers(cyl.iter().map(|g| f3(g.local.pos)))
                .with_quaternions(cyl.iter().map(|g| quat(g.local.quat)))
                .with_colors(cyl.iter().map(|g| rgba(g.rgba)))
                .with_fill_mode(FillMode::Solid),
        )?;
    }
    let cap: Vec<_> = of(|s| matches!(s, Shape::Capsule { .. })).collect();
    if !cap.is_empty() {
        // rerun capsules run from their translation along +z; MuJoCo's are centred.
        let mut len = Vec::new();
        let mut rad = Vec::new();
        let mut start = Vec::new();
        for g in &cap {
            if let Shape::Capsule {
                radius,
                half_length,
            } = g.shape
            {
                len.push(2.0 * half_length as f32);
                rad.push(radius as f32);
                let d = g.local.rotate([0.0, 0.0, -half_length]);
                let p = g.local.pos;
                start.push(f3([p[0] + d[0], p[1] + d[1], p[2] + d[2]]));
            }
        }
        l.log_static(
            &format!("{base}/geoms/capsules"),
            &Capsules3D::from_lengths_and_radii(len, rad)
                .with_translations(start)
                .with_quaternions(cap.iter().map(|g| quat(g.local.quat)))
                .with_colors(cap.iter().map(|g| rgba(g.rgba))),
        )?;
    }
    Ok(())
}

fn hand_arrows(hands: &[&HandPose], length: f64) -> Arrows3D {
    Arrows3D::from_vectors(hands.iter().map(|h| f3(h.approach.map(|v| v * length))))
        .with_origins(hands.iter().map(|h| f3(h.centre)))
}

fn summary_markdown(ep: &Episode) -> String {
    let r = &ep.record;
    let mut s = format!(
        "# FastGrasp trial {}\n\n\
         - object: `{}` (trial k = {} of it)\n\
         - controller: `{}`; guidance: `{}`; point cloud: {}\n\
         - outcome: **{}**{} after {} steps ({:.2} s), HO.D. {}\n",
        r.trial,
        ep.object_id,
        r.k,
        ep.controller,
        ep.guidance_source,
        ep.point_cloud,
        r.reason,
        if r.detail.is_empty() {
            String::new()
        } else {
            format!(" ({})", r.detail)
        },
        r.length,
        r.length as f64 * ep.policy_dt,
        r.hod_cm
            .map(|h| format!("{h:.2} cm"))
            .unwrap_or_else(|| "-".into()),
    );
    match (&ep.candidates, &ep.candidates_error) {
        (Some(c), _) => {
            s += &format!(
                "- candidates: {} from `{}` on a {}-point cloud; chosen #{}{}\n",
                c.grasps.len(),
                c.source,
                c.cloud.len(),
                c.chosen,
                if ep.guidance_is_chosen {
                    " = the episode's guidance"
                } else {
                    " (not the episode's guidance: `world/guidance` is the env's own)"
                },
            )
        }
        (None, Some(e)) => s += &format!("- candidates: none ({e})\n"),
        (None, None) => {}
    }
    s
}

fn log_episode(ep: &Episode, path: &Path) -> Res<usize> {
    let rec = RecordingStreamBuilder::new("fastgrasp")
        .recording_name(format!("trial{}_{}", ep.record.trial, ep.object_id))
        .enabled(true)
        .save(path)
        .map_err(|e| format!("cannot start a recording into {}: {e}", path.display()))?;
    let mut l = Logger {
        rec,
        paths: Default::default(),
    };
    l.log_static("world", &ViewCoordinates::RIGHT_HAND_Z_UP())?;
    l.log_static(
        "episode",
        &TextDocument::new(summary_markdown(ep)).with_media_type(rerun::MediaType::markdown()),
    )?;
    // Static geometry: bodies in their own frames, the object mesh in the object frame.
    for b in &ep.bodies.bodies {
        let base = b.entity_path();
        log_geoms(&mut l, &base, &b.geoms)?;
        l.log_static(
            &format!("{base}/origin"),
            &Points3D::new([[0.0f32; 3]])
                .with_radii([0.004f32])
                .with_labels([b.name.as_str()])
                .with_colors([Color::from_rgb(240, 240, 240)]),
        )?;
    }
    if !ep.object_faces.is_empty() {
        l.log_static(
            "world/object/mesh",
            &Mesh3D::new(ep.object_vertices.iter().map(|v| f3(*v)))
                .with_triangle_indices(ep.object_faces.iter().copied())
                .with_albedo_factor(rerun::Rgba32::from_rgb(220, 120, 60)),
        )?;
    }
    // Episode start: the pipeline's view and the guidance.
    l.rec.set_duration_secs(TIMELINE, 0.0);
    if let Some(c) = &ep.candidates {
        l.log(
            "world/cloud",
            &Points3D::new(c.cloud.iter().map(|p| f3(*p)))
                .with_radii([0.002f32])
                .with_colors([Color::from_rgb(90, 170, 255)]),
        )?;
        let hands: Vec<&HandPose> = c.grasps.iter().collect();
        l.log(
            "world/candidates",
            &Points3D::new(hands.iter().map(|h| f3(h.centre)))
                .with_radii([0.003f32])
                .with_colors([Color::from_rgb(200, 200, 90)]),
        )?;
        l.log(
            "world/candidates/approach",
            &hand_arrows(&hands, 0.03)
                .with_radii([0.0008f32])
                .with_colors([Color::from_rgb(200, 200, 90)]),
        )?;
        let chosen = &c.grasps[c.chosen];
        l.log(
            "world/candidates/chosen",
            &Points3D::new([f3(chosen.centre)])
                .with_radii([0.007f32])
                .with_labels([format!("chosen #{}", c.chosen)])
                .with_colors([Color::from_rgb(40, 220, 90)]),
        )?;
        l.log(
            "world/candidates/chosen/approach",
            &hand_arrows(&[chosen], 0.06)
                .with_radii([0.002f32])
                .with_colors([Color::from_rgb(40, 220, 90)]),
        )?;
    }
    let g = &ep.guidance;
    l.log(
        "world/guidance",
        &Points3D::new([f3(g.centre)])
            .with_radii([0.008f32])
            .with_labels([format!("guidance ({})", ep.guidance_source)])
            .with_colors([Color::from_rgb(255, 60, 200)]),
    )?;
    l.log(
        "world/guidance/approach",
        &hand_arrows(&[g], 0.08)
            .with_radii([0.0025f32])
            .with_colors([Color::from_rgb(255, 60, 200)]),
    )?;
    // One frame per policy step.
    let palm = ep.bodies.bodies.iter().position(|b| b.name == "palm");
    for f in &ep.frames {
        l.rec.set_duration_secs(TIMELINE, f.time_s);
        for (b, p) in ep.bodies.bodies.iter().zip(&f.bodies) {
            if f.step == 0 || b.group == crate::bodies::BodyGroup::Robot {
                l.log(&b.entity_path(), &transform(p))?;
            }
        }
        l.log("world/object", &transform(&f.object))?;
        for (name, bit) in TACTILE_NAMES.iter().zip(f.touch) {
            l.scalar(&format!("tactile/{name}"), if bit { 1.0 } else { 0.0 })?;
        }
        if f.step > 0 {
            for (name, v) in ep.term_names.iter().zip(f.terms) {
                l.scalar(&format!("reward/{name}"), v)?;
            }
            l.scalar("reward/total", f.reward)?;
        }
        l.scalar("state/base_speed", f.base_speed)?;
        l.scalar("state/object_height", f.object.pos[2] - ep.table_top)?;
    }
    let strip = |pts: Vec<[f32; 3]>, c: Color| {
        LineStrips3D::new([pts])
            .with_radii([0.0015f32])
            .with_colors([c])
    };
    if let Some(pi) = palm {
        let pts = ep.frames.iter().map(|f| f3(f.bodies[pi].pos)).collect();
        l.log_static(
            "world/paths/palm",
            &strip(pts, Color::from_rgb(255, 60, 200)),
        )?;
    }
    let pts = ep.frames.iter().map(|f| f3(f.object.pos)).collect();
    l.log_static(
        "world/paths/object",
        &strip(pts, Color::from_rgb(220, 120, 60)),
    )?;
    l.rec
        .flush_blocking()
        .map_err(|e| format!("rerun flush into {}: {e}", path.display()))?;
    let n = l.paths.len();
    // Dropping the last handle closes the file sink (it joins its writer thread).
    drop(l);
    Ok(n)
}

/// Write `ep` to `out` (a `.rrd` path; refused when it exists unless `force`). The file is
/// written to `<out>.partial` and renamed when complete.
pub fn write_rrd(ep: &Episode, out: &Path, force: bool) -> fastgrasp_core::Result<RrdInfo> {
    check_out(out, force)?;
    let tmp = partial_path(out);
    let entities = match log_episode(ep, &tmp) {
        Ok(n) => n,
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            return Err(Error::Other(e));
        }
    };
    std::fs::rename(&tmp, out).map_err(|e| Error::io(out, e))?;
    let bytes = std::fs::metadata(out).map_err(|e| Error::io(out, e))?.len();
    Ok(RrdInfo {
        path: out.to_path_buf(),
        bytes,
        frames: ep.frames.len(),
        entities,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mujoco_quaternions_become_rerun_xyzw() {
        assert_eq!(quat([0.5, 0.1, 0.2, 0.3]).xyzw(), [0.1, 0.2, 0.3, 0.5]);
    }

    #[test]
    fn colors_are_clamped_bytes() {
        assert_eq!(
            rgba([1.0, 0.5, -1.0, 2.0]),
            Color::from_unmultiplied_rgba(255, 128, 0, 255)
        );
    }
}
