//! Physical sanity of the whole-body robot model (issue: the simulation, item 7).
//!
//! A closed LEAP posture around a 5 cm cube and a 6 cm cylinder must hold each object against
//! gravity for 2 s once its support is removed — with the base still and while the base drives
//! at 0.65 m/s. "Held" = still touched by ≥ 2 hand geoms, no more than 2 cm lower, and less than
//! 40 mm of in-palm displacement (the grasp creeps: measured 6–31 mm without MuJoCo's noslip
//! solver, 6–22 mm with `control.noslip_iterations` = 10, chaotic in the closing
//! time, see `hold_is_robust_to_the_closing_time`); the base must reach 1.3 m/s in 0.7 s ± 0.05 s; joint targets move no faster
//! than their rate limits (100°/s arm, 90°/s hand).

use std::sync::Arc;

use fastgrasp_core::ObjectModel;
use fastgrasp_env::config::ControlConfig;
use fastgrasp_env::hand_posture::{POWER_GRASP, close_on_object, object_in_palm, run_physics};
use fastgrasp_env::randomization::RandomizationConfig;
use fastgrasp_env::*;
use fastgrasp_sim::Part;
use fastgrasp_sim::primitives::{box_object, cylinder_object};

fn env_for(obj: ObjectModel) -> FastGraspEnv {
    env_with_noslip(obj, ControlConfig::default().noslip_iterations)
}

/// The env without randomization, MuJoCo's noslip solver at `noslip` iterations.
fn env_with_noslip(obj: ObjectModel, noslip: u32) -> FastGraspEnv {
    let bank = Arc::new(ModelBank::new(vec![obj], Default::default()).unwrap());
    let mut cfg = EnvConfig {
        randomization: RandomizationConfig::none(),
        ..Default::default()
    };
    cfg.control.noslip_iterations = noslip;
    let mut env = FastGraspEnv::new(
        Arc::new(cfg),
        bank,
        Arc::new(HeuristicGuidance),
        0,
        7,
        ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; OBS_DIM];
    env.reset(&mut obs).unwrap();
    env
}

/// Hold `obj` against the palm, close `posture` around it while it is supported (1.5 s),
/// remove the support and hold for 2 s (driving at `speed`, m/s); returns the object's
/// displacement in the palm frame (m) and whether it stayed within 2 cm of its height.
fn hold_test_with(obj: ObjectModel, speed: f64, posture: [f64; 16]) -> (f64, bool) {
    hold_test_close(
        obj,
        speed,
        posture,
        1.5,
        ControlConfig::default().noslip_iterations,
    )
    .0
}

/// As [`hold_test_with`] with the closing time as a parameter; also returns the slip after a
/// 0.25 s settling period (m).
fn hold_test_close(
    obj: ObjectModel,
    speed: f64,
    posture: [f64; 16],
    close_s: f64,
    noslip: u32,
) -> ((f64, bool), f64) {
    let half = obj.dims_m[0] / 2.0;
    let mut env = env_with_noslip(obj, noslip);
    let body = env.layout().body_object;
    let (mut filter, mut desired) = close_on_object(&mut env, half, posture, close_s);
    let start = object_in_palm(&env);
    let z0 = env.data().xipos()[body][2];
    desired.v_f = speed;
    run_physics(&mut env, &mut filter, &desired, 0.25, None);
    let settled = object_in_palm(&env);
    run_physics(&mut env, &mut filter, &desired, 1.75, None);
    if speed > 0.0 {
        let v = env.base_forward_velocity();
        assert!(
            (v - speed).abs() < 0.02,
            "base speed {v:.3} m/s, commanded {speed}"
        );
    }
    let end = object_in_palm(&env);
    let z1 = env.data().xipos()[body][2];
    let l = env.layout().clone();
    let touching = env
        .data()
        .contact()
        .iter()
        .filter(|c| {
            let (a, b) = (l.geom_part[c.geom1 as usize], l.geom_part[c.geom2 as usize]);
            matches!(
                (a, b),
                (Part::Object, Part::Hand) | (Part::Hand, Part::Object)
            )
        })
        .count();
    (
        ((end - start).norm(), z1 > z0 - 0.02 && touching >= 2),
        (end - settled).norm(),
    )
}

#[test]
fn hold_is_robust_to_the_closing_time() {
    for close_s in [1.2, 1.4, 1.6] {
        for obj in [
            box_object("cube5", [0.05; 3], 0.10),
            cylinder_object("cyl6", 0.06, 0.12, 0.20),
        ] {
            let id = obj.id.clone();
            let noslip = ControlConfig::default().noslip_iterations;
            let ((slip, held), after) = hold_test_close(obj, 0.0, POWER_GRASP, close_s, noslip);
            println!(
                "close {close_s} s, {id}: {:.1} mm in 2 s ({:.1} mm after 0.25 s settling), held {held}",
                slip * 1e3,
                after * 1e3
            );
            assert!(
                held && slip < 0.04,
                "{id} closed for {close_s} s: held {held}, moved {:.1} mm",
                slip * 1e3
            );
        }
    }
}

/// MuJoCo's soft contacts let a held object creep out of a closed hand; the noslip solver
/// (`control.noslip_iterations`, default 10) stops most of it. Measured in the palm frame over
/// the 1.75 s after a 0.25 s settling (base still, support removed), with the object contacts'
/// condim 6 and the fingertips' torsional friction (docs/decisions.md "object contacts"): the
/// 6 cm cylinder creeps 16.5–16.6 mm without noslip and 3.4–3.7 mm with 10 iterations; the 5 cm
/// cube 2.0–2.1 mm without and 2.5–2.9 mm with (at condim 3, 6–9 mm without: the torsional
/// friction now holds the cube on its own, so only the cylinder shows the solver's effect).
#[test]
fn noslip_stops_held_objects_creeping_out_of_the_hand() {
    // (object, whether the contacts alone hold it: then only its creep with noslip is bounded
    // against the solver's absence).
    let mut seen = Vec::new();
    for (obj, held_without_noslip) in [
        (box_object("cube5", [0.05; 3], 0.10), true),
        (cylinder_object("cyl6", 0.06, 0.12, 0.20), false),
    ] {
        let id = obj.id.clone();
        let (mut off, mut on) = (0.0f64, 0.0f64);
        for close_s in [1.4, 1.6] {
            let creep = |n| hold_test_close(obj.clone(), 0.0, POWER_GRASP, close_s, n).1;
            let (a, b) = (creep(0), creep(ControlConfig::default().noslip_iterations));
            println!(
                "{id}, closed {close_s} s: creep after settling {:.1} mm without noslip, {:.1} mm with",
                a * 1e3,
                b * 1e3
            );
            off = off.max(a);
            on = on.max(b);
        }
        seen.push((id, held_without_noslip, off, on));
    }
    for (id, held_without_noslip, off, on) in seen {
        assert!(
            on < 0.005,
            "{id}: crept {:.1} mm with noslip (limit 5 mm)",
            on * 1e3
        );
        if held_without_noslip {
            assert!(
                off < 0.005,
                "{id}: crept {:.1} mm without noslip: the contacts' torsional friction no longer holds it?",
                off * 1e3
            );
        } else {
            assert!(
                off > 2.0 * on,
                "{id}: {:.1} mm without noslip against {:.1} mm with: the solver no longer matters?",
                off * 1e3,
                on * 1e3
            );
        }
    }
}

fn hold_test(obj: ObjectModel, speed: f64) -> (f64, bool) {
    hold_test_with(obj, speed, POWER_GRASP)
}

#[test]
fn closed_hand_holds_5cm_cube_and_6cm_cylinder_for_2s_base_still() {
    for obj in [
        box_object("cube5", [0.05; 3], 0.10),
        cylinder_object("cyl6", 0.06, 0.12, 0.20),
    ] {
        let id = obj.id.clone();
        let (slip, up) = hold_test(obj, 0.0);
        println!("{id}: slip {:.1} mm", slip * 1e3);
        assert!(
            up && slip < 0.04,
            "{id}: held {up}, moved {:.1} mm in the palm frame over 2 s (limit 40 mm)",
            slip * 1e3
        );
    }
}

#[test]
fn closed_hand_holds_while_base_drives_at_0_65_m_s() {
    for obj in [
        box_object("cube5", [0.05; 3], 0.10),
        cylinder_object("cyl6", 0.06, 0.12, 0.20),
    ] {
        let id = obj.id.clone();
        let (slip, up) = hold_test(obj, 0.65);
        println!("{id} @0.65 m/s: slip {:.1} mm", slip * 1e3);
        assert!(
            up && slip < 0.04,
            "{id}: held {up}, moved {:.1} mm in the palm frame at 0.65 m/s (limit 40 mm)",
            slip * 1e3
        );
    }
}

#[test]
fn base_reaches_1_3_m_s_in_0_7_s() {
    let mut env = env_for(box_object("cube5", [0.05; 3], 0.10));
    let mut obs = vec![0f32; OBS_DIM];
    let mut a = vec![0f32; ACT_DIM];
    a[0] = 1.0; // full forward
    let dt = env.config().control.policy_dt();
    let mut t_reach = None;
    for k in 1..=30 {
        env.step(&a, &mut obs);
        let v = env.base_forward_velocity();
        if t_reach.is_none() && v >= 0.98 * 1.3 {
            t_reach = Some(k as f64 * dt);
        }
    }
    let t = t_reach.expect("base never reached 98 % of 1.3 m/s in 2 s");
    println!("time to 98 % of 1.3 m/s: {t:.3} s");
    assert!(
        (t - 0.7).abs() <= 0.05 + dt,
        "0 → 1.3 m/s took {t:.3} s, expected 0.7 ± 0.05 s"
    );
    let v = env.base_forward_velocity();
    assert!(
        (v - 1.3).abs() < 0.02,
        "steady speed {v:.3} m/s, expected 1.3"
    );
}

#[test]
fn joint_targets_move_no_faster_than_their_limits() {
    let mut env = env_for(box_object("cube5", [0.05; 3], 0.10));
    let l = env.layout().clone();
    let mut obs = vec![0f32; OBS_DIM];
    // Step every arm and hand target to the far end of its range.
    let mut a = vec![0f32; ACT_DIM];
    for v in a.iter_mut().skip(2) {
        *v = 1.0;
    }
    let dt = env.config().control.policy_dt();
    let mut prev_q: Vec<f64> = l
        .arm_qpos
        .iter()
        .chain(l.hand_qpos.iter())
        .map(|&i| env.data().qpos()[i])
        .collect();
    let mut prev_t = *env.sent_commands();
    let mut max_arm: f64 = 0.0;
    let mut max_hand: f64 = 0.0;
    for _ in 0..10 {
        if env.step(&a, &mut obs).end.is_some() {
            break;
        }
        let t = *env.sent_commands();
        for i in 0..5 {
            max_arm = max_arm.max((t.arm[i] - prev_t.arm[i]).abs() / dt);
        }
        for i in 0..16 {
            max_hand = max_hand.max((t.hand[i] - prev_t.hand[i]).abs() / dt);
        }
        prev_t = t;
        let q: Vec<f64> = l
            .arm_qpos
            .iter()
            .chain(l.hand_qpos.iter())
            .map(|&i| env.data().qpos()[i])
            .collect();
        for (i, (a1, a0)) in q.iter().zip(&prev_q).enumerate() {
            let rate = (a1 - a0).abs() / dt;
            let lim = if i < 5 { 100f64 } else { 90f64 }.to_radians();
            assert!(
                rate <= lim * 1.10,
                "joint {i} moved at {:.1} deg/s (limit {:.0} deg/s + 10 % tracking overshoot)",
                rate.to_degrees(),
                lim.to_degrees()
            );
        }
        prev_q = q;
    }
    println!(
        "max target rates: arm {:.1} deg/s, hand {:.1} deg/s",
        max_arm.to_degrees(),
        max_hand.to_degrees()
    );
    assert!(
        max_arm <= 100f64.to_radians() + 1e-9 && max_arm > 90f64.to_radians(),
        "arm target rate {:.2} deg/s",
        max_arm.to_degrees()
    );
    assert!(
        max_hand <= 90f64.to_radians() + 1e-9 && max_hand > 80f64.to_radians(),
        "hand target rate {:.2} deg/s",
        max_hand.to_degrees()
    );
}

/// The grid search that chose `POWER_GRASP` (run by hand; prints the best postures).
#[test]
#[ignore]
fn search_grasp() {
    let mut res = vec![];
    for cmc in [0.8, 1.2, 1.6, 2.0] {
        for axl in [0.0, 0.5, 1.0, 1.5] {
            for mcp in [0.0, 0.5, 1.0] {
                for ipl in [0.0, 0.6] {
                    for sflex in [0.8, 1.1] {
                        let mut c = [0.0; 16];
                        for f in 0..3 {
                            c[4 * f] = sflex;
                            c[4 * f + 2] = sflex;
                            c[4 * f + 3] = 0.7 * sflex;
                        }
                        c[12..16].copy_from_slice(&[cmc, axl, mcp, ipl]);
                        let (a, ua) = hold_test_with(box_object("cube5", [0.05; 3], 0.10), 0.0, c);
                        let (b, ub) =
                            hold_test_with(cylinder_object("cyl6", 0.06, 0.12, 0.20), 0.0, c);
                        res.push((
                            a.max(b) + if ua && ub { 0.0 } else { 1.0 },
                            sflex,
                            [cmc, axl, mcp, ipl],
                            a,
                            b,
                        ));
                    }
                }
            }
        }
    }
    res.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    for r in res.iter().take(10) {
        println!("{r:?}");
    }
}
