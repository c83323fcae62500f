//! The LEAP hand's collision boxes in the palm frame for given joint angles, by MuJoCo forward
//! kinematics (`mj_kinematics`) on the project's LEAP MJCF (`fastgrasp_grasp::LEAP_HAND_MJCF`, the
//! blocks the simulator splices), plus the points the energy uses: fingertip pads, box sample
//! points and sphere proxies for self-penetration.

use std::sync::Arc;

use fastgrasp_grasp::hand_kinematics::LEAP_HAND_MJCF;
use fastgrasp_grasp::{HAND_DOF, HAND_JOINT_NAMES};
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use nalgebra::{Matrix3, Vector3};

use crate::error::SynthError;

/// The hand's collision geoms (all boxes) and the finger they belong to
/// (0 index, 1 middle, 2 ring, 3 thumb, 4 palm).
pub const HAND_GEOMS: [(&str, usize); 20] = [
    ("palm_col", 4),
    ("if_bs_col", 0),
    ("if_px_col", 0),
    ("if_md_col", 0),
    ("if_ds_col", 0),
    ("if_tip_col", 0),
    ("mf_bs_col", 1),
    ("mf_px_col", 1),
    ("mf_md_col", 1),
    ("mf_ds_col", 1),
    ("mf_tip_col", 1),
    ("rf_bs_col", 2),
    ("rf_px_col", 2),
    ("rf_md_col", 2),
    ("rf_ds_col", 2),
    ("rf_tip_col", 2),
    ("th_mp_col", 3),
    ("th_px_col", 3),
    ("th_ds_col", 3),
    ("th_tip_col", 3),
];

/// Indices into [`HAND_GEOMS`] of the four fingertip boxes (index, middle, ring, thumb).
pub const TIP_GEOMS: [usize; 4] = [5, 10, 15, 19];

/// Self-penetration split into parts (each `(sum, deepest)` in m): the six finger pairs
/// (index–middle, index–ring, index–thumb, middle–ring, middle–thumb, ring–thumb) and the ten
/// curling geoms against the palm. The energy's `spen` is [`Self::sum`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SelfPenetration {
    /// Per finger pair: (Σ overlap, deepest overlap) of their sphere proxies (m).
    pub pairs: [(f64, f64); 6],
    /// Per curling geom: (Σ, deepest) depth of its proxies inside the palm box (m).
    pub curl: [(f64, f64); 10],
}

impl SelfPenetration {
    /// Σ over the parts in a fixed order (m).
    pub fn sum(&self) -> f64 {
        self.pairs.iter().map(|p| p.0).sum::<f64>() + self.curl.iter().map(|p| p.0).sum::<f64>()
    }

    /// The deepest overlap (m).
    pub fn max(&self) -> f64 {
        self.pairs
            .iter()
            .chain(&self.curl)
            .map(|p| p.1)
            .fold(0.0, f64::max)
    }
}

/// Upper bound on the number of sphere proxies of the finger geoms (checked in
/// [`HandModel::new`]).
const MAX_PROXIES: usize = 128;

/// Geoms that may curl into the palm (distal and middle links): tested against `palm_col`.
const CURLING: [usize; 10] = [3, 4, 5, 8, 9, 10, 13, 14, 15, 19];

/// An oriented box in the palm frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BoxPose {
    /// Centre (m).
    pub center: Vector3<f64>,
    /// Box axes as columns (box → palm).
    pub rot: Matrix3<f64>,
    /// Half extents (m).
    pub half: Vector3<f64>,
}

impl BoxPose {
    /// Signed distance of point `p` (same frame as the box) to the box surface (m; < 0 inside).
    pub fn sdf(&self, p: &Vector3<f64>) -> f64 {
        let l = self.rot.transpose() * (p - self.center);
        let q = l.abs() - self.half;
        let outside = Vector3::new(q.x.max(0.0), q.y.max(0.0), q.z.max(0.0)).norm();
        outside + q.x.max(q.y).max(q.z).min(0.0)
    }

    /// A point given in box-local coordinates, in the box's frame.
    pub fn local(&self, l: &Vector3<f64>) -> Vector3<f64> {
        self.center + self.rot * l
    }
}

/// The hand's boxes for one joint configuration (palm frame), order [`HAND_GEOMS`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HandShape {
    /// Box poses, order [`HAND_GEOMS`] (a fixed array: the optimiser builds ~5 000 shapes per
    /// proposal).
    pub boxes: [BoxPose; HAND_GEOMS.len()],
}

/// A fingertip pad: centre of the tip box face that moves toward the object when the finger
/// curls, and that face's outward normal (box-local).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pad {
    /// Index into [`HAND_GEOMS`].
    pub geom: usize,
    /// Pad point in box-local coordinates (m).
    pub local: Vector3<f64>,
    /// Outward pad normal in box-local coordinates (unit).
    pub normal: Vector3<f64>,
}

/// Forward kinematics of the LEAP hand's collision boxes; owns one `MjData`.
pub struct HandModel {
    data: MjData<Arc<MjModel>>,
    qpos_adr: [usize; HAND_DOF],
    geom_ids: Vec<usize>,
    palm_body: usize,
    /// Joint limits (rad), LEAP order.
    pub limits: [[f64; 2]; HAND_DOF],
    /// The four fingertip pads (index, middle, ring, thumb).
    pub pads: [Pad; 4],
    /// Sphere proxies per geom: (box-local centre, radius m).
    spheres: Vec<Vec<(Vector3<f64>, f64)>>,
}

impl HandModel {
    /// Load the embedded LEAP MJCF and derive pads and proxies.
    pub fn new() -> Result<Self, SynthError> {
        let model = MjModel::from_xml_string(LEAP_HAND_MJCF).map_err(|e| SynthError::Model {
            name: "leap_right_hand".into(),
            msg: format!("{e}"),
        })?;
        let model = Arc::new(model);
        let missing = |kind: &str, name: &str| SynthError::Model {
            name: "leap_right_hand".into(),
            msg: format!("no {kind} named `{name}`; use assets/robot/leap_right_hand.xml"),
        };
        let mut qpos_adr = [0usize; HAND_DOF];
        let mut limits = [[0.0; 2]; HAND_DOF];
        for (i, name) in HAND_JOINT_NAMES.iter().enumerate() {
            let j = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, name)
                .ok_or_else(|| missing("joint", name))?;
            qpos_adr[i] = model.jnt_qposadr()[j] as usize;
            limits[i] = model.jnt_range()[j];
        }
        let mut geom_ids = Vec::new();
        let mut halves = Vec::new();
        for (name, _) in HAND_GEOMS {
            let g = model
                .name_to_id(MjtObjBase::mjOBJ_GEOM, name)
                .ok_or_else(|| missing("geom", name))?;
            geom_ids.push(g);
            let s = model.geom_size()[g];
            halves.push(Vector3::new(s[0], s[1], s[2]));
        }
        let palm_body = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, "palm")
            .ok_or_else(|| missing("body", "palm"))?;
        let data = MjData::new(model.clone());
        let spheres: Vec<Vec<(Vector3<f64>, f64)>> = halves.iter().map(sphere_proxies).collect();
        let proxies: usize = spheres.iter().map(Vec::len).sum();
        if proxies > MAX_PROXIES {
            return Err(SynthError::Model {
                name: "leap_right_hand".into(),
                msg: format!("{proxies} sphere proxies, more than the {MAX_PROXIES} supported"),
            });
        }
        let mut hm = HandModel {
            data,
            qpos_adr,
            geom_ids,
            palm_body,
            limits,
            pads: [Pad {
                geom: 0,
                local: Vector3::zeros(),
                normal: Vector3::zeros(),
            }; 4],
            spheres,
        };
        hm.pads = hm.derive_pads(&halves);
        Ok(hm)
    }

    /// Pick, per fingertip box, the face whose normal best follows the tip's motion when the
    /// finger's last two joints flex (the pad that touches the object), at a mild flexion.
    fn derive_pads(&mut self, halves: &[Vector3<f64>]) -> [Pad; 4] {
        let q_ref: [f64; HAND_DOF] = [
            0.4, 0.0, 0.4, 0.3, 0.4, 0.0, 0.4, 0.3, 0.4, 0.0, 0.4, 0.3, 1.3, 0.3, 0.4, 0.3,
        ];
        let curl: [[usize; 2]; 4] = [[2, 3], [6, 7], [10, 11], [14, 15]];
        let base = self.shape(&q_ref);
        let mut q = q_ref;
        for joints in curl.iter() {
            for &j in joints {
                q[j] += 1e-3;
            }
        }
        let moved = self.shape(&q);
        let mut pads = [Pad {
            geom: 0,
            local: Vector3::zeros(),
            normal: Vector3::zeros(),
        }; 4];
        for (f, &g) in TIP_GEOMS.iter().enumerate() {
            let b = &base.boxes[g];
            let v = moved.boxes[g].center - b.center;
            let v_local = b.rot.transpose() * v;
            // the face normal (±axis) most aligned with the motion
            let mut best = (f64::NEG_INFINITY, Vector3::zeros());
            for axis in 0..3 {
                for s in [-1.0, 1.0] {
                    let mut n = Vector3::zeros();
                    n[axis] = s;
                    let score = n.dot(&v_local);
                    if score > best.0 {
                        best = (score, n);
                    }
                }
            }
            let n = best.1;
            pads[f] = Pad {
                geom: g,
                local: n.component_mul(&halves[g]),
                normal: n,
            };
        }
        pads
    }

    /// Box poses in the palm frame for joint angles `q` (rad, LEAP order; must be finite).
    pub fn shape(&mut self, q: &[f64; HAND_DOF]) -> HandShape {
        {
            let qp = self.data.qpos_mut();
            for (i, &adr) in self.qpos_adr.iter().enumerate() {
                qp[adr] = if q[i].is_finite() { q[i] } else { 0.0 };
            }
        }
        self.data.kinematics();
        let pp = Vector3::from(self.data.xpos()[self.palm_body]);
        let prt = Matrix3::from_row_slice(&self.data.xmat()[self.palm_body]).transpose();
        let geom_size = self.data.model().geom_size();
        let (xpos, xmat) = (self.data.geom_xpos(), self.data.geom_xmat());
        let boxes = std::array::from_fn(|k| {
            let g = self.geom_ids[k];
            let s = geom_size[g];
            BoxPose {
                center: prt * (Vector3::from(xpos[g]) - pp),
                rot: prt * Matrix3::from_row_slice(&xmat[g]),
                half: Vector3::new(s[0], s[1], s[2]),
            }
        });
        HandShape { boxes }
    }

    /// The four pad points and their outward normals in the palm frame.
    pub fn pad_points(&self, shape: &HandShape) -> [(Vector3<f64>, Vector3<f64>); 4] {
        self.pads.map(|p| {
            let b = &shape.boxes[p.geom];
            (b.local(&p.local), b.rot * p.normal)
        })
    }

    /// Sample points on every box (8 corners + 6 face centres), palm frame.
    pub fn sample_points(&self, shape: &HandShape, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        for b in &shape.boxes {
            out.extend_from_slice(&box_points(b));
        }
    }

    /// Self-penetration depth sum (m): overlapping sphere proxies of boxes on different fingers,
    /// plus distal/middle-link proxies inside the palm box; also returns the deepest overlap (m).
    pub fn self_penetration(&self, shape: &HandShape) -> (f64, f64) {
        let p = self.self_penetration_parts(shape, None);
        (p.sum(), p.max())
    }

    /// [`Self::self_penetration`] split by finger pair and curling geom. With `reuse` =
    /// (a shape, its parts), the parts whose boxes are unchanged in `shape` are copied instead of
    /// recomputed (same values bit for bit). A pair of fingers whose bounding spheres do not
    /// overlap is skipped whole: none of its proxy pairs can overlap.
    pub fn self_penetration_parts(
        &self,
        shape: &HandShape,
        reuse: Option<(&HandShape, &SelfPenetration)>,
    ) -> SelfPenetration {
        // Which fingers (0..4) and which geoms kept their box poses.
        let mut same_geom = [false; 20];
        let mut same_finger = [false; 5];
        if let Some((old, _)) = reuse {
            same_finger = [true; 5];
            for (g, same) in same_geom.iter_mut().enumerate() {
                *same = old.boxes[g] == shape.boxes[g];
                if !*same {
                    same_finger[HAND_GEOMS[g].1] = false;
                }
            }
        }
        let mut out = SelfPenetration::default();
        let mut world = [(Vector3::zeros(), 0.0); MAX_PROXIES];
        // Per finger 0..4: [start, end) into `world`, bounding sphere centre and radius.
        let mut block = [(0usize, 0usize, Vector3::zeros(), 0.0f64); 4];
        let mut n = 0;
        for (f, blk) in block.iter_mut().enumerate() {
            blk.0 = n;
            for (g, sph) in self.spheres.iter().enumerate() {
                if HAND_GEOMS[g].1 != f {
                    continue;
                }
                let b = &shape.boxes[g];
                for (c, r) in sph {
                    world[n] = (b.local(c), *r);
                    n += 1;
                }
            }
            blk.1 = n;
            let pts = &world[blk.0..blk.1];
            let c = pts.iter().map(|p| p.0).sum::<Vector3<f64>>() / pts.len().max(1) as f64;
            blk.2 = c;
            blk.3 = pts
                .iter()
                .map(|p| (p.0 - c).norm() + p.1)
                .fold(0.0, f64::max);
        }
        let mut k = 0;
        for fa in 0..4 {
            for fb in fa + 1..4 {
                let slot = k;
                k += 1;
                if let Some((_, old)) = reuse
                    && same_finger[fa]
                    && same_finger[fb]
                {
                    out.pairs[slot] = old.pairs[slot];
                    continue;
                }
                let (a, b) = (&block[fa], &block[fb]);
                if (a.2 - b.2).norm() >= a.3 + b.3 {
                    continue;
                }
                let (mut sum, mut max) = (0.0, 0.0f64);
                for &(ca, ra) in &world[a.0..a.1] {
                    for &(cb, rb) in &world[b.0..b.1] {
                        let d = ra + rb - (ca - cb).norm();
                        if d > 0.0 {
                            sum += d;
                            max = max.max(d);
                        }
                    }
                }
                out.pairs[slot] = (sum, max);
            }
        }
        let palm = &shape.boxes[0];
        for (slot, &g) in CURLING.iter().enumerate() {
            if let Some((_, old)) = reuse
                && same_geom[0]
                && same_geom[g]
            {
                out.curl[slot] = old.curl[slot];
                continue;
            }
            let b = &shape.boxes[g];
            let (mut sum, mut max) = (0.0, 0.0f64);
            for (c, r) in &self.spheres[g] {
                let d = r - palm.sdf(&b.local(c));
                if d > 0.0 {
                    sum += d;
                    max = max.max(d);
                }
            }
            out.curl[slot] = (sum, max);
        }
        out
    }

    /// Clamp joint angles into their limits (rad).
    pub fn clamp(&self, q: &mut [f64; HAND_DOF]) {
        for (v, l) in q.iter_mut().zip(&self.limits) {
            *v = v.clamp(l[0], l[1]);
        }
    }

    /// Jacobian of the 4 pad points (palm frame) w.r.t. the 16 joints by forward differences
    /// through MuJoCo FK: `out[f][j]` = ∂pad_f/∂q_j (m/rad).
    pub fn pad_jacobian(&mut self, q: &[f64; HAND_DOF], eps: f64) -> [[Vector3<f64>; HAND_DOF]; 4] {
        let base = self.shape(q);
        let p0 = self.pad_points(&base);
        let mut out = [[Vector3::zeros(); HAND_DOF]; 4];
        for j in 0..HAND_DOF {
            let mut qj = *q;
            qj[j] += eps;
            let s = self.shape(&qj);
            let p = self.pad_points(&s);
            for f in 0..4 {
                out[f][j] = (p[f].0 - p0[f].0) / eps;
            }
        }
        out
    }
}

/// The 14 sample points of one box (8 corners, then the 6 face centres −x, +x, −y, +y, −z, +z),
/// in the box's frame.
pub fn box_points(b: &BoxPose) -> [Vector3<f64>; 14] {
    let mut out = [Vector3::zeros(); 14];
    for (c, o) in out.iter_mut().take(8).enumerate() {
        let s = |k: usize| if c & (1 << k) == 0 { -1.0 } else { 1.0 };
        *o = b.local(&Vector3::new(
            s(0) * b.half.x,
            s(1) * b.half.y,
            s(2) * b.half.z,
        ));
    }
    for axis in 0..3 {
        for (i, s) in [-1.0, 1.0].into_iter().enumerate() {
            let mut l = Vector3::zeros();
            l[axis] = s * b.half[axis];
            out[8 + 2 * axis + i] = b.local(&l);
        }
    }
    out
}

/// Spheres of radius = smallest half extent along the longest box axis, covering it.
fn sphere_proxies(half: &Vector3<f64>) -> Vec<(Vector3<f64>, f64)> {
    let (mut long, mut short) = (0usize, 0usize);
    for k in 0..3 {
        if half[k] > half[long] {
            long = k;
        }
        if half[k] < half[short] {
            short = k;
        }
    }
    let r = half[short];
    let span = (half[long] - r).max(0.0);
    let n = (span / r).ceil() as usize + 1;
    (0..n)
        .map(|i| {
            let t = if n == 1 {
                0.0
            } else {
                -span + 2.0 * span * i as f64 / (n - 1) as f64
            };
            let mut c = Vector3::zeros();
            c[long] = t;
            (c, r)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_hand_has_no_self_penetration_and_pads_face_the_grasp_side() {
        let mut h = HandModel::new().unwrap();
        let s = h.shape(&[0.0; HAND_DOF]);
        let (sum, max) = h.self_penetration(&s);
        assert!(sum == 0.0, "open hand self-penetration {sum} m (max {max})");
        // At q = 0 the finger pads face the palm normal (palm −z).
        let pads = h.pad_points(&s);
        for (f, (_, n)) in pads.iter().take(3).enumerate() {
            assert!(
                n.z < -0.9,
                "finger {f} pad normal {n:?} should be ≈ (0,0,−1)"
            );
        }
    }

    #[test]
    fn box_sdf_is_negative_inside_and_metric_outside() {
        let b = BoxPose {
            center: Vector3::zeros(),
            rot: Matrix3::identity(),
            half: Vector3::new(0.01, 0.02, 0.03),
        };
        assert!((b.sdf(&Vector3::zeros()) + 0.01).abs() < 1e-12);
        assert!((b.sdf(&Vector3::new(0.05, 0.0, 0.0)) - 0.04).abs() < 1e-12);
    }
}
