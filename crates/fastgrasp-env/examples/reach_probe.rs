//! Probe of the whole-body reach: the palm pose at home for both joint-4 locks and the reach
//! verdict of canonical side, pitched and top-down grasps over a table (docs/robot.md).
//! `cargo run --release -p fastgrasp-env --example reach_probe`

use std::sync::Arc;

use fastgrasp_env::{EnvConfig, GraspPose, ModelBank, ReachParams, Reacher};
use fastgrasp_sim::Joint4Lock;
use fastgrasp_sim::mujoco_rs::prelude::*;
use nalgebra::{Matrix3, Rotation3, Vector3};

fn main() {
    for lock in [Joint4Lock::Link4Horizontal, Joint4Lock::LegacyTilted] {
        let mut cfg = EnvConfig::default();
        cfg.robot.joint4_lock = lock;
        if lock == Joint4Lock::LegacyTilted {
            // The robot of sessions 1–10: its home and action box with the old lock.
            cfg.robot.arm_home[4] = std::f64::consts::PI;
            cfg.robot.arm_action_half_range = [1.5, 1.2, 1.5, 1.5, 1.5];
        }
        let obj = fastgrasp_sim::primitives::box_object("probe", [0.05; 3], 0.1);
        let bank =
            Arc::new(ModelBank::for_robot(vec![obj], Default::default(), &cfg.robot).unwrap());
        let scene = bank.scene(0).unwrap();
        let l = &scene.layout;
        let mut d = MjData::new(&scene.model);
        for i in 0..5 {
            d.qpos_mut()[l.arm_qpos[i]] = cfg.robot.arm_home[i];
        }
        d.forward();
        let p = d.xpos()[l.body_palm];
        let r = Matrix3::from_row_slice(&d.xmat()[l.body_palm]);
        println!(
            "{lock:?}: q4 = {:.4}; palm at home {:.3?}, fingers (palm x) {:.2?}, thumb side (palm y) {:.2?}, normal (-z) {:.2?}",
            cfg.robot.q4(),
            p,
            r.column(0).as_slice(),
            r.column(1).as_slice(),
            (-r.column(2)).as_slice()
        );
        let table_top = 0.625;
        let mut reacher = Reacher::new(&scene, &cfg, table_top, ReachParams::default()).unwrap();
        let centre = Vector3::new(2.2, 0.62, table_top);
        let _ = Rotation3::<f64>::identity();
        for h in [0.02f64, 0.04, 0.08, 0.12, 0.16] {
            let mut line = format!("   grasp centre {:.0} cm above the table:", h * 100.0);
            for pitch_deg in [0.0f64, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0] {
                let mut ok = 0;
                let mut why = String::new();
                for yaw in [0.0f64, 0.8, -0.8, 1.6] {
                    let t = pitch_deg.to_radians();
                    let n = Vector3::new(0.0, t.cos(), -t.sin());
                    let x = Vector3::x();
                    let z = -n;
                    let y = z.cross(&x);
                    // Roll the hand about its normal by `yaw` (finger direction).
                    let rot = Matrix3::from_columns(&[x, y, z])
                        * Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
                    let gc = Vector3::from(fastgrasp_env::hand_posture::GRASP_CENTER_IN_PALM);
                    let target = centre + Vector3::new(0.0, 0.0, h);
                    let pos = target - rot * gc;
                    let res = reacher.check(&GraspPose {
                        pos,
                        rot,
                        qpos: [0.0; 16],
                    });
                    if res.reachable {
                        ok += 1;
                    } else if why.is_empty() {
                        why = format!(
                            "{:?}{}",
                            res.verdict,
                            res.contact.map(|c| format!(" {c}")).unwrap_or_default()
                        );
                    }
                }
                line += &format!(" | {pitch_deg:.0}°: {ok}/4");
                if std::env::var("WHY").is_ok() && !why.is_empty() {
                    line += &format!(" ({why})");
                }
            }
            println!("{line}");
        }
    }
}
