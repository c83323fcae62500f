//! Development probe: synthesise one round of proposals on a few training objects and print the
//! validation outcomes (per reason, penetration, the squeeze-only settling motion).
//! `cargo run --release -p fastgrasp-synth --example probe -- N NOBJ [config.toml]`
//! (`VERBOSE=1` prints every proposal; `OBJECTS=16,193,…` picks train-list indices).
use std::collections::BTreeMap;

use fastgrasp_synth::{FailReason, SynthConfig, synth_object::synth_object};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let nobj: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let mut cfg = match args.get(3) {
        Some(p) => SynthConfig::from_toml_file(std::path::Path::new(p)).unwrap(),
        None => SynthConfig::default(),
    };
    cfg.dataset.grasps_per_object = n;
    cfg.dataset.proposals_per_round = n;
    cfg.dataset.max_rounds = 1;
    let objs = fastgrasp_objects::default_set(0).unwrap();
    let train: Vec<_> = objs
        .into_iter()
        .filter(|o| o.split == fastgrasp_core::Split::Train)
        .collect();
    let mut reasons: BTreeMap<&str, usize> = BTreeMap::new();
    let (mut total, mut valid, mut pen_sum) = (0usize, 0usize, 0.0);
    let t0 = std::time::Instant::now();
    // OBJECTS=16,193 picks train-list indices instead (the default run's `--limit 20` takes
    // k * len / 20).
    let picks: Vec<usize> = match std::env::var("OBJECTS") {
        Ok(s) => s.split(',').map(|x| x.trim().parse().unwrap()).collect(),
        Err(_) => (0..nobj).map(|k| k * train.len() / nobj).collect(),
    };
    for i in picks {
        let o = &train[i];
        let t = std::time::Instant::now();
        let d = synth_object(o, i, &cfg, &|| {}).unwrap();
        let v: usize = d.valid.iter().map(|&v| v as usize).sum();
        let pen: f64 = d.penetration_mm.iter().sum::<f64>() / d.len() as f64;
        let mut line = BTreeMap::new();
        for &c in &d.fail_reason {
            let name = FailReason::from_code(c).unwrap().name();
            *reasons.entry(name).or_default() += 1;
            *line.entry(name).or_insert(0usize) += 1;
        }
        println!(
            "{:14} dims {:?} mass {:.3}: {v}/{} valid, pen {pen:.2} mm, {:.1}s {:?}",
            o.id,
            o.dims_m.map(|x| (x * 1000.0).round() / 10.0),
            o.mass_kg,
            d.len(),
            t.elapsed().as_secs_f64(),
            line
        );
        total += d.len();
        valid += v;
        pen_sum += d.penetration_mm.iter().sum::<f64>();
        if std::env::var("VERBOSE").is_err() {
            continue;
        }
        let mut val = fastgrasp_synth::Validator::new(o, &cfg.validation).unwrap();
        for r in 0..d.len() {
            let g = fastgrasp_grasp::Grasp::<fastgrasp_grasp::ObjectFrame>::new(
                nalgebra::Vector3::from(d.pos[r]),
                d.rot[r],
                d.qpos[r],
            );
            let vr = val.validate(&g);
            if vr.fail_reason == FailReason::Penetration {
                let mut c = val.contacts_at(&g);
                c.sort_by(|a, b| b.1.total_cmp(&a.1));
                c.truncate(4);
                println!("  contacts {c:?}");
            }
            println!(
                "  {:9} pen {:.2} mm disp {:.1} mm settle {:.1} energy {:?}",
                vr.fail_reason.name(),
                d.penetration_mm[r],
                d.max_displacement_mm[r],
                vr.settle_displacement_mm,
                d.energy[r].map(|x| (x * 1e4).round() / 1e4)
            );
        }
    }
    println!(
        "TOTAL {valid}/{total} = {:.1} % valid, mean pen {:.2} mm, {:.0} s, {:?}",
        100.0 * valid as f64 / total as f64,
        pen_sum / total as f64,
        t0.elapsed().as_secs_f64(),
        reasons
    );
}
