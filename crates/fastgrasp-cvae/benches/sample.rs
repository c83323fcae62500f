//! CVAE sampling speed (§IV-B): 150 candidates for one 1024-point cloud, and the full chain
//! (sample + filters + ES select, §IV-C). Run on one core: `RAYON_NUM_THREADS=1 cargo bench
//! -p fastgrasp-cvae --bench sample`. Uses the shipped checkpoint `models/cvae-default` when it
//! exists (the chain's cost depends on how many candidates pass the filters), else an untrained
//! model of the default size.

use criterion::{Criterion, criterion_group, criterion_main};
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_cvae::{CvaeConfig, CvaeSampler, GRASP_DIM, GraspStats, model::Cvae};
use fastgrasp_grasp::{ObjectFrame, SelectionMode, SelectionParams, Selector};
use nalgebra::Vector3;

fn bench(c: &mut Criterion) {
    let shipped =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/cvae-default");
    let sampler = match CvaeSampler::load(&shipped) {
        Ok(s) => {
            eprintln!("using {}", shipped.display());
            s
        }
        Err(_) => {
            eprintln!("no shipped checkpoint: untrained model of the default size");
            let cfg = CvaeConfig::default();
            let dev = burn::tensor::Device::flex();
            let model = Cvae::new(&cfg.model, &mut seeded_rng(0, SeedStream::Misc, 0), &dev);
            let gs: Vec<[f64; GRASP_DIM]> = vec![[0.0; GRASP_DIM]; 2];
            CvaeSampler::from_parts(model, GraspStats::compute(&gs, true), cfg, dev)
        }
    };
    let mut rng = seeded_rng(1, SeedStream::Misc, 1);
    let cloud = fastgrasp_cvae::fixture::box_surface([0.03, 0.04, 0.05], 1024, &mut rng);
    let mut out = Vec::new();
    c.bench_function("cvae_sample_150x1024", |b| {
        b.iter(|| {
            sampler
                .sample_into::<ObjectFrame>(&cloud, 150, 7, &mut out)
                .unwrap()
        })
    });
    let mut sel = Selector::new(SelectionParams::default()).unwrap();
    let robot_dir = Vector3::new(0.0, -1.0, 0.0);
    sampler
        .sample_into::<ObjectFrame>(&cloud, 150, 7, &mut out)
        .unwrap();
    let n_passed = sel
        .select(&cloud, &out, SelectionMode::Es, robot_dir)
        .unwrap()
        .n_passed;
    eprintln!("{n_passed} of 150 candidates pass the filters");
    c.bench_function("cvae_sample_filter_es_select_150x1024", |b| {
        b.iter(|| {
            sampler
                .sample_into::<ObjectFrame>(&cloud, 150, 7, &mut out)
                .unwrap();
            sel.select(&cloud, &out, SelectionMode::Es, robot_dir)
                .unwrap()
                .chosen
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
