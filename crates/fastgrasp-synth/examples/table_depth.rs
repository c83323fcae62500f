//! Development probe for table-aware synthesis (`[surface] support_plane = true`): for each
//! proposal, the deepest hand point below the table plane (mm) after the optimiser, after the
//! closing and after the penetration resolution, and the validation outcome — which stage
//! puts the hand into the table.
//! `cargo run --release -p fastgrasp-synth --example table_depth -- N NOBJ [config.toml]`
//! (`TABLE_UNAWARE_CLOSE=1`: the closing ignores the table, as before it knew of it).
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_synth::close::close_fingers;
use fastgrasp_synth::energy::{EnergyObject, support_depth};
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::optimize::optimize;
use fastgrasp_synth::resolve::resolve_penetration;
use fastgrasp_synth::surface::ObjectSurface;
use fastgrasp_synth::synth_object::stream;
use fastgrasp_synth::{SynthConfig, Validator};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10);
    let nobj: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(12);
    let mut cfg = match args.get(3) {
        Some(p) => SynthConfig::from_toml_file(std::path::Path::new(p)).unwrap(),
        None => SynthConfig::default(),
    };
    cfg.surface.support_plane = true;
    let train: Vec<_> = fastgrasp_objects::default_set(0)
        .unwrap()
        .into_iter()
        .filter(|o| o.split == fastgrasp_core::Split::Train)
        .collect();
    let bound = cfg.validation.max_penetration_m;
    // Counts: table-deep after (optimise, close, resolve); object-penetration fails; valid.
    let (mut t_opt, mut t_close, mut t_res, mut obj_pen, mut valid, mut total) = (0, 0, 0, 0, 0, 0);
    for k in 0..nobj {
        let i = k * train.len() / nobj;
        let o = &train[i];
        let mut rng = seeded_rng(cfg.seed, SeedStream::Misc, stream(i, 0xFF_FFFF));
        let surf =
            ObjectSurface::new(o, cfg.surface.samples, cfg.surface.cell_m, &mut rng).unwrap();
        let z0 = -o.rest_z;
        let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, Some(z0));
        let mut hand = HandModel::new().unwrap();
        let mut validator = Validator::new(o, &cfg.validation).unwrap();
        let depth = |hand: &mut HandModel, g: &fastgrasp_grasp::Grasp<_>| {
            let s = hand.shape(&g.qpos);
            support_depth(hand, &s, &g.rotation_matrix(), &g.pos, z0)
        };
        let mut line = String::new();
        for j in 0..n {
            let mut prng = seeded_rng(cfg.seed, SeedStream::Misc, stream(i, j));
            let p = optimize(&mut hand, &eo, &cfg, &mut prng);
            let d0 = depth(&mut hand, &p.grasp);
            let plane = (std::env::var("TABLE_UNAWARE_CLOSE").is_err()).then_some(z0);
            let c = close_fingers(
                &mut hand,
                &mut validator,
                &surf,
                &p.grasp,
                &cfg.close,
                plane,
            );
            let g1 = if c.passes > 0 { c.grasp } else { p.grasp };
            let d1 = depth(&mut hand, &g1);
            let r = resolve_penetration(&mut hand, &mut validator, &g1, &cfg.resolve);
            let g2 = if r.passes > 0 { r.grasp } else { g1 };
            let d2 = depth(&mut hand, &g2);
            let v = validator.validate(&g2);
            total += 1;
            t_opt += usize::from(d0 > bound);
            t_close += usize::from(d1 > bound);
            t_res += usize::from(d2 > bound);
            obj_pen += usize::from(v.penetration_mm > bound * 1e3);
            valid += usize::from(v.valid && d2 <= bound);
            line += &format!(
                " {:.0}/{:.0}/{:.0}{}",
                d0 * 1e3,
                d1 * 1e3,
                d2 * 1e3,
                if v.valid && d2 <= bound { "v" } else { "" }
            );
        }
        println!("{:<14} h {:.1} cm:{line}", o.id, o.dims_m[2] * 100.0);
    }
    println!(
        "{total} proposals: table > {:.0} mm after optimise {t_opt}, after close {t_close}, after resolve {t_res}; object penetration > bound {obj_pen}; valid {valid}",
        bound * 1e3
    );
}
