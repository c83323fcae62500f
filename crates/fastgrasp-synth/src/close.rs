//! Finger closing, a stage between the optimiser and the penetration resolution: the optimised
//! fingertip pads often stop several millimetres short of the surface (the energy balances
//! `dist` against the penetration clearance and the optimiser's last steps are small), and in
//! the validation the squeeze then swings those fingers in and the first one to arrive pushes
//! the free object before the opposing ones close (the settling motion that fails `slip_+x`,
//! docs/synth.md). This stage closes each finger until it touches, as GraspIt!'s auto-grasp
//! (Miller & Allen 2004, "close the fingers until contact") and the contact goal of DexGraspNet
//! (`E_dis` → 0): per pass, every finger without a MuJoCo contact of the validation scene
//! ([`Validator::hand_contacts`], depth > 0) moves its pad at most `step_m` toward its nearest
//! surface sample by damped least squares on its 4 joints (as `squeeze.rs`, depth 0); a finger
//! stops when any of its boxes touches, when its pad reaches the surface or when its joints no
//! longer move. The touching depth is at most about one step; [`crate::resolve`] runs after it.
//! With a support plane (the object on a table), neither a palm step nor a finger motion may
//! take a hand point deeper below the table than `max_depth_m` (or than it was before the
//! stage): unaware of the table, the stage closed fingers around small objects into it in 57
//! of 120 table-aware proposals (examples/table_depth.rs). The validation is unchanged.

use fastgrasp_grasp::{Grasp, ObjectFrame};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::energy::support_depth;
use crate::hand::{HAND_GEOMS, HandModel};
use crate::resolve::finger_out;
use crate::surface::ObjectSurface;
use crate::validation::Validator;

/// Joints of each finger chain (index, middle, ring, thumb), LEAP order.
const CHAINS: [[usize; 4]; 4] = [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9, 10, 11], [12, 13, 14, 15]];

/// Settings of the finger-closing stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CloseParams {
    /// Run the stage at all.
    pub enabled: bool,
    /// Largest pad motion per pass (m); also about the deepest touch it leaves.
    pub step_m: f64,
    /// Largest number of passes (`passes × step_m` = the longest pad travel).
    pub max_passes: usize,
    /// A pad this close to its nearest surface sample counts as arrived (m).
    pub reach_m: f64,
    /// Damping of the least squares (m), = `validation.squeeze_damping_m`.
    pub damping_m: f64,
    /// Palm approach step along the palm normal before the fingers close (m).
    pub palm_step_m: f64,
    /// Largest number of palm approach steps (0 = no palm approach).
    pub palm_steps: usize,
    /// Deepest hand–object contact a palm approach step may leave after pushing the touching
    /// fingers back out (m); a deeper step is not taken and the approach stops. Neither a palm
    /// step nor a finger motion may raise the deepest self-penetration of the sphere proxies
    /// above this (or above its value before the stage).
    pub max_depth_m: f64,
}

impl Default for CloseParams {
    fn default() -> Self {
        CloseParams {
            enabled: true,
            step_m: 0.001,
            max_passes: 30,
            reach_m: 0.0005,
            damping_m: 0.01,
            palm_step_m: 0.001,
            palm_steps: 30,
            max_depth_m: 0.001,
        }
    }
}

/// Outcome of [`close_fingers`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Closed {
    /// The grasp with the palm moved to touch and the fingers closed.
    pub grasp: Grasp<ObjectFrame>,
    /// Fingers (index, middle, ring, thumb) touching the object at the end.
    pub touching: [bool; 4],
    /// Palm steps plus passes that moved a finger.
    pub passes: usize,
}

/// Close the fingers of grasp `g` until they touch the object (see the module docs);
/// `support_z` = the object-frame height of the table plane when the object rests on one (m).
pub fn close_fingers(
    hand: &mut HandModel,
    validator: &mut Validator,
    surf: &ObjectSurface,
    g: &Grasp<ObjectFrame>,
    p: &CloseParams,
    support_z: Option<f64>,
) -> Closed {
    let r = g.rotation_matrix();
    let table0 = table_depth(hand, g, support_z);
    let (pos, mut q, mut passes) = approach_palm(hand, validator, g, p, support_z, table0);
    let g: &Grasp<ObjectFrame> = &Grasp::from_matrix(pos, &r, q);
    let spen0 = max_spen(hand, &q);
    let table_limit = p.max_depth_m.max(table0);
    let mut done = [false; 4];
    let mut touching = [false; 4];
    for pass in 0..=p.max_passes {
        let cur = Grasp::from_matrix(g.pos, &r, q);
        for c in validator.hand_contacts(&cur) {
            let f = HAND_GEOMS[c.geom].1;
            if f < 4 && c.depth > 0.0 {
                touching[f] = true;
                done[f] = true;
            }
        }
        if done.iter().all(|d| *d) || pass == p.max_passes {
            break;
        }
        let shape = hand.shape(&q);
        let pads = hand.pad_points(&shape);
        let jac = hand.pad_jacobian(&q, 1e-5);
        let mut moved_any = false;
        for (f, chain) in CHAINS.iter().enumerate() {
            if done[f] {
                continue;
            }
            let x = r * pads[f].0 + g.pos;
            let hit = surf.nearest(&x);
            let to = surf.points[hit.index] - x;
            if to.norm() <= p.reach_m || hit.dist <= 0.0 {
                done[f] = true;
                continue;
            }
            let dx: Vector3<f64> = r.transpose() * (to * (p.step_m / to.norm()).min(1.0));
            let mut jjt = Matrix3::identity() * (p.damping_m * p.damping_m);
            for &j in chain {
                jjt += jac[f][j] * jac[f][j].transpose();
            }
            let Some(inv) = jjt.try_inverse() else {
                done[f] = true;
                continue;
            };
            let y = inv * dx;
            let before = q;
            let mut moved = 0.0f64;
            for &j in chain {
                let dq = jac[f][j].dot(&y);
                if dq.is_finite() {
                    let lim = hand.limits[j];
                    let new = (q[j] + dq).clamp(lim[0], lim[1]);
                    moved = moved.max((new - q[j]).abs());
                    q[j] = new;
                }
            }
            let spen = max_spen(hand, &q);
            let table = table_depth(hand, &Grasp::from_matrix(g.pos, &r, q), support_z);
            if spen > p.max_depth_m.max(spen0) || table > table_limit {
                q = before;
                done[f] = true;
            } else if moved < 1e-5 {
                done[f] = true;
            } else {
                moved_any = true;
            }
        }
        if !moved_any {
            break;
        }
        passes += 1;
    }
    Closed {
        grasp: Grasp::from_matrix(g.pos, &r, q),
        touching,
        passes,
    }
}

/// Move the palm toward the object along its normal (palm −z) in `palm_step_m` steps until the
/// palm touches; after each step the fingers that then penetrate are pushed back out along
/// their contacts' separating directions (as [`crate::resolve`]); a step that still leaves a
/// contact deeper than `max_depth_m` is not taken. Returns the palm position, the joints and
/// the number of steps taken.
fn approach_palm(
    hand: &mut HandModel,
    validator: &mut Validator,
    g: &Grasp<ObjectFrame>,
    p: &CloseParams,
    support_z: Option<f64>,
    table0: f64,
) -> (Vector3<f64>, [f64; fastgrasp_grasp::HAND_DOF], usize) {
    let r = g.rotation_matrix();
    let (mut pos, mut q) = (g.pos, g.qpos);
    let palm_touching = |c: &[crate::validation::HandContact]| {
        c.iter().any(|c| HAND_GEOMS[c.geom].1 == 4 && c.depth > 0.0)
    };
    if palm_touching(&validator.hand_contacts(g)) {
        return (pos, q, 0);
    }
    let spen0 = max_spen(hand, &q);
    for k in 0..p.palm_steps {
        let cand_pos = pos + r * Vector3::new(0.0, 0.0, -p.palm_step_m);
        let mut cq = q;
        let mut contacts = validator.hand_contacts(&Grasp::from_matrix(cand_pos, &r, cq));
        for _ in 0..3 {
            let shape = hand.shape(&cq);
            let mut deepest: [Option<usize>; 4] = [None; 4];
            for (i, c) in contacts.iter().enumerate() {
                let f = HAND_GEOMS[c.geom].1;
                if f < 4 && c.depth > 0.0 && deepest[f].is_none_or(|j| contacts[j].depth < c.depth)
                {
                    deepest[f] = Some(i);
                }
            }
            if deepest.iter().all(|d| d.is_none()) {
                break;
            }
            for (f, i) in deepest.iter().enumerate() {
                if let Some(i) = *i {
                    let c = contacts[i];
                    finger_out(hand, &mut cq, &shape, &c, f, c.depth, p.damping_m);
                }
            }
            contacts = validator.hand_contacts(&Grasp::from_matrix(cand_pos, &r, cq));
        }
        let depth = contacts.iter().map(|c| c.depth).fold(0.0, f64::max);
        let spen = max_spen(hand, &cq);
        let table = table_depth(hand, &Grasp::from_matrix(cand_pos, &r, cq), support_z);
        if depth > p.max_depth_m
            || spen > p.max_depth_m.max(spen0)
            || table > p.max_depth_m.max(table0)
        {
            return (pos, q, k);
        }
        (pos, q) = (cand_pos, cq);
        if palm_touching(&contacts) {
            return (pos, q, k + 1);
        }
    }
    (pos, q, p.palm_steps)
}

/// Deepest hand point below the support plane `support_z` for grasp `g` (m; 0 without a plane).
fn table_depth(hand: &mut HandModel, g: &Grasp<ObjectFrame>, support_z: Option<f64>) -> f64 {
    support_z.map_or(0.0, |z0| {
        let s = hand.shape(&g.qpos);
        support_depth(hand, &s, &g.rotation_matrix(), &g.pos, z0)
    })
}

/// Deepest self-penetration of the sphere proxies at joints `q` (m).
fn max_spen(hand: &mut HandModel, q: &[f64; fastgrasp_grasp::HAND_DOF]) -> f64 {
    let s = hand.shape(q);
    hand.self_penetration(&s).1
}
