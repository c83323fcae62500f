//! The `fastgrasp sim snapshot` pictures: the scene at reset (robot, table, object) and the
//! hand closed on the 5 cm cube.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use fastgrasp_sim::snapshot::{View, render_views};

use crate::config::EnvConfig;
use crate::env::{FastGraspEnv, ObjectSchedule};
use crate::guidance::HeuristicGuidance;
use crate::hand_posture::{POWER_GRASP, close_on_object, palm_frame};
use crate::model_bank::ModelBank;

/// Render `<out>` (scene: overview, side view, hand close-up) and `<out stem>_grasp.png`
/// (the hand closed on a 5 cm cube, three views). Returns both paths.
pub fn scene_and_grasp_pictures(
    cfg: EnvConfig,
    bank: Arc<ModelBank>,
    out: &Path,
    size: u32,
    seed: u64,
) -> fastgrasp_core::Result<(PathBuf, PathBuf)> {
    let cfg = Arc::new(cfg);
    let mut env = FastGraspEnv::new(
        cfg.clone(),
        bank.clone(),
        Arc::new(HeuristicGuidance),
        0,
        seed,
        ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; env.obs_len()];
    env.reset(&mut obs)?;
    let l = env.layout().clone();
    let obj = env.data().xipos()[l.body_object];
    let (palm, _) = palm_frame(&env);
    let views = [
        View {
            lookat: [1.1, 0.3, 0.4],
            distance: 3.6,
            azimuth: 140.0,
            elevation: -22.0,
        },
        View {
            lookat: [1.1, 0.3, 0.5],
            distance: 3.0,
            azimuth: 270.0,
            elevation: -8.0,
        },
        View {
            lookat: [0.5 * (palm.x + obj[0]), 0.5 * (palm.y + obj[1]), palm.z],
            distance: 1.6,
            azimuth: 240.0,
            elevation: -25.0,
        },
    ];
    render_views(env.data_mut(), &views, size, size, out)?;
    // The hand closed on the cube.
    let cube = fastgrasp_sim::primitives::box_object("snapshot_cube5", [0.05; 3], 0.1);
    let bank = Arc::new(ModelBank::with_q4(vec![cube], *bank.table(), bank.q4())?);
    let mut env = FastGraspEnv::new(
        cfg,
        bank,
        Arc::new(HeuristicGuidance),
        0,
        seed,
        ObjectSchedule::Fixed(0),
    );
    env.reset(&mut obs)?;
    let (mut filter, desired) = close_on_object(&mut env, 0.025, POWER_GRASP, 1.5);
    crate::hand_posture::run_physics(&mut env, &mut filter, &desired, 0.5, None);
    let (palm, _) = palm_frame(&env);
    let c = [palm.x, palm.y, palm.z];
    let gviews = [
        View {
            lookat: c,
            distance: 0.45,
            azimuth: 135.0,
            elevation: -60.0,
        },
        View {
            lookat: c,
            distance: 0.45,
            azimuth: 180.0,
            elevation: -40.0,
        },
        View {
            lookat: c,
            distance: 0.45,
            azimuth: 0.0,
            elevation: 10.0,
        },
    ];
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("scene");
    let gpath = out.with_file_name(format!("{stem}_grasp.png"));
    render_views(env.data_mut(), &gviews, size, size, &gpath)?;
    Ok((out.to_path_buf(), gpath))
}
