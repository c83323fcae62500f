//! MuJoCo's warnings are routed: counted by `mujoco_messages()`, no `MUJOCO_LOG.TXT` written.

use fastgrasp_sim::mj_log::{mujoco_messages, route_mujoco_log};
use fastgrasp_sim::*;
use mujoco_rs::prelude::*;

#[test]
fn an_instability_warning_is_counted_not_written_to_a_file() {
    route_mujoco_log();
    let dir = tempfile::tempdir().unwrap();
    std::env::set_current_dir(dir.path()).unwrap();
    let xml = scene_xml(
        &primitives::box_object("c", [0.05; 3], 0.1),
        &TableGeometry::default(),
    )
    .unwrap();
    let m = MjModel::from_xml_string(&xml).unwrap();
    let mut d = MjData::new(&m);
    let before = mujoco_messages();
    d.qvel_mut()[0] = f64::NAN;
    d.step();
    assert!(
        mujoco_messages() > before,
        "the NaN velocity warning must reach the handler"
    );
    assert!(
        !dir.path().join("MUJOCO_LOG.TXT").exists(),
        "no log file in the working directory"
    );
}
