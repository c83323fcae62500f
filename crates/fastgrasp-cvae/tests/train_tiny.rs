//! A tiny training run on synthetic boxes (6 objects × 24 grasps, a few epochs): the loss goes
//! down, a resumed run continues where it stopped, a finished run is never overwritten, and a
//! checkpoint save → load reproduces the sampled grasps bit for bit for a seed.

use burn::optim::AdamConfig;
use burn::tensor::Device;
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_cvae::checkpoint::{self, STATE_FORMAT, TrainState};
use fastgrasp_cvae::{
    CvaeConfig, CvaeSampler, GraspDataset, GraspStats, ObjectSplit, TrainOptions, dataset, fixture,
    model::Cvae, train,
};
use fastgrasp_grasp::ObjectFrame;

fn small_config() -> CvaeConfig {
    let mut cfg = CvaeConfig::default();
    cfg.model.pointnet.points = 256;
    cfg.model.pointnet.point_hidden = vec![32, 64];
    cfg.model.pointnet.feature_dim = 64;
    cfg.model.encoder_hidden = vec![64];
    cfg.model.decoder_hidden = vec![64];
    cfg.loss.beta.warmup_epochs = 0;
    cfg.loss.beta.beta_max = 0.01;
    cfg.train.objects_per_batch = 4;
    cfg.train.grasps_per_object = 8;
    cfg.train.learning_rate = 3e-3;
    cfg.train.final_learning_rate = 1e-3;
    cfg.train.save_every = 5;
    cfg
}

#[test]
fn tiny_training_decreases_the_loss_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    dataset::write_dataset(&data, &fixture::box_objects(6, 24, 512, 3)).unwrap();
    let ds = GraspDataset::load(&data).unwrap();
    assert_eq!(ds.objects.len(), 6);
    assert_eq!(ds.num_grasps(), 144);
    let cfg = small_config();
    let out = tmp.path().join("run");
    let opts = |epochs, resume| TrainOptions {
        epochs,
        resume,
        progress: false,
        device: Device::flex(),
    };
    let s = train(&ds, &cfg, &out, &opts(25, false)).unwrap();
    assert_eq!(s.epochs, 25);
    assert_eq!(s.val_objects, 1, "20 % of 6 objects, split by object");
    assert!(
        s.final_train.total < 0.7 * s.first_train_loss,
        "train loss {} -> {}",
        s.first_train_loss,
        s.final_train.total
    );
    for f in ["metrics.csv", "loss_curve.png", "summary.md"] {
        assert!(out.join(f).is_file(), "{f} written");
    }
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert_eq!(csv.lines().count(), 26, "header + one row per epoch");

    // A finished run is not overwritten without --resume.
    let e = train(&ds, &cfg, &out, &opts(28, false)).unwrap_err();
    assert!(e.to_string().contains("--resume"), "{e}");
    // Resume continues from epoch 25 to 28.
    let r = train(&ds, &cfg, &out, &opts(28, true)).unwrap();
    assert_eq!(
        (r.resumed_from_epoch, r.epochs, r.epochs_this_call),
        (Some(25), 28, 3)
    );
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    assert_eq!(csv.lines().count(), 29);

    // The trained sampler: deterministic, right count, finite, near the object.
    let sampler = CvaeSampler::load(&out).unwrap();
    assert_eq!(sampler.points_per_cloud(), 256);
    let cloud = &ds.objects[0].cloud;
    let a = sampler.sample::<ObjectFrame>(cloud, 150, 11).unwrap();
    let b = sampler.sample::<ObjectFrame>(cloud, 150, 11).unwrap();
    assert_eq!(a.len(), 150);
    assert_eq!(a, b, "same seed, same grasps");
    assert!(a.iter().all(|g| g.validate().is_ok() && g.pos.norm() < 0.3));
    let c = sampler.sample::<ObjectFrame>(cloud, 150, 12).unwrap();
    assert_ne!(a, c, "another seed, other grasps");
}

#[test]
fn save_load_round_trip_reproduces_samples_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = small_config();
    let dev = Device::flex();
    let model = Cvae::new(&cfg.model, &mut seeded_rng(5, SeedStream::Policy, 1), &dev);
    let objs = fixture::box_objects(2, 10, 300, 1);
    let gs: Vec<[f64; 25]> = (0..10)
        .map(|i| std::array::from_fn(|k| 0.01 * ((i + 1) * (k + 2)) as f64))
        .collect();
    let stats = GraspStats::compute(&gs, true);
    let state = TrainState {
        format: STATE_FORMAT,
        epoch: 1,
        split: ObjectSplit {
            train: vec!["box_000".into()],
            val: vec!["box_001".into()],
        },
        dataset: "fixture".into(),
        train_grasps: 10,
        val_grasps: 10,
        history: Vec::new(),
        elapsed_s: 0.0,
    };
    let optim = AdamConfig::new().init();
    let dir = checkpoint::save(tmp.path(), &cfg, &stats, &state, &model, &optim).unwrap();
    let before = CvaeSampler::from_parts(model, stats, cfg, dev);
    let after = CvaeSampler::load(&dir).unwrap();
    let cloud = &objs[0].cloud;
    let x = before.sample::<ObjectFrame>(cloud, 150, 3).unwrap();
    let y = after.sample::<ObjectFrame>(cloud, 150, 3).unwrap();
    for (g, h) in x.iter().zip(&y) {
        assert_eq!(g.pos.as_slice(), h.pos.as_slice());
        assert_eq!(g.rot.map(f64::to_bits), h.rot.map(f64::to_bits));
        assert_eq!(g.qpos.map(f64::to_bits), h.qpos.map(f64::to_bits));
    }
    // Run directory resolution and a clear error for a wrong directory.
    assert!(CvaeSampler::load(tmp.path()).is_ok());
    let e = CvaeSampler::load(&tmp.path().join("nope")).err().unwrap();
    assert!(e.to_string().contains("fastgrasp cvae train"), "{e}");
    // Bad clouds are errors naming the input.
    let e = after.sample::<ObjectFrame>(&[], 5, 0).unwrap_err();
    assert!(
        e.to_string().contains("cloud") && e.to_string().contains("empty"),
        "{e}"
    );
    let e = after
        .sample::<ObjectFrame>(&[[0.0, f64::NAN, 0.0]], 5, 0)
        .unwrap_err();
    assert!(e.to_string().contains("finite"), "{e}");
}
