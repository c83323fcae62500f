//! Every object of the default set (all 418 in one model, 0.45 m apart on one box table,
//! the robot model's physics options, multiccd off as in the robot scene) compiles in MuJoCo and rests stably for
//! 1 s: it moves less than 1 cm sideways and 5 mm vertically, turns less than 5°, and ends
//! slower than 1 cm/s.

use fastgrasp_objects::geometry::{mat_from_quat, mat_mul};
use fastgrasp_objects::scene::{compile, table_scene};
use fastgrasp_objects::{TableSceneConfig, default_set};
use mujoco_rs::prelude::*;

#[test]
fn every_default_object_rests_stably_on_the_table_for_one_second() {
    let objects = default_set(0).unwrap();
    let refs: Vec<_> = objects.iter().collect();
    let scene = table_scene(&refs, &TableSceneConfig::default()).unwrap();
    let m = compile(&scene.xml, "stability").unwrap();
    assert_eq!(
        m.ffi().nbody as usize,
        1 + objects.len(),
        "world + one body per object"
    );
    let mut d = MjData::new(&m);
    let t0 = std::time::Instant::now();
    let steps = (1.0 / m.opt().timestep).round() as usize;
    for _ in 0..steps {
        d.step();
    }
    eprintln!(
        "{} objects, {steps} steps in {:.2} s",
        objects.len(),
        t0.elapsed().as_secs_f64()
    );
    let mut failures = Vec::new();
    for (k, o) in objects.iter().enumerate() {
        let q = &d.qpos()[7 * k..7 * k + 7];
        let v = &d.qvel()[6 * k..6 * k + 6];
        let p0 = scene.spawn[k];
        let dxy = ((q[0] - p0[0]).powi(2) + (q[1] - p0[1]).powi(2)).sqrt();
        let dz = q[2] - p0[2];
        let r = mat_from_quat([q[3], q[4], q[5], q[6]]);
        let rel = mat_mul(&r, &{
            let s = scene.rot;
            [
                [s[0][0], s[1][0], s[2][0]],
                [s[0][1], s[1][1], s[2][1]],
                [s[0][2], s[1][2], s[2][2]],
            ]
        });
        let angle = ((rel[0][0] + rel[1][1] + rel[2][2] - 1.0) / 2.0)
            .clamp(-1.0, 1.0)
            .acos();
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if !(dxy < 0.01 && dz.abs() < 0.005 && angle < 5f64.to_radians() && speed < 0.01) {
            failures.push(format!(
                "{}: dxy {dxy:.4} m, dz {dz:.4} m, tilt {:.1} deg, speed {speed:.4} m/s",
                o.id,
                angle.to_degrees()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} unstable objects:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
