//! Selection benchmark (issue 4): filtering + ES scoring of 150 candidates on a 1024-point cloud
//! on one core (target < 1 ms), plus the FS (Ferrari–Canny) mode and the FK alone.
//!
//! Run: `cargo bench -p fastgrasp-grasp --bench selection`. The scene is a 6 × 8 × 10 cm box on a
//! table at z = 0.75 m, the robot on the −y side; the 150 candidates are side grasps from the robot
//! side with seeded random tilts (most pass the filters, so nearly every candidate is scored).

use criterion::{Criterion, criterion_group, criterion_main};
use fastgrasp_grasp::{
    Grasp, HAND_DOF, HandKinematics, SelectionMode, SelectionParams, Selector, WorldFrame,
};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

fn scene() -> (Vec<[f64; 3]>, Vec<Grasp<WorldFrame>>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    let half = [0.03, 0.04, 0.05];
    let centre = [0.0, 0.5, 0.80];
    let points: Vec<[f64; 3]> = (0..1024)
        .map(|_| {
            // Uniform on the box surface: pick a face axis, put that coordinate on ±half.
            let axis = rng.random_range(0..3usize);
            let mut p = [0.0; 3];
            for a in 0..3 {
                p[a] = centre[a]
                    + if a == axis {
                        if rng.random_bool(0.5) {
                            half[a]
                        } else {
                            -half[a]
                        }
                    } else {
                        rng.random_range(-half[a]..half[a])
                    };
            }
            p
        })
        .collect();
    let cands = (0..150)
        .map(|_| {
            let rot = [
                std::f64::consts::FRAC_PI_2 + rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
            ];
            let mut q = [0.0; HAND_DOF];
            for v in q.iter_mut() {
                *v = rng.random_range(0.0..1.2);
            }
            let pos = Vector3::new(
                rng.random_range(-0.02..0.06),
                0.5 - 0.04 - rng.random_range(0.0..0.05),
                0.85,
            );
            Grasp::new(pos, rot, q)
        })
        .collect();
    (points, cands)
}

fn bench(c: &mut Criterion) {
    let (points, cands) = scene();
    let robot = Vector3::new(0.0, -1.0, 0.0);
    let mut sel = Selector::new(SelectionParams::default()).unwrap();
    let s = sel
        .select(&points, &cands, SelectionMode::Es, robot)
        .unwrap();
    eprintln!(
        "ES: {} of {} candidates pass the filters; chosen {:?}",
        s.n_passed,
        cands.len(),
        s.chosen
    );
    c.bench_function("select_es_150x1024", |b| {
        b.iter(|| {
            sel.select(&points, &cands, SelectionMode::Es, robot)
                .unwrap()
                .chosen
        })
    });
    let mut all = Selector::new(SelectionParams {
        score_rejected: true,
        ..Default::default()
    })
    .unwrap();
    c.bench_function("select_es_150x1024_score_all", |b| {
        b.iter(|| {
            all.select(&points, &cands, SelectionMode::Es, robot)
                .unwrap()
                .chosen
        })
    });
    c.bench_function("select_fs_150x1024", |b| {
        b.iter(|| {
            sel.select(&points, &cands, SelectionMode::Fs, robot)
                .unwrap()
                .chosen
        })
    });
    let mut kin = HandKinematics::new().unwrap();
    let mut out = Vec::with_capacity(150);
    c.bench_function("fk_batch_150", |b| {
        b.iter(|| kin.keypoints_batch(&cands, &mut out).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
