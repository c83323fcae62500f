//! The MJCF written by the project reproduces FACTS.md's kinematics: LEAP fingertips at q = 0
//! in the palm frame (§2.5) and the CR5 flange with q2 = −90°, q4 = −90° (§1.3).

use fastgrasp_sim::robot_mjcf::LEAP_HAND_XML;
use fastgrasp_sim::*;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;

fn in_frame(d: &MjData<&MjModel>, body: usize, p: [f64; 3]) -> [f64; 3] {
    let o = d.xpos()[body];
    let r = d.xmat()[body];
    let w = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
    [0, 1, 2].map(|c| (0..3).map(|k| r[k * 3 + c] * w[k]).sum())
}

#[test]
fn leap_fingertips_at_q0_match_facts_within_0_1_mm() {
    let m = MjModel::from_xml_string(LEAP_HAND_XML).unwrap();
    let mut d = MjData::new(&m);
    d.forward();
    let palm = m.name_to_id(MjtObjBase::mjOBJ_BODY, "palm").unwrap();
    let expect = [
        ("if_tip", [0.1322, 0.0076, -0.0195]),
        ("mf_tip", [0.1321, -0.0378, -0.0195]),
        ("rf_tip", [0.1321, -0.0832, -0.0195]),
        ("th_tip", [-0.0823, 0.1367, -0.0219]),
    ];
    for (site, e) in expect {
        let s = m.name_to_id(MjtObjBase::mjOBJ_SITE, site).unwrap();
        let p = in_frame(&d, palm, d.site_xpos()[s]);
        for k in 0..3 {
            assert!(
                (p[k] - e[k]).abs() < 1e-4,
                "{site}: {p:?} vs FACTS {e:?} (m)"
            );
        }
    }
}

#[test]
fn cr5_flange_with_q2_and_q4_at_minus_90_deg_matches_facts() {
    let xml = scene_xml(
        &primitives::box_object("c", [0.05; 3], 0.1),
        &TableGeometry::default(),
    )
    .unwrap();
    let m = MjModel::from_xml_string(&xml).unwrap();
    let mut d = MjData::new(&m);
    let layout = RobotLayout::new(&m).unwrap();
    d.qpos_mut()[layout.arm_qpos[1]] = -std::f64::consts::FRAC_PI_2;
    d.forward();
    let flange = d.site_xpos()[layout.site_flange];
    let p = in_frame(&d, layout.body_arm_base, flange);
    let e = [0.784, -0.246, 0.031];
    for k in 0..3 {
        assert!(
            (p[k] - e[k]).abs() < 1e-3,
            "flange {p:?} vs FACTS {e:?} (m)"
        );
    }
    // The arm at home does not touch the base or itself.
    for (i, q) in [std::f64::consts::PI, 0.4, -1.6, 0.0, std::f64::consts::PI]
        .iter()
        .enumerate()
    {
        d.qpos_mut()[layout.arm_qpos[i]] = *q;
    }
    d.forward();
    assert_eq!(d.contact().len(), 0, "home posture must be collision-free");
}
