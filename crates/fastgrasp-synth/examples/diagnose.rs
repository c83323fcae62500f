//! Development diagnostic: why proposals slip. Synthesises one round of proposals on a few
//! training objects (as `probe`) and, per proposal, runs all six tests without early exit and
//! prints each direction's end displacement, the squeeze-only settling motion, the contacts per
//! finger before and after settling, and each pad's / the palm centre's signed distance to the
//! surface. `cargo run --release -p fastgrasp-synth --example diagnose -- N NOBJ [config.toml]`
use fastgrasp_grasp::{Grasp, ObjectFrame};
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::surface::ObjectSurface;
use fastgrasp_synth::{FailReason, SynthConfig, Validator, synth_object::synth_object};
use nalgebra::Vector3;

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
    let train: Vec<_> = fastgrasp_objects::default_set(0)
        .unwrap()
        .into_iter()
        .filter(|o| o.split == fastgrasp_core::Split::Train)
        .collect();
    let mut hand = HandModel::new().unwrap();
    // OBJECTS=16,193 picks train-list indices instead.
    let picks: Vec<usize> = match std::env::var("OBJECTS") {
        Ok(s) => s.split(',').map(|x| x.trim().parse().unwrap()).collect(),
        Err(_) => (0..nobj).map(|k| k * train.len() / nobj).collect(),
    };
    for i in picks {
        let o = &train[i];
        let d = synth_object(o, i, &cfg, &|| {}).unwrap();
        let mut rng = fastgrasp_core::seeded_rng(0, fastgrasp_core::SeedStream::Misc, 1);
        let surf = ObjectSurface::new(o, 4096, 0.01, &mut rng).unwrap();
        let mut val = Validator::new(o, &cfg.validation).unwrap();
        println!("{} dims {:?}", o.id, o.dims_m);
        for r in 0..d.len() {
            let g = Grasp::<ObjectFrame>::new(Vector3::from(d.pos[r]), d.rot[r], d.qpos[r]);
            let reason = FailReason::from_code(d.fail_reason[r]).unwrap().name();
            let shape = hand.shape(&g.qpos);
            let rm = g.rotation_matrix();
            let palm = Vector3::from(fastgrasp_synth::init::GRASP_CENTER_IN_PALM);
            let dist: Vec<f64> = hand
                .pad_points(&shape)
                .iter()
                .map(|p| p.0)
                .chain(std::iter::once(palm))
                .map(|p| (surf.nearest(&(rm * p + g.pos)).dist * 1e3).round())
                .collect();
            if matches!(reason, "penetration" | "self_penetration") {
                println!("  {reason:10} pads/palm mm {dist:?}");
                continue;
            }
            let dg = val.diagnose(&g);
            println!(
                "  {reason:9} disp mm {:?} settle {:.1} start {:?} settled {:?} pads/palm mm {dist:?} fc {:.2}",
                dg.displacement_m.map(|x| (x * 1e3).round()),
                dg.settle_m * 1e3,
                dg.contacts_start,
                dg.contacts_settled,
                d.energy[r][1]
            );
        }
    }
}
