//! The grasp energy (DexGraspNet, Wang et al. ICRA 2023, eq. 6 and §IV-A; BODex, Chen et al.
//! 2024, keeps the contact / penetration structure): contact distance, force-closure residual,
//! hand–object penetration, self-penetration and joint limits, each in SI units, weighted by
//! [`EnergyWeights`].

use fastgrasp_grasp::HAND_DOF;
use nalgebra::{Matrix3, Vector3};

use crate::config::EnergyWeights;
use crate::hand::{BoxPose, HandModel, HandShape, SelfPenetration, box_points};
use crate::surface::{ObjectSurface, SurfaceHit};

/// Energy term names in column order of the dataset's `energy` array.
pub const ENERGY_TERMS: [&str; 5] = ["dist", "fc", "pen", "spen", "joints"];

/// The five unweighted terms.
///
/// - `dist` (m): Σ over the 4 fingertip pads and the palm contact point (the paper's "full
///   hand–object contact", §V-A) of |d(x_i)|;
/// - `fc` (dimensionless): ‖G·c‖ with c_i the unit inward surface normals at those 5 contacts
///   and G = [I; [x_i/ρ]×] (ρ = half the object's largest extent);
/// - `pen`: Σ depth of object surface samples inside hand boxes (m·cm², per cm² of surface)
///   plus Σ depth of hand box corners and face centres inside the object (m), and below the
///   support plane when the object rests on a table (`EnergyObject::support_z`);
/// - `spen` (m): Σ sphere-proxy overlaps across fingers and of curling links with the palm;
/// - `joints` (rad): Σ limit violations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnergyTerms {
    pub dist: f64,
    pub fc: f64,
    pub pen: f64,
    pub spen: f64,
    pub joints: f64,
}

impl EnergyTerms {
    /// The weighted sum.
    pub fn total(&self, w: &EnergyWeights) -> f64 {
        w.dist * self.dist
            + w.fc * self.fc
            + w.pen * self.pen
            + w.spen * self.spen
            + w.joints * self.joints
    }

    /// Terms in [`ENERGY_TERMS`] order.
    pub fn to_array(&self) -> [f64; 5] {
        [self.dist, self.fc, self.pen, self.spen, self.joints]
    }
}

/// What the energy needs about the object: its surface and the points tested against the hand.
pub struct EnergyObject<'a> {
    /// Signed-distance surface (object frame).
    pub surface: &'a ObjectSurface,
    /// Weight of one surface sample inside a hand box, so that the term does not scale with
    /// the sample count: `1 / (samples per cm²)`, i.e. depths summed per cm² of surface.
    pub sample_weight: f64,
    /// Clearance counted as penetration (m).
    pub clearance: f64,
    /// Object-frame height of the support plane (the table top, m; `-rest_z`) when the object
    /// rests on a table (`[surface] support_plane`): hand points below it add to `pen`.
    pub support_z: Option<f64>,
}

impl<'a> EnergyObject<'a> {
    /// The energy's view of `surface`: one sample weighs its share of the area (cm²),
    /// `clearance` (m) counts as penetration, `support_z` = the support plane's object-frame
    /// height (m) when the object rests on a table.
    pub fn new(surface: &'a ObjectSurface, clearance: f64, support_z: Option<f64>) -> Self {
        EnergyObject {
            surface,
            sample_weight: surface.sample_area_cm2(),
            clearance,
            support_z,
        }
    }
}

/// Deepest hand box point (corners and face centres) below the support plane `z0` (object
/// frame, m; 0 when none is below) for the hand `shape` at palm pose (`r`, `t`).
pub fn support_depth(
    hand: &HandModel,
    shape: &HandShape,
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    z0: f64,
) -> f64 {
    let mut pts = Vec::new();
    hand.sample_points(shape, &mut pts);
    pts.iter().map(|h| z0 - (r * h + t).z).fold(0.0, f64::max)
}

/// Deepest hand box point below the support plane `z0` (m, ≥ 0) over the closing path of a
/// grasp: the palm at (`r`, `t`) and the joints at `checks` fractions `start + (1 − start)·k /
/// checks` (k = 0 … checks − 1) of `q` (rad; LEAP order), i.e. from `start` × `q` up to but not
/// including `q` itself. 0 when `checks` is 0. The fingers sweep lower half-curled than curled:
/// a power grasp whose hand clears the table at g can put the fingertips into it on the way.
pub fn closing_path_depth(
    hand: &mut HandModel,
    q: &[f64; fastgrasp_grasp::HAND_DOF],
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    z0: f64,
    start: f64,
    checks: u32,
) -> f64 {
    (0..checks)
        .map(|k| {
            let f = start + (1.0 - start) * k as f64 / checks as f64;
            let qf: [f64; fastgrasp_grasp::HAND_DOF] = std::array::from_fn(|i| f * q[i]);
            let shape = hand.shape(&qf);
            support_depth(hand, &shape, r, t, z0)
        })
        .fold(0.0, f64::max)
}

/// Scratch buffers reused between evaluations.
#[derive(Default)]
pub struct Scratch {
    hand_points: Vec<Vector3<f64>>,
}

/// Hand box points per box in [`HandModel::sample_points`] (8 corners + 6 face centres).
const POINTS_PER_BOX: usize = 14;

/// Extra distance (m) beyond the clearance within which a surface sample is recorded as a
/// candidate of a box in [`EvalCache`]: a box that moved less than this since the recorded
/// evaluation can only be entered by its candidates. 0.5 mm ≫ the optimiser's finite-difference
/// displacements (ε = 1e-5 m or rad ⇒ ≤ 10 µm at 1 m lever arm).
pub const CANDIDATE_MARGIN_M: f64 = 5e-4;

/// How far (m) [`ObjectSurface::nearest_with_gap`] looks for the second-nearest sample when
/// recording: a recorded point moved by δ keeps its nearest sample when 2δ < its gap.
const GAP_CAP_M: f64 = 1e-3;

/// A recorded nearest-sample query: the point (object frame, m), its nearest sample and the
/// gap to the second nearest (m; 0 = not recorded).
#[derive(Debug, Clone, Copy, Default)]
struct PointMemo {
    x: Vector3<f64>,
    index: usize,
    gap: f64,
}

/// What the nearest-sample queries of one evaluation do with their memos.
enum Memo<'a> {
    /// Plain queries.
    Off,
    /// Query with the gap and record into the slice.
    Record(&'a mut [PointMemo]),
    /// Reuse a recorded sample when the point moved less than half its gap.
    Reuse(&'a [PointMemo]),
}

impl Memo<'_> {
    /// Nearest sample to `x` for query slot `k` (the same hit as [`ObjectSurface::nearest`]).
    #[inline]
    fn nearest(&mut self, surf: &ObjectSurface, x: &Vector3<f64>, k: usize) -> SurfaceHit {
        match self {
            Memo::Off => surf.nearest(x),
            Memo::Record(m) => {
                let (h, gap) = surf.nearest_with_gap(x, GAP_CAP_M);
                m[k] = PointMemo {
                    x: *x,
                    index: h.index,
                    gap,
                };
                h
            }
            Memo::Reuse(m) => {
                let p = m[k];
                if p.gap > 0.0 && 2.0 * (x - p.x).norm() + 1e-9 < p.gap {
                    surf.hit_at(x, p.index)
                } else {
                    surf.nearest(x)
                }
            }
        }
    }

    /// Mark slot `k` as not recorded (a point that made no query).
    #[inline]
    fn skip(&mut self, k: usize) {
        if let Memo::Record(m) = self {
            m[k].gap = 0.0;
        }
    }
}

/// What one full evaluation leaves for the finite-difference evaluations around it
/// ([`evaluate_near`]): the pose, each box's object-frame pose and penetration terms, and the
/// surface samples within `clearance + CANDIDATE_MARGIN_M` of each box (in scan order).
#[derive(Default, Clone)]
pub struct EvalCache {
    valid: bool,
    r: Matrix3<f64>,
    t: Vector3<f64>,
    /// The recorded shape (palm-frame box poses).
    shape: HandShape,
    /// Object-frame corners of each box grown by `clearance + CANDIDATE_MARGIN_M`.
    corners: Vec<[Vector3<f64>; 8]>,
    /// Per box: Σ over surface samples inside it of depth × sample weight.
    samples_pen: Vec<f64>,
    /// Per box: Σ over its 14 points of the depth inside the object and below the support.
    points_pen: Vec<f64>,
    /// Per box: surface samples that can enter it after a move of < `CANDIDATE_MARGIN_M`.
    candidates: Vec<Vec<u32>>,
    /// The recorded shape's self-penetration parts (palm frame: independent of the pose).
    spen: SelfPenetration,
    /// Nearest-sample memos of the 5 contact points (4 pads, palm).
    contact_memo: [PointMemo; 5],
    /// Nearest-sample memos of the box points (box `b`'s point `k` at `b·14 + k`).
    point_memo: Vec<PointMemo>,
}

/// A box in the object frame: `local = rot_t · (x − center)`, half extents `half`.
struct ObjectBox {
    rot_t: Matrix3<f64>,
    center: Vector3<f64>,
    half: Vector3<f64>,
}

impl ObjectBox {
    fn of(b: &BoxPose, r: &Matrix3<f64>, t: &Vector3<f64>) -> Self {
        ObjectBox {
            rot_t: (r * b.rot).transpose(),
            center: r * b.center + t,
            half: b.half,
        }
    }

    /// Object-frame corners of the box grown by `grow` (m) on every side.
    fn corners(&self, grow: f64) -> [Vector3<f64>; 8] {
        let rot = self.rot_t.transpose();
        std::array::from_fn(|c| {
            let s = |k: usize| if c & (1 << k) == 0 { -1.0 } else { 1.0 };
            let h = self.half.add_scalar(grow);
            self.center + rot * Vector3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z)
        })
    }

    /// Half extents (m) of the object-frame AABB of the box grown by `grow`.
    fn aabb_half(&self, grow: f64) -> Vector3<f64> {
        let h = self.half.add_scalar(grow);
        // rot_t's rows are the box axes in the object frame.
        Vector3::from_fn(|k, _| (0..3).map(|j| self.rot_t[(j, k)].abs() * h[j]).sum())
    }

    /// `(max_k |l_k| − half_k, penetration)` of object-frame point `x`: the largest per-axis
    /// excess (≥ it the point is outside the box grown by it) and `clearance − sdf` (> 0 inside
    /// the box grown by `clearance`).
    #[inline]
    fn excess_and_depth(&self, x: &Vector3<f64>, clearance: f64) -> (f64, f64) {
        let l = self.rot_t * (x - self.center);
        let q = l.abs() - self.half;
        let m = q.x.max(q.y).max(q.z);
        if m >= clearance {
            return (m, 0.0);
        }
        let outside = Vector3::new(q.x.max(0.0), q.y.max(0.0), q.z.max(0.0)).norm();
        (m, clearance - (outside + m.min(0.0)))
    }
}

/// Penetration of the surface samples `indices` into box `ob` (Σ depth × weight), recording in
/// `record` the ones within `clearance + CANDIDATE_MARGIN_M`.
#[inline]
fn samples_in_box(
    ob: &ObjectBox,
    obj: &EnergyObject,
    i: u32,
    sum: &mut f64,
    record: &mut Option<&mut Vec<u32>>,
) {
    let (m, depth) = ob.excess_and_depth(&obj.surface.points[i as usize], obj.clearance);
    if m < obj.clearance + CANDIDATE_MARGIN_M
        && let Some(rec) = record.as_mut()
    {
        rec.push(i);
    }
    if depth > 0.0 {
        *sum += depth * obj.sample_weight;
    }
}

/// Σ over the box's points (palm frame `pts`, at pose `r`, `t`) of the depth below the support
/// plane and inside the object (both with the clearance).
fn points_in_object(
    pts: &[Vector3<f64>],
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    obj: &EnergyObject,
    mut memo: Memo,
) -> f64 {
    let surf = obj.surface;
    let mut pen = 0.0;
    for (k, h) in pts.iter().enumerate() {
        let x = r * h + t;
        if let Some(z0) = obj.support_z {
            let d = x.z - (z0 + obj.clearance);
            if d < 0.0 {
                pen -= d;
            }
        }
        if !surf.in_aabb(&x, obj.clearance) {
            memo.skip(k);
            continue;
        }
        let d = memo.nearest(surf, &x, k).dist - obj.clearance;
        if d < 0.0 {
            pen -= d;
        }
    }
    pen
}

/// The terms that do not decompose per box: contact distance and force closure over the 4 pads
/// and the palm contact, self-penetration, joint limits.
/// `spen` is left 0: the callers set it from [`HandModel::self_penetration_parts`].
fn global_terms(
    hand: &HandModel,
    shape: &HandShape,
    q: &[f64; HAND_DOF],
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    obj: &EnergyObject,
    mut memo: Memo,
) -> EnergyTerms {
    let surf = obj.surface;
    let mut e = EnergyTerms::default();
    let mut force = Vector3::zeros();
    let mut torque = Vector3::zeros();
    let rho = surf.radius.max(1e-3);
    let palm = Vector3::from(crate::init::GRASP_CENTER_IN_PALM);
    for (k, p) in hand
        .pad_points(shape)
        .map(|(p, _)| p)
        .iter()
        .chain(std::iter::once(&palm))
        .enumerate()
    {
        let x = r * p + t;
        let hit = memo.nearest(surf, &x, k);
        e.dist += hit.dist.abs();
        let c = -surf.normals[hit.index];
        force += c;
        torque += (x / rho).cross(&c);
    }
    e.fc = (force.norm_squared() + torque.norm_squared()).sqrt();
    for (v, l) in q.iter().zip(&hand.limits) {
        e.joints += (v - l[1]).max(0.0) + (l[0] - v).max(0.0);
    }
    e
}

/// Evaluate every term for the hand with box shape `shape` (joints `q`) at palm pose (`r`, `t`)
/// in the object frame.
pub fn evaluate(
    hand: &HandModel,
    shape: &HandShape,
    q: &[f64; HAND_DOF],
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    obj: &EnergyObject,
    scratch: &mut Scratch,
) -> EnergyTerms {
    evaluate_impl(hand, shape, q, r, t, obj, scratch, None)
}

/// [`evaluate`], also recording in `cache` what [`evaluate_near`] reuses around this state.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_recording(
    hand: &HandModel,
    shape: &HandShape,
    q: &[f64; HAND_DOF],
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    obj: &EnergyObject,
    scratch: &mut Scratch,
    cache: &mut EvalCache,
) -> EnergyTerms {
    evaluate_impl(hand, shape, q, r, t, obj, scratch, Some(cache))
}

#[allow(clippy::too_many_arguments)]
fn evaluate_impl(
    hand: &HandModel,
    shape: &HandShape,
    q: &[f64; HAND_DOF],
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    obj: &EnergyObject,
    scratch: &mut Scratch,
    mut cache: Option<&mut EvalCache>,
) -> EnergyTerms {
    let surf = obj.surface;
    let n = shape.boxes.len();
    let mut e = match cache.as_mut() {
        Some(c) => global_terms(hand, shape, q, r, t, obj, Memo::Record(&mut c.contact_memo)),
        None => global_terms(hand, shape, q, r, t, obj, Memo::Off),
    };
    let spen = hand.self_penetration_parts(shape, None);
    e.spen = spen.sum();
    hand.sample_points(shape, &mut scratch.hand_points);
    if let Some(c) = cache.as_mut() {
        c.spen = spen;
        c.point_memo
            .resize(n * POINTS_PER_BOX, PointMemo::default());
        c.valid = true;
        c.r = *r;
        c.t = *t;
        c.shape.boxes = shape.boxes;
        c.corners.resize(n, [Vector3::zeros(); 8]);
        c.samples_pen.resize(n, 0.0);
        c.points_pen.resize(n, 0.0);
        c.candidates.resize(n, Vec::new());
    }
    let grow = obj.clearance + CANDIDATE_MARGIN_M;
    let (mut samples_pen, mut points_pen) = (0.0, 0.0);
    for (bi, b) in shape.boxes.iter().enumerate() {
        let ob = ObjectBox::of(b, r, t);
        // Object surface samples inside the box (only the grid cells its AABB overlaps).
        let mut sum = 0.0;
        let ext = ob.aabb_half(grow);
        let mut record = cache.as_mut().map(|c| {
            c.candidates[bi].clear();
            &mut c.candidates[bi]
        });
        if surf.in_aabb(&ob.center, ext.max()) {
            surf.for_each_in_box(&ob.center, &ext, |i| {
                samples_in_box(&ob, obj, i, &mut sum, &mut record)
            });
        }
        // The box's points inside the object or below the support plane.
        let range = bi * POINTS_PER_BOX..(bi + 1) * POINTS_PER_BOX;
        let pts = &scratch.hand_points[range.clone()];
        let pp = match cache.as_mut() {
            Some(c) => points_in_object(pts, r, t, obj, Memo::Record(&mut c.point_memo[range])),
            None => points_in_object(pts, r, t, obj, Memo::Off),
        };
        if let Some(c) = cache.as_mut() {
            c.corners[bi] = ob.corners(grow);
            c.samples_pen[bi] = sum;
            c.points_pen[bi] = pp;
        }
        samples_pen += sum;
        points_pen += pp;
    }
    e.pen = samples_pen + points_pen;
    e
}

/// [`evaluate`] for a state near the one recorded in `cache` (a finite-difference probe):
/// boxes whose palm-frame pose is unchanged at an unchanged palm pose reuse their recorded
/// penetration terms, boxes that moved less than [`CANDIDATE_MARGIN_M`] (checked at the grown
/// box's corners) scan only their recorded candidates, others are scanned in full. The result
/// equals [`evaluate`]'s bit for bit (same per-box sums in the same order; test
/// `near_evaluation_equals_full`).
#[allow(clippy::too_many_arguments)]
pub fn evaluate_near(
    hand: &HandModel,
    shape: &HandShape,
    q: &[f64; HAND_DOF],
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    obj: &EnergyObject,
    scratch: &mut Scratch,
    cache: &EvalCache,
) -> EnergyTerms {
    if !cache.valid {
        return evaluate(hand, shape, q, r, t, obj, scratch);
    }
    let surf = obj.surface;
    let mut e = global_terms(hand, shape, q, r, t, obj, Memo::Reuse(&cache.contact_memo));
    let spen = hand.self_penetration_parts(shape, Some((&cache.shape, &cache.spen)));
    e.spen = spen.sum();
    let same_pose = cache.r == *r && cache.t == *t;
    let grow = obj.clearance + CANDIDATE_MARGIN_M;
    let (mut samples_pen, mut points_pen) = (0.0, 0.0);
    for (bi, b) in shape.boxes.iter().enumerate() {
        if same_pose && cache.shape.boxes[bi] == *b {
            samples_pen += cache.samples_pen[bi];
            points_pen += cache.points_pen[bi];
            continue;
        }
        let ob = ObjectBox::of(b, r, t);
        let moved = ob
            .corners(grow)
            .iter()
            .zip(&cache.corners[bi])
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        let mut sum = 0.0;
        let mut none = None;
        if moved < CANDIDATE_MARGIN_M {
            for &i in &cache.candidates[bi] {
                samples_in_box(&ob, obj, i, &mut sum, &mut none);
            }
        } else {
            let ext = ob.aabb_half(grow);
            if surf.in_aabb(&ob.center, ext.max()) {
                surf.for_each_in_box(&ob.center, &ext, |i| {
                    samples_in_box(&ob, obj, i, &mut sum, &mut none)
                });
            }
        }
        let range = bi * POINTS_PER_BOX..(bi + 1) * POINTS_PER_BOX;
        let pts = box_points(b);
        samples_pen += sum;
        points_pen += points_in_object(&pts, r, t, obj, Memo::Reuse(&cache.point_memo[range]));
    }
    e.pen = samples_pen + points_pen;
    e
}
