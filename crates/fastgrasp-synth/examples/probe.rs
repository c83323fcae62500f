//! Development probe: synthesise a few grasps on a few objects and print validation outcomes.
use fastgrasp_synth::{SynthConfig, synth_object::synth_object};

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
    for k in 0..nobj {
        let i = k * train.len() / nobj;
        let o = &train[i];
        let t = std::time::Instant::now();
        let d = synth_object(o, i, &cfg, &|| {}).unwrap();
        let valid: usize = d.valid.iter().map(|&v| v as usize).sum();
        println!(
            "{} dims {:?} mass {:.3}: {valid}/{} valid in {:.1}s",
            o.id,
            o.dims_m,
            o.mass_kg,
            d.len(),
            t.elapsed().as_secs_f64()
        );
        let mut val = fastgrasp_synth::Validator::new(o, &cfg.validation).unwrap();
        for r in 0..d.len() {
            let g = fastgrasp_grasp::Grasp::<fastgrasp_grasp::ObjectFrame>::new(
                nalgebra::Vector3::from(d.pos[r]),
                d.rot[r],
                d.qpos[r],
            );
            let v = val.validate(&g);
            if std::env::var("QUIET").is_ok() {
                continue;
            }
            println!(
                "  fail {} pen {:.2} mm disp {:.1} mm settle {:.1} energy {:?}",
                d.fail_reason[r],
                d.penetration_mm[r],
                d.max_displacement_mm[r],
                v.settle_displacement_mm,
                d.energy[r].map(|x| (x * 1e4).round() / 1e4)
            );
        }
    }
}

#[allow(dead_code)]
fn unused() {}
