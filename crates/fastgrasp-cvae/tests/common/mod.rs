//! Shared fixtures of the cvae integration tests: a library object with its full cloud, and an
//! untrained sampler of the default size on 256 points.
#![allow(dead_code)]

use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_cvae::{CvaeConfig, CvaeSampler, GRASP_DIM, GraspStats, model::Cvae};
use fastgrasp_objects::{FullCloudConfig, LibraryConfig, full_cloud, library};

/// Object `id` of the default library and its full cloud (object frame, m).
pub fn library_object(id: &str) -> (ObjectModel, Vec<[f64; 3]>) {
    let cfg = LibraryConfig::default();
    let entry = library::plan(&cfg)
        .unwrap()
        .into_iter()
        .find(|e| e.id == id)
        .unwrap();
    let model = library::build(&cfg, &entry).unwrap();
    let mut rng = seeded_rng(0, SeedStream::Misc, 0);
    let cloud = full_cloud(&model, &FullCloudConfig::default(), &mut rng)
        .unwrap()
        .into_iter()
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (model, cloud)
}

/// An untrained sampler (default model, 256 points per cloud, placeholder statistics).
pub fn untrained_sampler() -> CvaeSampler {
    let mut c = CvaeConfig::default();
    c.model.pointnet.points = 256;
    let dev = burn::tensor::Device::flex();
    let net = Cvae::new(&c.model, &mut seeded_rng(1, SeedStream::Policy, 1), &dev);
    let gs: Vec<[f64; GRASP_DIM]> = (0..8)
        .map(|i| std::array::from_fn(|k| 0.01 * ((i + 1) * (k + 1)) as f64))
        .collect();
    CvaeSampler::from_parts(net, GraspStats::compute(&gs, true), c, dev)
}
