//! The shipped checkpoints `models/cvae-default`, `models/cvae-table` and
//! `models/cvae-table-path` load, expect
//! 1024-point clouds and sample 150 finite candidates deterministically (skipped with a note
//! when a folder is absent).

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_cvae::{CvaeSampler, fixture};
use fastgrasp_grasp::ObjectFrame;

#[test]
fn shipped_checkpoint_samples() {
    shipped_samples("cvae-default");
}

#[test]
fn shipped_table_checkpoint_samples() {
    shipped_samples("cvae-table");
}

#[test]
fn shipped_table_path_checkpoint_samples() {
    shipped_samples("cvae-table-path");
}

fn shipped_samples(name: &str) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(name);
    if !dir.exists() {
        eprintln!("no {}: skipped", dir.display());
        return;
    }
    let s = CvaeSampler::load(&dir).unwrap();
    assert_eq!(s.points_per_cloud(), 1024);
    assert!(s.stats().standoff_m.is_some() && s.standoff_correction());
    let mut rng = seeded_rng(2, SeedStream::Misc, 2);
    let cloud = fixture::box_surface([0.03, 0.04, 0.05], 1500, &mut rng);
    let a = s.sample::<ObjectFrame>(&cloud, 150, 4).unwrap();
    assert_eq!(a, s.sample::<ObjectFrame>(&cloud, 150, 4).unwrap());
    assert!(a.iter().all(|g| g.validate().is_ok() && g.pos.norm() < 0.5));
}
