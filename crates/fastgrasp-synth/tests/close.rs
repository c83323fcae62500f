//! The finger-closing stage (`close.rs`): a validated grasp whose palm is backed 6 mm off the
//! object and whose fingers are opened comes back with the palm gap closed, at least three
//! fingers touching and no contact deeper than the validation's 2 mm bound; a grasp that
//! already touches everywhere stays (nearly) where it is; on a table the closing keeps the hand
//! above it.

mod common;

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_grasp::{Grasp, ObjectFrame};
use fastgrasp_synth::close::{CloseParams, close_fingers};
use fastgrasp_synth::energy::EnergyObject;
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::init::GRASP_CENTER_IN_PALM;
use fastgrasp_synth::optimize::optimize;
use fastgrasp_synth::resolve::resolve_penetration;
use fastgrasp_synth::surface::ObjectSurface;
use fastgrasp_synth::{SynthConfig, Validator};
use nalgebra::Vector3;

fn max_depth(v: &mut Validator, g: &Grasp<ObjectFrame>) -> f64 {
    v.hand_contacts(g)
        .iter()
        .map(|c| c.depth)
        .fold(0.0, f64::max)
}

/// Sum over the 4 pads of |signed distance| to the surface, and the palm grasp centre's (m).
fn gaps(hand: &mut HandModel, surf: &ObjectSurface, g: &Grasp<ObjectFrame>) -> (f64, f64) {
    let r = g.rotation_matrix();
    let shape = hand.shape(&g.qpos);
    let pads: f64 = hand
        .pad_points(&shape)
        .iter()
        .map(|p| surf.nearest(&(r * p.0 + g.pos)).dist.abs())
        .sum();
    let palm = surf
        .nearest(&(r * Vector3::from(GRASP_CENTER_IN_PALM) + g.pos))
        .dist;
    (pads, palm)
}

#[test]
fn an_opened_backed_off_grasp_is_closed_onto_the_object() {
    let (obj, surf) = common::cylinder6(77);
    let cfg = SynthConfig::default();
    let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, None);
    let mut hand = HandModel::new().unwrap();
    let mut validator = Validator::new(&obj, &cfg.validation).unwrap();
    let p = CloseParams::default();
    let mut tested = 0;
    for k in 0..30 {
        let mut prng = seeded_rng(1, SeedStream::Misc, k);
        let o = optimize(&mut hand, &eo, &cfg, &mut prng);
        let c = close_fingers(&mut hand, &mut validator, &surf, &o.grasp, &p, None).grasp;
        let g = resolve_penetration(&mut hand, &mut validator, &c, &cfg.resolve).grasp;
        if !validator.validate(&g).valid {
            continue;
        }
        // A grasp that already touches: the stage moves the fingers by at most a few steps.
        let again = close_fingers(&mut hand, &mut validator, &surf, &g, &p, None);
        let moved = (again.grasp.pos - g.pos).norm();
        assert!(
            moved <= p.palm_step_m * 3.0 + 1e-9,
            "a touching grasp's palm moved {:.1} mm",
            moved * 1e3
        );
        // Back the palm off 6 mm along its approach axis and open the fingers 30 %.
        let r = g.rotation_matrix();
        let mut q = g.qpos;
        for v in q.iter_mut().take(12) {
            *v *= 0.7;
        }
        let open = Grasp::from_matrix(g.pos + r * Vector3::new(0.0, 0.0, 0.006), &r, q);
        let (pads0, palm0) = gaps(&mut hand, &surf, &open);
        let res = close_fingers(&mut hand, &mut validator, &surf, &open, &p, None);
        let (pads1, palm1) = gaps(&mut hand, &surf, &res.grasp);
        let depth = max_depth(&mut validator, &res.grasp);
        let touching = res.touching.iter().filter(|t| **t).count();
        println!(
            "pad gaps {:.1} → {:.1} mm, palm gap {:.1} → {:.1} mm, {touching} fingers touch, \
             deepest contact {:.2} mm, {} passes",
            pads0 * 1e3,
            pads1 * 1e3,
            palm0 * 1e3,
            palm1 * 1e3,
            depth * 1e3,
            res.passes
        );
        assert!(
            palm1 <= palm0 - 0.003,
            "palm gap {:.1} → {:.1} mm: should close by ≥ 3 mm",
            palm0 * 1e3,
            palm1 * 1e3
        );
        assert!(touching >= 3, "only {touching} fingers touch after closing");
        assert!(
            depth <= cfg.validation.max_penetration_m,
            "closing left a {:.2} mm deep contact (bound 2 mm)",
            depth * 1e3
        );
        tested += 1;
        if tested == 2 {
            return;
        }
    }
    panic!("fewer than 2 validated grasps on a 6 cm cylinder in 30 proposals");
}

/// On a table (the support plane of a 6 cm box resting on it), top-down and pitched proposals
/// closed with the plane keep every hand point within 1 mm below the table (or no deeper than
/// before the stage); closed without it, fingers wrap under the box into the table.
#[test]
fn closing_on_a_table_keeps_the_hand_above_it() {
    use fastgrasp_synth::energy::support_depth;
    let obj = fastgrasp_sim::primitives::box_object("box6", [0.077, 0.057, 0.059], 0.2);
    let mut cfg = SynthConfig::default();
    cfg.init.approach_cone_deg = 70.0;
    cfg.surface.support_plane = true;
    let mut rng = seeded_rng(0, SeedStream::Misc, 9);
    let surf = ObjectSurface::new(&obj, 4096, 0.01, &mut rng).unwrap();
    let z0 = -obj.rest_z;
    let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, Some(z0));
    let mut hand = HandModel::new().unwrap();
    let mut validator = Validator::new(&obj, &cfg.validation).unwrap();
    let depth = |hand: &mut HandModel, g: &Grasp<ObjectFrame>| {
        let s = hand.shape(&g.qpos);
        support_depth(hand, &s, &g.rotation_matrix(), &g.pos, z0)
    };
    let (mut unaware_deep, mut aware_deep) = (0, 0);
    for k in 0..10 {
        let p = optimize(
            &mut hand,
            &eo,
            &cfg,
            &mut seeded_rng(2, SeedStream::Misc, k),
        );
        let before = depth(&mut hand, &p.grasp);
        let with = close_fingers(
            &mut hand,
            &mut validator,
            &surf,
            &p.grasp,
            &cfg.close,
            Some(z0),
        );
        let without = close_fingers(&mut hand, &mut validator, &surf, &p.grasp, &cfg.close, None);
        let (dw, dn) = (
            depth(&mut hand, &with.grasp),
            depth(&mut hand, &without.grasp),
        );
        assert!(
            dw <= cfg.close.max_depth_m.max(before) + 1e-9,
            "proposal {k}: closed {:.1} mm below the table (before {:.1} mm)",
            dw * 1e3,
            before * 1e3
        );
        aware_deep += usize::from(dw > cfg.validation.max_penetration_m);
        unaware_deep += usize::from(dn > cfg.validation.max_penetration_m);
    }
    println!(
        "deeper than 2 mm below the table: {aware_deep} with the plane, {unaware_deep} without"
    );
    assert!(
        unaware_deep >= 2,
        "the table-unaware closing should reach into the table on this box: {unaware_deep} / 10"
    );
}
