//! Debug aid: for one dataset object, compare samples with the dataset grasps — distance of the
//! palm to the cloud centroid, angle between the palm normal and the direction to the centroid,
//! and the nearest dataset grasp:
//! `cargo run --release -p fastgrasp-cvae --example debug_recon -- DATASET CKPT OBJECT_ID`.

use fastgrasp_cvae::diversity::pose_parts;
use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::Vector3;

fn aim(g: &Grasp<ObjectFrame>, c: &Vector3<f64>) -> f64 {
    let d = (c - g.pos).normalize();
    g.palm_normal().dot(&d).clamp(-1.0, 1.0).acos().to_degrees()
}

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let ds = fastgrasp_cvae::GraspDataset::load(std::path::Path::new(&a[0])).unwrap();
    let s = fastgrasp_cvae::CvaeSampler::load(std::path::Path::new(&a[1])).unwrap();
    let o = &ds.objects[ds.position(&a[2]).unwrap()];
    let refs: Vec<Grasp<ObjectFrame>> = (0..o.len())
        .map(|i| Grasp::from_rot6d(Vector3::from(o.pos[i]), o.rot6d[i], o.qpos[i]))
        .collect();
    let c = Vector3::from(fastgrasp_cvae::cloud::centroid(&o.cloud));
    let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
    println!(
        "dataset: |p-c| {:.3} m, aim {:.0} deg",
        mean(refs.iter().map(|g| (g.pos - c).norm()).collect()),
        mean(refs.iter().map(|g| aim(g, &c)).collect())
    );
    let gs = s.sample::<ObjectFrame>(&o.cloud, 150, 0).unwrap();
    let near: Vec<(f64, f64)> = gs
        .iter()
        .map(|g| {
            refs.iter()
                .map(|r| pose_parts(g, r))
                .min_by(|x, y| x.0.total_cmp(&y.0))
                .unwrap()
        })
        .collect();
    println!(
        "samples: |p-c| {:.3} m, aim {:.0} deg, nearest dataset grasp {:.3} m / {:.2} rad",
        mean(gs.iter().map(|g| (g.pos - c).norm()).collect()),
        mean(gs.iter().map(|g| aim(g, &c)).collect()),
        mean(near.iter().map(|x| x.0).collect()),
        mean(near.iter().map(|x| x.1).collect())
    );
}
