//! Debug: nearest dataset grasp to each sample (position/rotation error), for one object.
use fastgrasp_cvae::diversity::pose_parts;
use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::Vector3;
fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let ds = fastgrasp_cvae::GraspDataset::load(std::path::Path::new(&a[0])).unwrap();
    let s = fastgrasp_cvae::CvaeSampler::load(std::path::Path::new(&a[1])).unwrap();
    let o = &ds.objects[ds.position(&a[2]).unwrap()];
    let refs: Vec<Grasp<ObjectFrame>> = (0..o.len())
        .map(|i| Grasp::from_rot6d(Vector3::from(o.pos[i]), o.rot6d[i], o.qpos[i]))
        .collect();
    let c = fastgrasp_cvae::cloud::centroid(&o.cloud);
    println!(
        "centroid {c:?} stats mean {:?}\nstd {:?}",
        &s.stats().mean[..9],
        &s.stats().std[..9]
    );
    for r in refs.iter().take(3) {
        println!(
            "ref pos {:?} |p-c| {:.3} q {:?}",
            r.pos.as_slice(),
            (r.pos - Vector3::from(c)).norm(),
            &r.qpos[..4]
        );
    }
    let gs = s.sample::<ObjectFrame>(&o.cloud, 10, 0).unwrap();
    for g in &gs {
        let best = refs
            .iter()
            .map(|r| pose_parts(g, r))
            .min_by(|x, y| x.0.partial_cmp(&y.0).unwrap())
            .unwrap();
        println!(
            "sample pos {:?} |p-c| {:.3} nearest ref dp {:.3} m dr {:.2} rad q {:?}",
            g.pos.as_slice(),
            (g.pos - Vector3::from(c)).norm(),
            best.0,
            best.1,
            &g.qpos[..4]
        );
    }
}
