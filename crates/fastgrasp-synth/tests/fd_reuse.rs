//! The optimiser's finite-difference probes reuse the current state's evaluation
//! (`energy::evaluate_near`, `optimizer.fd_reuse`): the energy of a probed state must equal the
//! full evaluation's bit for bit — for probes that move one joint, translate or rotate the palm by
//! ε, and for moves larger than the candidate margin (scanned in full) — and a whole proposal
//! must come out identical with and without the reuse.

mod common;

use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_synth::SynthConfig;
use fastgrasp_synth::energy::{
    CANDIDATE_MARGIN_M, EnergyObject, EvalCache, Scratch, evaluate, evaluate_near,
    evaluate_recording,
};
use fastgrasp_synth::hand::HandModel;
use fastgrasp_synth::init::initial_pose;
use fastgrasp_synth::optimize::optimize;
use nalgebra::{Rotation3, Vector3};

#[test]
fn near_evaluation_equals_full() {
    // A 6 cm cylinder on a table (the support plane on), hands started inside and around it.
    let (obj, surf) = common::cylinder6(5);
    let cfg = SynthConfig::default();
    let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, Some(-obj.rest_z));
    let mut hand = HandModel::new().unwrap();
    let mut scratch = Scratch::default();
    let (mut probes, mut penetrating) = (0, 0);
    for k in 0..12 {
        let mut prng = seeded_rng(3, SeedStream::Misc, k);
        let (r, t, q) = initial_pose(&surf, &hand, &cfg.init, &mut prng);
        // Sink the palm 5 mm toward the object so that several boxes hold samples.
        let t = t + r * Vector3::new(0.0, 0.0, -0.005);
        let shape = hand.shape(&q);
        let mut cache = EvalCache::default();
        let base = evaluate_recording(&hand, &shape, &q, &r, &t, &eo, &mut scratch, &mut cache);
        assert_eq!(base, evaluate(&hand, &shape, &q, &r, &t, &eo, &mut scratch));
        if base.pen > 0.0 {
            penetrating += 1;
        }
        // ε probes (the optimiser's 1e-5) and moves beyond the candidate margin (2 mm, 0.05 rad).
        for step in [1e-5, 4.0 * CANDIDATE_MARGIN_M] {
            for a in 0..3 {
                let mut tk = t;
                tk[a] += step;
                let mut w = Vector3::zeros();
                w[a] = step * 25.0;
                let rk = Rotation3::new(w).into_inner() * r;
                for (rr, tt) in [(r, tk), (rk, t)] {
                    let full = evaluate(&hand, &shape, &q, &rr, &tt, &eo, &mut scratch);
                    let near =
                        evaluate_near(&hand, &shape, &q, &rr, &tt, &eo, &mut scratch, &cache);
                    assert_eq!(near, full, "pose probe {k}/{a}, step {step}");
                    probes += 1;
                }
            }
            for j in 0..16 {
                let mut qj = q;
                qj[j] += step * 25.0;
                let sj = hand.shape(&qj);
                let full = evaluate(&hand, &sj, &qj, &r, &t, &eo, &mut scratch);
                let near = evaluate_near(&hand, &sj, &qj, &r, &t, &eo, &mut scratch, &cache);
                assert_eq!(near, full, "joint probe {k}/{j}, step {step}");
                probes += 1;
            }
        }
    }
    assert_eq!(probes, 12 * 2 * (6 + 16));
    assert!(
        penetrating >= 6,
        "the test needs penetrating states: {penetrating} / 12"
    );
}

#[test]
fn a_proposal_is_identical_with_and_without_reuse() {
    let (_, surf) = common::cylinder6(77);
    let mut cfg = SynthConfig::default();
    cfg.optimizer.iterations = 120;
    let eo = EnergyObject::new(&surf, cfg.surface.clearance_m, None);
    let mut hand = HandModel::new().unwrap();
    for k in 0..3 {
        let mut with = cfg.clone();
        with.optimizer.fd_reuse = true;
        let mut without = cfg.clone();
        without.optimizer.fd_reuse = false;
        let a = optimize(
            &mut hand,
            &eo,
            &with,
            &mut seeded_rng(1, SeedStream::Misc, k),
        );
        let b = optimize(
            &mut hand,
            &eo,
            &without,
            &mut seeded_rng(1, SeedStream::Misc, k),
        );
        assert_eq!(a.energy.to_bits(), b.energy.to_bits(), "proposal {k}");
        assert_eq!(a.terms, b.terms, "proposal {k}");
        assert_eq!(a.grasp.pos, b.grasp.pos, "proposal {k}");
        assert_eq!(a.grasp.qpos, b.grasp.qpos, "proposal {k}");
    }
}
