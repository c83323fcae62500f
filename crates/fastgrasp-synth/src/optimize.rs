//! The proposal optimiser: RMSProp-normalised gradient descent on the palm pose and joints with
//! a decaying step, the gradient by forward finite differences (pose: re-evaluation with the
//! hand shape fixed; joints: MuJoCo FK at `q + ε·e_j`), keeping the lowest-energy iterate.
//! DexGraspNet (Wang et al. 2023, §IV-B) normalises its MALA steps the same way; this keeps the
//! descent and drops the Metropolis acceptance (documented in docs/synth.md).

use fastgrasp_grasp::{Grasp, HAND_DOF, ObjectFrame};
use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::Rng;

use crate::config::SynthConfig;
use crate::energy::{
    EnergyObject, EnergyTerms, EvalCache, Scratch, evaluate, evaluate_near, evaluate_recording,
};
use crate::hand::HandModel;
use crate::init::initial_pose;

/// Number of optimised variables: position (3), rotation (3), joints (16).
const NV: usize = 6 + HAND_DOF;

/// An optimised proposal.
#[derive(Debug, Clone)]
pub struct Proposal {
    /// The grasp (palm pose in the object frame, joints).
    pub grasp: Grasp<ObjectFrame>,
    /// Final unweighted energy terms.
    pub terms: EnergyTerms,
    /// Final weighted energy.
    pub energy: f64,
}

/// The unweighted energy terms of grasp `g` (e.g. after a later stage moved it).
pub fn grasp_terms(
    hand: &mut HandModel,
    obj: &EnergyObject,
    g: &Grasp<ObjectFrame>,
) -> EnergyTerms {
    let shape = hand.shape(&g.qpos);
    let r = g.rotation_matrix();
    evaluate(
        hand,
        &shape,
        &g.qpos,
        &r,
        &g.pos,
        obj,
        &mut Scratch::default(),
    )
}

fn rotate(r: &Matrix3<f64>, w: &Vector3<f64>) -> Matrix3<f64> {
    Rotation3::new(*w).into_inner() * r
}

/// Optimise one proposal from a random initial pose drawn from `rng`.
pub fn optimize<R: Rng>(
    hand: &mut HandModel,
    obj: &EnergyObject,
    cfg: &SynthConfig,
    rng: &mut R,
) -> Proposal {
    let (r, mut t, q) = initial_pose(obj.surface, hand, &cfg.init, rng);
    let mut scratch = Scratch::default();
    let shape = hand.shape(&q);
    let mut terms = evaluate(hand, &shape, &q, &r, &t, obj, &mut scratch);
    // Collision-free start: back the palm off along its approach axis (palm +z) while the
    // hand penetrates the object (config `init.clear_*`).
    let mut backed = 0.0;
    while terms.pen > 0.0 && cfg.init.clear_step_m > 0.0 && backed < cfg.init.clear_max_m - 1e-12 {
        t += r * Vector3::new(0.0, 0.0, cfg.init.clear_step_m);
        backed += cfg.init.clear_step_m;
        terms = evaluate(hand, &shape, &q, &r, &t, obj, &mut scratch);
    }
    descend(hand, obj, cfg, r, t, q, shape, terms, scratch)
}

/// Run the optimiser (`cfg.optimizer`: iterations, steps, decay) from a given grasp `g`
/// instead of a random initial pose, e.g. to refine a grasp sampled by a generative model
/// (DexGraspNet / GraspTTA-style test-time optimisation). Same descent as [`optimize`]; the
/// lowest-energy iterate is returned (`g` itself when no step lowers the energy).
pub fn optimize_from(
    hand: &mut HandModel,
    obj: &EnergyObject,
    cfg: &SynthConfig,
    g: &Grasp<ObjectFrame>,
) -> Proposal {
    let r = Rotation3::from_matrix(&g.rotation_matrix()).into_inner();
    let (t, q) = (g.pos, g.qpos);
    let mut scratch = Scratch::default();
    let shape = hand.shape(&q);
    let terms = evaluate(hand, &shape, &q, &r, &t, obj, &mut scratch);
    descend(hand, obj, cfg, r, t, q, shape, terms, scratch)
}

/// The descent loop of [`optimize`] from the state (`r`, `t`, `q`) with its shape and terms.
#[allow(clippy::too_many_arguments)]
fn descend(
    hand: &mut HandModel,
    obj: &EnergyObject,
    cfg: &SynthConfig,
    mut r: Matrix3<f64>,
    mut t: Vector3<f64>,
    mut q: [f64; HAND_DOF],
    mut shape: crate::hand::HandShape,
    mut terms: EnergyTerms,
    mut scratch: Scratch,
) -> Proposal {
    let w = &cfg.energy;
    let o = &cfg.optimizer;
    let mut e = terms.total(w);
    let mut best = (e, r, t, q, terms);
    let mut v = [0.0f64; NV];
    let mut g = [0.0f64; NV];
    let mut scale = 1.0;
    // Step multiplier of the rejection rule (`optimizer.reject_uphill`): halved after a
    // rejected step, grown back ×1.25 (to 1) after an accepted one.
    let mut local = 1.0f64;
    let mut have_grad = false;
    // The evaluation of the current state, recorded for the finite-difference probes.
    let mut cache = EvalCache::default();
    let mut cache_fresh = false;
    for _ in 0..o.iterations {
        let eps = o.fd_eps;
        if !have_grad && o.fd_reuse && !cache_fresh {
            // Same terms as `terms` (bit for bit); only records what the probes reuse.
            evaluate_recording(hand, &shape, &q, &r, &t, obj, &mut scratch, &mut cache);
        }
        let mut probe = |hand: &HandModel,
                         shape: &crate::hand::HandShape,
                         q: &[f64; HAND_DOF],
                         r: &Matrix3<f64>,
                         t: &Vector3<f64>| {
            if o.fd_reuse {
                evaluate_near(hand, shape, q, r, t, obj, &mut scratch, &cache).total(w)
            } else {
                evaluate(hand, shape, q, r, t, obj, &mut scratch).total(w)
            }
        };
        for k in 0..3 {
            if have_grad {
                break;
            }
            let mut tk = t;
            tk[k] += eps;
            g[k] = (probe(hand, &shape, &q, &r, &tk) - e) / eps;
            let mut wk = Vector3::zeros();
            wk[k] = eps;
            let rk = rotate(&r, &wk);
            g[3 + k] = (probe(hand, &shape, &q, &rk, &t) - e) / eps;
        }
        for j in 0..HAND_DOF {
            if have_grad {
                break;
            }
            let mut qj = q;
            qj[j] += eps;
            let sj = hand.shape(&qj);
            g[6 + j] = (probe(hand, &sj, &qj, &r, &t) - e) / eps;
        }
        let mut step = [0.0f64; NV];
        for k in 0..NV {
            v[k] = o.rmsprop_beta * v[k] + (1.0 - o.rmsprop_beta) * g[k] * g[k];
            let base = match k {
                0..3 => o.step_pos_m,
                3..6 => o.step_rot_rad,
                _ => o.step_joint_rad,
            };
            let s = -scale * local * base * g[k] / (v[k].sqrt() + 1e-12);
            step[k] = if s.is_finite() {
                s.clamp(-base, base)
            } else {
                0.0
            };
        }
        let nt = t + Vector3::new(step[0], step[1], step[2]);
        let nr = rotate(&r, &Vector3::new(step[3], step[4], step[5]));
        let mut nq = q;
        for j in 0..HAND_DOF {
            nq[j] += step[6 + j];
        }
        hand.clamp(&mut nq);
        let nshape = hand.shape(&nq);
        let nterms = if o.fd_reuse {
            evaluate_recording(hand, &nshape, &nq, &nr, &nt, obj, &mut scratch, &mut cache)
        } else {
            evaluate(hand, &nshape, &nq, &nr, &nt, obj, &mut scratch)
        };
        cache_fresh = o.fd_reuse;
        let ne = nterms.total(w);
        scale *= o.decay;
        if o.reject_uphill && ne > e {
            // Rejected (DexGraspNet's MALA keeps the old state on rejection): the gradient
            // here is unchanged, retry with half the step.
            local *= 0.5;
            have_grad = true;
            continue;
        }
        local = (local * 1.25).min(1.0);
        have_grad = false;
        (t, r, q, shape, terms, e) = (nt, nr, nq, nshape, nterms, ne);
        if e < best.0 {
            best = (e, r, t, q, terms);
        }
    }
    let (energy, r, t, q, terms) = best;
    // Re-orthonormalise before converting to Euler angles.
    let r = Rotation3::from_matrix(&r).into_inner();
    Proposal {
        grasp: Grasp::from_matrix(t, &r, q),
        terms,
        energy,
    }
}
