//! Keyframe pictures of one evaluation trial (approach, first contact, lift/end) through the
//! snapshot renderer (MuJoCo over EGL). The trial is replayed from its id, so the pictures show
//! exactly the episode the harness scored.

use std::path::{Path, PathBuf};

use fastgrasp_env::FastGraspEnv;
use fastgrasp_sim::snapshot::{View, render_views};

use crate::trial::{TrialEvent, TrialRecord, TrialRunner};

/// Which moments were captured.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Keyframe {
    /// `approach` (palm within 0.5 m of the object in x), `first_contact` (first touch bit),
    /// `lift` (object 3 cm above its start height) or `end` (last step, when it never lifted).
    pub name: String,
    /// Policy step (0-based).
    pub step: u32,
    pub png: PathBuf,
}

fn views(env: &FastGraspEnv) -> [View; 2] {
    let l = env.layout();
    let d = env.data();
    let o = d.xipos()[l.body_object];
    let p = d.site_xpos()[l.site_palm_center];
    let look = [
        0.5 * (o[0] + p[0]),
        0.5 * (o[1] + p[1]),
        0.5 * (o[2] + p[2]),
    ];
    [
        View {
            lookat: look,
            distance: 1.4,
            azimuth: 235.0,
            elevation: -25.0,
        },
        View {
            lookat: look,
            distance: 0.8,
            azimuth: 300.0,
            elevation: -15.0,
        },
    ]
}

/// Replay `trial` and write `<out>/trial<id>_<name>.png` (two views each, `size` px square).
pub fn trial_keyframes(
    runner: &TrialRunner<'_>,
    trial: u64,
    out: &Path,
    size: u32,
) -> fastgrasp_core::Result<(TrialRecord, Vec<Keyframe>)> {
    std::fs::create_dir_all(out).map_err(|e| fastgrasp_core::Error::io(out, e))?;
    let mut frames: Vec<Keyframe> = Vec::new();
    let mut z0: Option<f64> = None;
    let mut err: Option<fastgrasp_core::Error> = None;
    let have = |n: &str, f: &[Keyframe]| f.iter().any(|k| k.name == n);
    let rec = runner.run_observed(trial, &mut |event, env| {
        let TrialEvent::Step { step, result } = event else {
            return;
        };
        let ended = result.end.is_some();
        if err.is_some() {
            return;
        }
        let l = env.layout().clone();
        let (o, p) = (
            env.data().xipos()[l.body_object],
            env.data().site_xpos()[l.site_palm_center],
        );
        let z_start = *z0.get_or_insert(o[2]);
        let mut shoot: Vec<&str> = Vec::new();
        if !have("approach", &frames) && (o[0] - p[0]).abs() < 0.5 {
            shoot.push("approach");
        }
        if !have("first_contact", &frames) && env.touch().iter().any(|&b| b) {
            shoot.push("first_contact");
        }
        if !have("lift", &frames) && o[2] > z_start + 0.03 {
            shoot.push("lift");
        }
        if ended && !have("lift", &frames) && !shoot.contains(&"lift") {
            shoot.push("end");
        }
        for name in shoot {
            let png = out.join(format!("trial{trial}_{name}.png"));
            let v = views(env);
            if let Err(e) = render_views(env.data_mut(), &v, size, size, &png) {
                err = Some(e);
                return;
            }
            frames.push(Keyframe {
                name: name.into(),
                step,
                png,
            });
        }
    })?;
    if let Some(e) = err {
        return Err(e);
    }
    Ok((rec, frames))
}
