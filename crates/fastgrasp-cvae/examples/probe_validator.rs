//! Validate the kept grasps of one dataset shard with the synthesis validator (a sanity check
//! of the evaluation path and its speed):
//! `cargo run --release -p fastgrasp-cvae --example probe_validator -- DATASET_DIR OBJECT_ID`.

use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::Vector3;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let ds = fastgrasp_cvae::GraspDataset::load(std::path::Path::new(&a[0])).expect("dataset");
    let o = &ds.objects[ds.position(&a[1]).expect("object id in dataset")];
    let models = fastgrasp_objects::default_set(0).expect("library");
    let m = models
        .iter()
        .find(|m| m.id == o.id)
        .expect("object in library");
    let mut v = fastgrasp_synth::Validator::new(m, &Default::default()).expect("validator");
    let c = fastgrasp_cvae::cloud::centroid(&o.cloud);
    let t = std::time::Instant::now();
    let mut ok = 0;
    for i in 0..o.len() {
        let g: Grasp<ObjectFrame> =
            Grasp::from_rot6d(Vector3::from(o.pos[i]), o.rot6d[i], o.qpos[i]);
        let r = v.validate(&g);
        ok += r.valid as usize;
        println!(
            "{i}: valid {} {:?} pen {:.2} mm disp {:.2} mm; pos-centroid {:?}",
            r.valid,
            r.fail_reason,
            r.penetration_mm,
            r.max_displacement_mm,
            [o.pos[i][0] - c[0], o.pos[i][1] - c[1], o.pos[i][2] - c[2]]
        );
    }
    println!(
        "{ok}/{} valid, {:.1} ms per grasp, dims {:?}",
        o.len(),
        t.elapsed().as_secs_f64() * 1e3 / o.len() as f64,
        m.dims_m
    );
}
