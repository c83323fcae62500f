use fastgrasp_sim::*;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
#[test]
fn probe() {
    let xml = scene_xml(&primitives::box_object("c", [0.05; 3], 0.1), &TableGeometry::default()).unwrap();
    let m = MjModel::from_xml_string(&xml).unwrap();
    println!("nq {} nv {} nu {} ngeom {} nsensor {}", m.ffi().nq, m.ffi().nv, m.ffi().nu, m.ffi().ngeom, m.ffi().nsensor);
    let mut d = MjData::new(&m);
    let mut cfgs: Vec<[f64; 5]> = vec![];
    for j2 in [-1.2f64, -0.8, -0.4, 0.4, 0.8] { for j3 in [-2.0f64, -1.6, 1.6, 2.0] { for j6 in [0.0, 1.5708] { cfgs.push([3.14159, j2, j3, 0.0, j6]); } } }
    let j1 = m.name_to_id(MjtObjBase::mjOBJ_JOINT, "j1").unwrap();
    let adr = m.ffi().jnt_qposadr;
    let a = unsafe { *adr.add(j1) } as usize;
    for c in cfgs {
        d.qpos_mut()[a..a + 5].copy_from_slice(&c);
        d.forward();
        let f = m.name_to_id(MjtObjBase::mjOBJ_SITE, "flange").unwrap();
        let pc = m.name_to_id(MjtObjBase::mjOBJ_SITE, "palm_center").unwrap();
        let x = d.site_xmat()[f];
        println!("q {:?}: flange {:.3?} z-axis {:.3?} x-axis {:.3?} palm_center {:.3?} ncon {}", c, d.site_xpos()[f], [x[2], x[5], x[8]], [x[0], x[3], x[6]], d.site_xpos()[pc], d.ffi().ncon);
    }
}
