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
    // FACTS §1.3's reference row is at q4 = −90°: the legacy lock.
    let xml = scene_xml_with_q4(
        &primitives::box_object("c", [0.05; 3], 0.1),
        &TableGeometry::default(),
        Q4_LEGACY_TILTED,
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
}

/// A scene model with joint 4 locked at `q4`, its data and layout.
fn robot_at(q4: f64) -> (Box<MjModel>, RobotLayout) {
    let xml = scene_xml_with_q4(
        &primitives::box_object("c", [0.05; 3], 0.1),
        &TableGeometry::default(),
        q4,
    )
    .unwrap();
    let m = Box::new(MjModel::from_xml_string(&xml).unwrap());
    let layout = RobotLayout::new(&m).unwrap();
    (m, layout)
}

/// Palm-normal pitch (deg, < 0 = toward the floor) over j5 ∈ home ± 1.5 rad at the home pose,
/// and the link-4 direction's height change J4 → J5 (m) at home.
fn pitch_range_at_home(q4: f64) -> (f64, f64, f64) {
    let (m, layout) = robot_at(q4);
    let mut d = MjData::new(&*m);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut dz = 0.0;
    for k in 0..=60 {
        for (i, q) in DEFAULT_ARM_HOME.iter().enumerate() {
            d.qpos_mut()[layout.arm_qpos[i]] = *q;
        }
        d.qpos_mut()[layout.arm_qpos[3]] = DEFAULT_ARM_HOME[3] - 1.5 + 3.0 * k as f64 / 60.0;
        d.kinematics();
        let r = d.xmat()[layout.body_palm];
        // Palm normal = −z of the palm frame (third column of the row-major matrix).
        let nz = -r[8];
        let pitch = nz.clamp(-1.0, 1.0).asin().to_degrees();
        lo = lo.min(pitch);
        hi = hi.max(pitch);
        if k == 30 {
            let l4 = m.name_to_id(MjtObjBase::mjOBJ_BODY, "link4").unwrap();
            let l5 = m.name_to_id(MjtObjBase::mjOBJ_BODY, "link5").unwrap();
            dz = d.xpos()[l5][2] - d.xpos()[l4][2];
            // At j5 = home (0) the palm faces sideways: pitch 0 for either lock.
            assert!(pitch.abs() < 1.0, "palm pitch at home {pitch}°");
        }
    }
    (lo, hi, dz)
}

#[test]
fn link4_horizontal_lock_makes_j5_pitch_the_palm_to_within_5_deg_of_top_down() {
    // Link 4 (J4 → J5, 0.116 m) is level at home: the j5 axis is horizontal, and j5 inside
    // the action box (home ± 1.5 rad) pitches the palm normal from −86° to +86°.
    let (lo, hi, dz) = pitch_range_at_home(fastgrasp_sim::robot_mjcf::default_q4());
    // (0.4 µm: the URDF's 1.5708 for π/2 in link 2's frame.)
    assert!(dz.abs() < 1e-5, "link 4 rises {dz} m from J4 to J5");
    assert!(
        lo < -85.0 && hi > 85.0,
        "palm pitch range [{lo:.1}°, {hi:.1}°]"
    );
    // The legacy lock q4 = −π/2: link 4 stands 21° from vertical (J5 0.108 m above or below
    // J4), so j5 is a tilted yaw and the palm pitches by at most ±21° at home.
    let (lo, hi, dz) = pitch_range_at_home(Q4_LEGACY_TILTED);
    assert!(
        (dz.abs() - 0.116 * 21.2f64.to_radians().cos()).abs() < 2e-3,
        "{dz} m"
    );
    assert!(
        lo > -22.0 && lo < -20.0 && hi < 22.0,
        "legacy pitch [{lo:.1}°, {hi:.1}°]"
    );
}

#[test]
fn home_posture_is_collision_free_with_either_lock() {
    for q4 in [fastgrasp_sim::robot_mjcf::default_q4(), Q4_LEGACY_TILTED] {
        let (m, layout) = robot_at(q4);
        let mut d = MjData::new(&*m);
        for (i, q) in DEFAULT_ARM_HOME.iter().enumerate() {
            d.qpos_mut()[layout.arm_qpos[i]] = *q;
        }
        d.forward();
        assert_eq!(
            d.contact().len(),
            0,
            "home posture (q4 = {q4}) must be collision-free"
        );
    }
}
