use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
#[test]
fn probe() {
    let xml = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robot/leap_right_hand.xml")).unwrap();
    let m = MjModel::from_xml_string(&xml).unwrap();
    let mut d = MjData::new(&m);
    d.forward();
    let palm = m.name_to_id(MjtObjBase::mjOBJ_BODY, "palm").unwrap();
    let pp = d.xpos()[palm];
    let pm = d.xmat()[palm];
    for s in ["if_tip","mf_tip","rf_tip","th_tip","palm_center"] {
        let id = m.name_to_id(MjtObjBase::mjOBJ_SITE, s).unwrap();
        let w = d.site_xpos()[id];
        let dw = [w[0]-pp[0], w[1]-pp[1], w[2]-pp[2]];
        // palm-frame = R^T dw, R row-major
        let l: Vec<f64> = (0..3).map(|c| (0..3).map(|r| pm[r*3+c]*dw[r]).sum()).collect();
        println!("{s}: {:.4?}", l);
    }
}
