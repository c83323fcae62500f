//! CVAE sampling speed (§IV-B): 150 candidates for one 1024-point cloud, the full chain
//! (sample + filters + ES select, §IV-C), and the chain with the pipeline's whole-body reach
//! filter (the ranking checked in order until a candidate is reachable, at most 16; the box
//! resting at the reach-coverage placement, robot toward −y). Run on one core:
//! `RAYON_NUM_THREADS=1 cargo bench -p fastgrasp-cvae --bench sample` (another shipped model:
//! `FASTGRASP_BENCH_CVAE=models/cvae-table`). Uses the shipped checkpoint `models/cvae-default` when it
//! exists (the chain's cost depends on how many candidates pass the filters), else an untrained
//! model of the default size.

use criterion::{Criterion, criterion_group, criterion_main};
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_cvae::{CvaeConfig, CvaeSampler, GRASP_DIM, GraspStats, model::Cvae};
use fastgrasp_grasp::{ObjectFrame, SelectionMode, SelectionParams, Selector};
use nalgebra::Vector3;

fn bench(c: &mut Criterion) {
    // `FASTGRASP_BENCH_CVAE=models/cvae-table` benches the table-aware generator.
    let model_dir =
        std::env::var("FASTGRASP_BENCH_CVAE").unwrap_or_else(|_| "models/cvae-default".into());
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(model_dir);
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
    // The reach filter as `[pipeline.select.reach]` applies it (max_checks 16).
    let sel_params = fastgrasp_pipeline_params();
    let mut sel = Selector::new(sel_params).unwrap();
    let model = fastgrasp_sim::primitives::box_object("bench_box", [0.06, 0.08, 0.10], 0.2);
    let re = fastgrasp_cvae::eval_reach::ReachEval::new(
        fastgrasp_env::EnvConfig::default(),
        fastgrasp_env::ReachParams::default(),
        16,
    )
    .unwrap();
    let mut reach = re.object(&model).unwrap();
    let (mut calls, mut checks, mut found) = (0usize, 0usize, 0usize);
    c.bench_function("cvae_sample_filter_es_reach_select_150x1024", |b| {
        b.iter(|| {
            sampler
                .sample_into::<ObjectFrame>(&cloud, 150, 7, &mut out)
                .unwrap();
            let s = sel
                .select(&cloud, &out, SelectionMode::Es, robot_dir)
                .unwrap();
            calls += 1;
            let mut pick = s.chosen;
            for i in s.top_k(re.max_checks) {
                checks += 1;
                if reach.reachable(&out[i], &robot_dir) {
                    pick = Some(i);
                    found += 1;
                    break;
                }
            }
            pick
        })
    });
    eprintln!(
        "reach filter: {:.1} checks per selection, a reachable candidate in {:.0} % of them",
        checks as f64 / calls.max(1) as f64,
        100.0 * found as f64 / calls.max(1) as f64
    );
}

/// The selection parameters of the default `[pipeline.select]` (forward cone 90°, collision
/// filter with palm corners and 1 cm clearance, clearance fallback), as
/// `SelectionConfig::selection_params` sets them.
fn fastgrasp_pipeline_params() -> SelectionParams {
    let mut p = SelectionParams::default();
    p.filters.executability.cone_half_angle_rad = 90f64.to_radians();
    p.filters.collision.include_palm_corners = true;
    p.filters.collision.margin_m = -0.01;
    p.fallback_by_clearance = true;
    p
}

criterion_group!(benches, bench);
criterion_main!(benches);
