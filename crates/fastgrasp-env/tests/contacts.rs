//! The hand–table rule on the real scene's geoms: a fingertip touching the table ends the
//! episode by default and is allowed with `finger_table_allowed`; the palm touching it always
//! ends the episode (unless every hand–table contact is allowed); hand–table contacts are
//! counted apart from hand–object ones, and the geoms of the contact that ends it are named.

use fastgrasp_env::contacts::{HandTableRule, summarize};
use fastgrasp_sim::mujoco_rs::prelude::*;
use fastgrasp_sim::mujoco_rs::wrappers::mj_model::MjtObjBase;
use fastgrasp_sim::{Part, RobotLayout, TableGeometry, scene_xml};

#[test]
fn fingertip_table_contact_is_allowed_only_by_its_rule() {
    let xml = scene_xml(
        &fastgrasp_sim::primitives::box_object("c", [0.05; 3], 0.1),
        &TableGeometry::default(),
    )
    .unwrap();
    let m = MjModel::from_xml_string(&xml).unwrap();
    let l = RobotLayout::new(&m).unwrap();
    let g = |n: &str| m.name_to_id(MjtObjBase::mjOBJ_GEOM, n).unwrap();
    let (tip, palm, table) = (g("if_tip_col"), g("palm_col"), g("table_top"));
    assert_eq!(l.geom_part[tip], Part::Hand);
    assert!(!l.geom_on_palm[tip] && l.geom_on_palm[palm]);
    let ends = |pair: (usize, usize), rule| summarize(&[pair], &l, rule).unintended.is_some();
    assert!(ends((tip, table), HandTableRule::Terminates));
    assert!(!ends((table, tip), HandTableRule::FingersAllowed));
    assert!(ends((palm, table), HandTableRule::FingersAllowed));
    assert!(!ends((palm, table), HandTableRule::Allowed));
    // The summary names the geoms of the contact that ends the episode: under the fingers'
    // rule a fingertip on the table passes and the palm after it is the one.
    let s = summarize(
        &[(tip, table), (table, palm)],
        &l,
        HandTableRule::FingersAllowed,
    );
    assert_eq!(s.unintended, Some((Part::Table, Part::Hand)));
    assert_eq!(s.unintended_geoms, Some((table, palm)));
    // Hand–table contacts are counted under every rule, apart from hand–object ones.
    let obj = g("obj_0");
    for rule in [HandTableRule::Terminates, HandTableRule::Allowed] {
        let s = summarize(&[(tip, table), (table, palm), (tip, obj)], &l, rule);
        assert_eq!((s.hand_table, s.hand_object), (2, 1), "{rule:?}");
    }
}
