//! The proposal optimiser: RMSProp-normalised gradient descent on the palm pose and joints with
//! a decaying step, the gradient by forward finite differences (pose: re-evaluation with the
//! hand shape fixed; joints: MuJoCo FK at `q + ε·e_j`), keeping the lowest-energy iterate.
//! DexGraspNet (Wang et al. 2023, §IV-B) normalises its MALA steps the same way; this keeps the
//! descent and drops the Metropolis acceptance (documented in docs/synth.md).

use fastgrasp_grasp::{Grasp, HAND_DOF, ObjectFrame};
use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::Rng;

use crate::config::SynthConfig;
use crate::energy::{EnergyObject, EnergyTerms, Scratch, evaluate};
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
    let w = &cfg.energy;
    let o = &cfg.optimizer;
    let (mut r, mut t, mut q) = initial_pose(obj.surface, hand, &cfg.init, rng);
    let mut scratch = Scratch::default();
    let mut shape = hand.shape(&q);
    let mut terms = evaluate(hand, &shape, &q, &r, &t, obj, &mut scratch);
    let mut e = terms.total(w);
    let mut best = (e, r, t, q, terms);
    let mut v = [0.0f64; NV];
    let mut g = [0.0f64; NV];
    let mut scale = 1.0;
    for _ in 0..o.iterations {
        let eps = o.fd_eps;
        for k in 0..3 {
            let mut tk = t;
            tk[k] += eps;
            g[k] = (evaluate(hand, &shape, &q, &r, &tk, obj, &mut scratch).total(w) - e) / eps;
            let mut wk = Vector3::zeros();
            wk[k] = eps;
            let rk = rotate(&r, &wk);
            g[3 + k] = (evaluate(hand, &shape, &q, &rk, &t, obj, &mut scratch).total(w) - e) / eps;
        }
        for j in 0..HAND_DOF {
            let mut qj = q;
            qj[j] += eps;
            let sj = hand.shape(&qj);
            g[6 + j] = (evaluate(hand, &sj, &qj, &r, &t, obj, &mut scratch).total(w) - e) / eps;
        }
        let mut step = [0.0f64; NV];
        for k in 0..NV {
            v[k] = o.rmsprop_beta * v[k] + (1.0 - o.rmsprop_beta) * g[k] * g[k];
            let base = match k {
                0..3 => o.step_pos_m,
                3..6 => o.step_rot_rad,
                _ => o.step_joint_rad,
            };
            let s = -scale * base * g[k] / (v[k].sqrt() + 1e-12);
            step[k] = if s.is_finite() {
                s.clamp(-base, base)
            } else {
                0.0
            };
        }
        t += Vector3::new(step[0], step[1], step[2]);
        r = rotate(&r, &Vector3::new(step[3], step[4], step[5]));
        for j in 0..HAND_DOF {
            q[j] += step[6 + j];
        }
        hand.clamp(&mut q);
        shape = hand.shape(&q);
        terms = evaluate(hand, &shape, &q, &r, &t, obj, &mut scratch);
        e = terms.total(w);
        if e < best.0 {
            best = (e, r, t, q, terms);
        }
        scale *= o.decay;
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
