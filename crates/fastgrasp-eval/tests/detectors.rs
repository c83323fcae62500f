//! The env's success and HO.D. detectors (paper §V-A) on scripted episodes, as the harness
//! reads them: the hand closes `POWER_GRASP` on an object held against the palm
//! (`close_on_object`), the support is removed, and env steps run on with
//! (a) the grasp kept: success after the 2 s hold, HO.D. under 4 cm (the held-object creep bound of
//!     `fastgrasp-env/tests/physics_sanity.rs`: the grasp creeps 6–31 mm over 2 s);
//! (b) the hand opened: the object drops, no success;
//! (c) a force ramp pulling the object 3 cm along the palm (it springs back to ≈ 2 cm): HO.D.
//!     equals that palm-frame slide (within 1 cm, the settling before the pull), ≥ 1.5 cm.

use std::sync::Arc;

use fastgrasp_core::ObjectModel;
use fastgrasp_env::hand_posture::{POWER_GRASP, close_on_object, object_in_palm, palm_frame};
use fastgrasp_env::randomization::RandomizationConfig;
use fastgrasp_env::*;
use fastgrasp_sim::primitives::{box_object, cylinder_object};

/// The scenarios' robot: the pre-reach-fix arm (joint 4 at −π/2, its home and action box), on
/// which the pull of (c) was calibrated (on the link-4-horizontal arm the same ramp tears the
/// cube 6.6 cm out). The detectors read the hand and the object only.
fn scenario_config() -> EnvConfig {
    let mut cfg = EnvConfig {
        randomization: RandomizationConfig::none(),
        ..Default::default()
    };
    cfg.robot.joint4_lock = fastgrasp_sim::Joint4Lock::LegacyTilted;
    cfg.robot.arm_home[4] = std::f64::consts::PI;
    cfg.robot.arm_action_half_range = [1.5, 1.2, 1.5, 1.5, 1.5];
    cfg
}

fn env_for(obj: ObjectModel) -> FastGraspEnv {
    let cfg = scenario_config();
    let bank = Arc::new(ModelBank::for_robot(vec![obj], Default::default(), &cfg.robot).unwrap());
    let mut env = FastGraspEnv::new(
        Arc::new(cfg),
        bank,
        Arc::new(HeuristicGuidance),
        0,
        3,
        ObjectSchedule::Fixed(0),
    );
    let mut obs = vec![0f32; OBS_DIM];
    env.reset(&mut obs).unwrap();
    env
}

/// The action that holds the arm at its current targets and the hand at `hand` (rad).
fn hold_action(env: &FastGraspEnv, hand: &[f64; 16]) -> [f32; ACT_DIM] {
    let cfg = env.config();
    let l = env.layout();
    let sent = env.sent_commands();
    let mut a = [0f32; ACT_DIM];
    for i in 0..5 {
        a[2 + i] =
            ((sent.arm[i] - cfg.robot.arm_home[i]) / cfg.robot.arm_action_half_range[i]) as f32;
    }
    for i in 0..16 {
        let [lo, hi] = l.hand_range[i];
        a[7 + i] = (2.0 * (hand[i] - lo) / (hi - lo) - 1.0) as f32;
    }
    a
}

struct Outcome {
    summary: EpisodeSummary,
    /// Object centre in the palm frame at the end (m).
    end_in_palm: nalgebra::Vector3<f64>,
}

/// Policy step at which the pull starts (the grasp has settled by then).
const PULL_FROM: u32 = 5;

/// Close on `obj`, then step with `hand` posture; `pull(step, env)` may apply forces.
fn scripted(
    obj: ObjectModel,
    hand: [f64; 16],
    mut pull: impl FnMut(u32, &mut FastGraspEnv),
) -> Outcome {
    let half = obj.dims_m[0] / 2.0;
    let mut env = env_for(obj);
    let (filter, _desired) = close_on_object(&mut env, half, POWER_GRASP, 1.5);
    env.set_sent_commands(filter.sent);
    let mut obs = vec![0f32; OBS_DIM];
    for k in 0..200u32 {
        pull(k, &mut env);
        let a = hold_action(&env, &hand);
        let r = env.step(&a, &mut obs);
        if r.end.is_some() {
            return Outcome {
                summary: env.last_summary().unwrap().clone(),
                end_in_palm: object_in_palm(&env),
            };
        }
    }
    panic!("episode did not end in 200 steps");
}

#[test]
fn held_cube_and_cylinder_succeed_with_hod_under_4_cm() {
    for obj in [
        box_object("cube5", [0.05; 3], 0.10),
        cylinder_object("cyl6", 0.06, 0.12, 0.20),
    ] {
        let id = obj.id.clone();
        let o = scripted(obj, POWER_GRASP, |_, _| {});
        let hod = o.summary.hod_cm.expect("the hand touched the object");
        println!(
            "{id}: reason {:?} after {} steps, HO.D. {hod:.2} cm",
            o.summary.reason, o.summary.length
        );
        assert!(
            o.summary.success,
            "{id}: held object must succeed, got {:?}",
            o.summary.reason
        );
        // 2 s hold at 15 Hz = 30 policy steps (plus at most the step that starts it).
        assert!(
            (30..=32).contains(&o.summary.length),
            "{id}: success after {} steps, expected 30-32 (2 s)",
            o.summary.length
        );
        assert!(
            hod < 4.0,
            "{id}: HO.D. {hod:.2} cm of a held object, expected < 4 cm (creep bound)"
        );
    }
}

#[test]
fn opened_hand_drops_the_cube_and_fails() {
    let o = scripted(box_object("cube5", [0.05; 3], 0.10), [0.0; 16], |_, _| {});
    println!(
        "open hand: reason {:?} after {} steps",
        o.summary.reason, o.summary.length
    );
    assert!(!o.summary.success);
    assert_eq!(
        o.summary.reason,
        EndReason::Drop,
        "an opened hand must drop the object"
    );
}

#[test]
fn object_slid_3_cm_along_the_palm_gives_hod_of_that_slide() {
    let obj = box_object("cube5", [0.05; 3], 0.10);
    let mut start: Option<nalgebra::Vector3<f64>> = None;
    let mut pulling = true;
    let o = scripted(obj, POWER_GRASP, |k, env| {
        if k < PULL_FROM {
            return;
        }
        let body = env.layout().body_object;
        let now = object_in_palm(env);
        let s = *start.get_or_insert(now);
        if (now - s).norm() >= 0.03 {
            pulling = false;
        }
        // Pull along the palm's finger axis (palm x) with a force ramping up 2 N per step
        // from 20 N until the object has slid 3 cm (stick–slip: it breaks free at some force;
        // the fingers push it back ≈ 1 cm once the pull stops; pulling further tears it out).
        let (_, r) = palm_frame(env);
        let mag = if pulling {
            (20.0 + 2.0 * (k - PULL_FROM) as f64).min(100.0)
        } else {
            0.0
        };
        let f = r.column(0) * mag;
        env.data_mut().xfrc_applied_mut()[body] = [f[0], f[1], f[2], 0.0, 0.0, 0.0];
    });
    let hod = o.summary.hod_cm.expect("contact");
    let slide_cm = (o.end_in_palm - start.unwrap()).norm() * 100.0;
    println!(
        "slid: reason {:?}, HO.D. {hod:.2} cm, slide from the pull's start {slide_cm:.2} cm",
        o.summary.reason
    );
    assert!(
        (1.5..6.0).contains(&slide_cm),
        "scenario: the pull (to 3 cm) should leave the cube 1.5-6 cm from where it sat, it slid {slide_cm:.2} cm"
    );
    assert!(
        hod >= 1.5,
        "HO.D. {hod:.2} cm after the slide, expected >= 1.5 cm (a held cube: 0.6 cm)"
    );
    // HO.D. also holds the settling before the pull (0.75 cm for the held cube above).
    assert!(
        (hod - slide_cm).abs() < 1.0,
        "HO.D. {hod:.2} cm vs palm-frame slide {slide_cm:.2} cm measured by the test"
    );
}
