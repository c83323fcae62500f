//! Partial-cloud capture time (ray grid cast with mj_multiRay + segmentation + noise + FPS to
//! 1024 points) at the default 160 × 96 grid and at the D435i's 848 × 480 mode, for a 7 cm
//! box on a table seen from 0.6 m; each with region-of-interest casting (the default) and with
//! the whole grid cast (`_full`).

use criterion::{Criterion, criterion_group, criterion_main};
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_objects::scene::{body_geoms, compile, table_scene};
use fastgrasp_objects::{DemoView, DepthCamera, PartialCloudConfig, TableSceneConfig, library};
use mujoco_rs::prelude::*;

fn bench(c: &mut Criterion) {
    let cfg = library::LibraryConfig::default();
    let plan = library::plan(&cfg).unwrap();
    let object = library::build(&cfg, &plan[0]).unwrap();
    let scene = table_scene(&[&object], &TableSceneConfig::default()).unwrap();
    let m = compile(&scene.xml, "bench").unwrap();
    let geoms = body_geoms(&m, "object").unwrap();
    let mut d = MjData::new(&m);
    d.forward();
    let pose = DemoView::default().camera(scene.spawn[0]);
    let mut rng = seeded_rng(0, SeedStream::Misc, 0);
    for (name, w, h, roi) in [
        ("partial_cloud_160x96", 160, 96, true),
        ("partial_cloud_160x96_full", 160, 96, false),
        ("partial_cloud_848x480", 848, 480, true),
        ("partial_cloud_848x480_full", 848, 480, false),
    ] {
        let cam = DepthCamera::new(PartialCloudConfig {
            width: w,
            height: h,
            roi,
            ..Default::default()
        })
        .unwrap();
        let pc = cam.capture(&mut d, &pose, &geoms, &mut rng).unwrap();
        eprintln!(
            "{name}: {} of {} rays cast, {} object hits",
            pc.rays,
            cam.rays(),
            pc.hits
        );
        c.bench_function(name, |b| {
            b.iter(|| cam.capture(&mut d, &pose, &geoms, &mut rng).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
