//! The dataset is deterministic by seed and resumable: a run killed after some shards (simulated
//! by deleting a shard and the manifest, leaving a stale temporary file) and a run with a
//! truncated shard both finish with exactly the data of an uninterrupted run; another run's
//! folder is refused.

use fastgrasp_synth::SynthConfig;
use fastgrasp_synth::dataset::{RunObject, run, shard_name};
use fastgrasp_synth::shard::{read_shard, tmp_path};

fn tiny() -> (Vec<RunObject>, SynthConfig) {
    let mut cfg = SynthConfig::default();
    cfg.dataset.grasps_per_object = 2;
    cfg.dataset.proposals_per_round = 2;
    cfg.dataset.max_rounds = 1;
    cfg.dataset.cloud_points = 64;
    cfg.optimizer.iterations = 15;
    cfg.validation.hold_s = 0.1;
    cfg.validation.settle_s = 0.05;
    let objects = fastgrasp_sim::primitives::default_primitives()
        .into_iter()
        .take(2)
        .enumerate()
        .map(|(index, object)| RunObject { index, object })
        .collect();
    (objects, cfg)
}

/// Shard contents as text (NaN-aware, bit-exact for finite values through `{:?}`).
fn dump(dir: &std::path::Path, objects: &[RunObject]) -> Vec<String> {
    objects
        .iter()
        .map(|o| {
            format!(
                "{:?}",
                read_shard(&dir.join(shard_name(o.index, &o.object.id))).unwrap()
            )
        })
        .collect()
}

#[test]
fn resume_after_kill_and_truncated_shard_equal_an_uninterrupted_run() {
    let (objects, cfg) = tiny();
    let a = tempfile::tempdir().unwrap();
    let b = tempfile::tempdir().unwrap();
    let ta = run(&objects, &cfg, a.path(), &|| {}, &|_| {}).unwrap();
    assert_eq!(ta.proposals, 4, "2 objects × 2 proposals");
    run(&objects, &cfg, b.path(), &|| {}, &|_| {}).unwrap();
    // Simulated kill: the second shard never landed, a temporary file was left behind, no manifest.
    let second = b.path().join(shard_name(1, &objects[1].object.id));
    std::fs::remove_file(&second).unwrap();
    std::fs::write(tmp_path(&second), b"partial").unwrap();
    std::fs::remove_file(b.path().join("manifest.json")).unwrap();
    let tb = run(&objects, &cfg, b.path(), &|| {}, &|_| {}).unwrap();
    assert_eq!((tb.objects_resumed, tb.objects_computed), (1, 1));
    assert_eq!(dump(a.path(), &objects), dump(b.path(), &objects));
    assert!(!tmp_path(&second).exists(), "stale temporary file removed");
    // Truncated shard: detected as corrupt and redone.
    let first = b.path().join(shard_name(0, &objects[0].object.id));
    let bytes = std::fs::read(&first).unwrap();
    std::fs::write(&first, &bytes[..bytes.len() / 2]).unwrap();
    assert!(
        read_shard(&first).is_err(),
        "a half shard must not read as complete"
    );
    let tc = run(&objects, &cfg, b.path(), &|| {}, &|_| {}).unwrap();
    assert_eq!((tc.objects_resumed, tc.objects_computed), (1, 1));
    assert_eq!(dump(a.path(), &objects), dump(b.path(), &objects));
    assert_eq!((tc.valid, tc.kept), (ta.valid, ta.kept));
    // Another run's folder is refused, and its files are left as they were.
    let mut other = cfg.clone();
    other.seed = 9;
    let before = std::fs::read(&first).unwrap();
    let e = run(&objects, &other, b.path(), &|| {}, &|_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("never overwritten"), "{e}");
    assert_eq!(std::fs::read(&first).unwrap(), before);
}
