//! Penetration resolution, a stage between the optimiser and the validation: the energy's
//! penetration term is a sampled proxy (box corners, face centres and object surface samples,
//! `energy.rs`), so an optimised hand can still sink a box edge a few millimetres into the object
//! where no sample lies. This stage measures the penetration with the validation scene's own
//! collision geometry (MuJoCo contacts, [`Validator::hand_contacts`]) and moves the hand out
//! just enough: per finger, the deepest penetrating contact point is moved along its separating
//! direction by damped least squares on that finger's joints (the inverse of the squeeze,
//! `squeeze.rs`); contacts of the palm, and whatever the finger joints cannot resolve, move the
//! palm along the separating direction. Repeated until the deepest contact is at most
//! `target_m` (half the validation bound by default) or `max_iters` passes are done; the best
//! (least penetrating) iterate is returned. The validation itself is unchanged: it measures the
//! same depth and still rejects anything above its bound.

use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::hand::{HAND_GEOMS, HandModel};
use crate::validation::Validator;

/// Joints of each finger chain (index, middle, ring, thumb), LEAP order.
const CHAINS: [[usize; 4]; 4] = [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11], [12, 13, 14, 15]];

/// Settings of the penetration-resolution stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResolveParams {
    /// Run the stage at all.
    pub enabled: bool,
    /// Stop once the deepest hand–object contact is at most this deep (m).
    pub target_m: f64,
    /// Extra distance moved beyond the measured excess depth per pass (m).
    pub overshoot_m: f64,
    /// Largest number of passes.
    pub max_iters: usize,
    /// Damping of the finger least squares (m).
    pub damping_m: f64,
    /// Fallback palm back-off step along the approach axis (m).
    pub backoff_step_m: f64,
    /// Largest number of fallback back-off steps.
    pub backoff_steps: usize,
}

impl Default for ResolveParams {
    fn default() -> Self {
        ResolveParams {
            enabled: true,
            target_m: 0.001,
            overshoot_m: 0.0003,
            max_iters: 30,
            damping_m: 0.01,
            backoff_step_m: 0.001,
            backoff_steps: 20,
        }
    }
}

/// Outcome of [`resolve_penetration`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolved {
    /// The grasp with the least penetration found.
    pub grasp: Grasp<ObjectFrame>,
    /// Its deepest hand–object contact (m).
    pub depth_m: f64,
    /// The deepest contact before the stage (m).
    pub initial_depth_m: f64,
    /// Passes that moved the hand.
    pub passes: usize,
}

fn max_depth(c: &[crate::validation::HandContact]) -> f64 {
    c.iter().map(|c| c.depth).fold(0.0, f64::max)
}

/// Move the contact point `c` of finger `f` (0..4; a box of the finger at joints `q`, shape
/// `shape`) `need` m along its separating direction by damped least squares on the finger's 4
/// joints (damping `damping` m), clamped to the joint ranges; returns the distance achieved
/// along that direction to first order (m, ≥ 0).
pub(crate) fn finger_out(
    hand: &mut HandModel,
    q: &mut [f64; fastgrasp_grasp::HAND_DOF],
    shape: &crate::hand::HandShape,
    c: &crate::validation::HandContact,
    f: usize,
    need: f64,
    damping: f64,
) -> f64 {
    let b = &shape.boxes[c.geom];
    let local = b.rot.transpose() * (c.pos - b.center);
    let x0 = b.local(&local);
    let mut jac = [Vector3::zeros(); 4];
    for (col, &j) in CHAINS[f].iter().enumerate() {
        let mut qj = *q;
        qj[j] += 1e-5;
        let s = hand.shape(&qj);
        jac[col] = (s.boxes[c.geom].local(&local) - x0) / 1e-5;
    }
    let mut jjt = Matrix3::identity() * (damping * damping);
    for v in &jac {
        jjt += v * v.transpose();
    }
    let Some(inv) = jjt.try_inverse() else {
        return 0.0;
    };
    let y = inv * (c.out * need);
    let mut moved = Vector3::zeros();
    for (col, &j) in CHAINS[f].iter().enumerate() {
        let dq = jac[col].dot(&y);
        if dq.is_finite() {
            let lim = hand.limits[j];
            let new = (q[j] + dq).clamp(lim[0], lim[1]);
            moved += jac[col] * (new - q[j]);
            q[j] = new;
        }
    }
    moved.dot(&c.out).max(0.0)
}

/// Move grasp `g` out of the object until its deepest MuJoCo contact is at most
/// `p.target_m` (see the module docs).
pub fn resolve_penetration(
    hand: &mut HandModel,
    validator: &mut Validator,
    g: &Grasp<ObjectFrame>,
    p: &ResolveParams,
) -> Resolved {
    let mut cur = *g;
    let mut contacts = validator.hand_contacts(&cur);
    let initial = max_depth(&contacts);
    let mut best = Resolved {
        grasp: cur,
        depth_m: initial,
        initial_depth_m: initial,
        passes: 0,
    };
    for pass in 0..p.max_iters {
        let depth = max_depth(&contacts);
        if depth < best.depth_m {
            best.grasp = cur;
            best.depth_m = depth;
        }
        if depth <= p.target_m {
            best.passes = pass;
            break;
        }
        best.passes = pass + 1;
        let r: Matrix3<f64> = cur.rotation_matrix();
        let mut q = cur.qpos;
        let shape = hand.shape(&q);
        // The deepest penetrating contact of each finger (0..4) and of the palm (4).
        let mut deepest: [Option<usize>; 5] = [None; 5];
        for (i, c) in contacts.iter().enumerate() {
            if c.depth <= p.target_m {
                continue;
            }
            let f = HAND_GEOMS[c.geom].1;
            if deepest[f].is_none_or(|k| contacts[k].depth < c.depth) {
                deepest[f] = Some(i);
            }
        }
        // Palm motion (palm frame): the largest excess the fingers cannot take up.
        let mut palm_shift = Vector3::zeros();
        let mut palm_need = 0.0;
        for (f, k) in deepest.iter().enumerate() {
            let Some(k) = *k else { continue };
            let c = contacts[k];
            let need = c.depth - p.target_m + p.overshoot_m;
            let achieved = if f < 4 {
                finger_out(hand, &mut q, &shape, &c, f, need, p.damping_m)
            } else {
                0.0
            };
            // What the finger did not take up (all of it for the palm) moves the palm.
            let rest = need - achieved;
            if rest > 0.5 * need && rest > palm_need {
                palm_need = rest;
                palm_shift = c.out * rest;
            }
        }
        cur = Grasp::from_matrix(cur.pos + r * palm_shift, &r, q);
        contacts = validator.hand_contacts(&cur);
    }
    let depth = max_depth(&contacts);
    if depth < best.depth_m {
        best.grasp = cur;
        best.depth_m = depth;
    }
    // Fallback when the contact-wise passes stall: back the palm straight off along its
    // approach axis (palm +z points away from the object) in `backoff_step_m` steps.
    // A finger sunk deep into the object (its links wholly inside) has no useful separating
    // direction; the second candidate of each step also opens the fingers that penetrate
    // (their joints scaled toward 0 = straight, by k / backoff_steps).
    if best.depth_m > p.target_m {
        let start = best.grasp;
        let r = start.rotation_matrix();
        let mut sunk = [false; 4];
        for c in validator.hand_contacts(&start) {
            let f = HAND_GEOMS[c.geom].1;
            if f < 4 && c.depth > p.target_m {
                sunk[f] = true;
            }
        }
        'steps: for k in 1..=p.backoff_steps {
            let shift = Vector3::z() * (p.backoff_step_m * k as f64);
            let frac = k as f64 / p.backoff_steps as f64;
            let mut opened = start.qpos;
            for (f, chain) in CHAINS.iter().enumerate() {
                if sunk[f] {
                    for &j in chain {
                        opened[j] *= 1.0 - frac;
                    }
                }
            }
            hand.clamp(&mut opened);
            for q in [start.qpos, opened] {
                let g = Grasp::from_matrix(start.pos + r * shift, &r, q);
                let d = max_depth(&validator.hand_contacts(&g));
                best.passes += 1;
                if d < best.depth_m {
                    best.grasp = g;
                    best.depth_m = d;
                }
                if d <= p.target_m {
                    break 'steps;
                }
            }
        }
    }
    best
}
