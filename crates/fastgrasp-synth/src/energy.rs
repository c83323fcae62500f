//! The grasp energy (DexGraspNet, Wang et al. ICRA 2023, eq. 6 and §IV-A; BODex, Chen et al.
//! 2024, keeps the contact / penetration structure): contact distance, force-closure residual,
//! hand–object penetration, self-penetration and joint limits, each in SI units, weighted by
//! [`EnergyWeights`].

use fastgrasp_grasp::HAND_DOF;
use nalgebra::{Matrix3, Vector3};

use crate::config::EnergyWeights;
use crate::hand::{HandModel, HandShape};
use crate::surface::ObjectSurface;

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

/// Scratch buffers reused between evaluations.
#[derive(Default)]
pub struct Scratch {
    hand_points: Vec<Vector3<f64>>,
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
    let surf = obj.surface;
    let mut e = EnergyTerms::default();
    // Contacts and force closure.
    let mut force = Vector3::zeros();
    let mut torque = Vector3::zeros();
    let rho = surf.radius.max(1e-3);
    let palm = Vector3::from(crate::init::GRASP_CENTER_IN_PALM);
    for p in hand
        .pad_points(shape)
        .map(|(p, _)| p)
        .iter()
        .chain(std::iter::once(&palm))
    {
        let x = r * p + t;
        let hit = surf.nearest(&x);
        e.dist += hit.dist.abs();
        let c = -surf.normals[hit.index];
        force += c;
        torque += (x / rho).cross(&c);
    }
    e.fc = (force.norm_squared() + torque.norm_squared()).sqrt();
    // Object surface samples inside hand boxes (box-local signed distance).
    let rt = r.transpose();
    for b in &shape.boxes {
        let c = r * b.center + t;
        let rad = b.half.norm() + obj.clearance;
        if !surf.in_aabb(&c, rad) {
            continue;
        }
        surf.for_each_near(&c, rad, |i| {
            let p = rt * (surf.points[i] - t);
            let d = b.sdf(&p) - obj.clearance;
            if d < 0.0 {
                e.pen -= d * obj.sample_weight;
            }
        });
    }
    // Hand box points inside the object (only points inside the object's bounding box can be).
    hand.sample_points(shape, &mut scratch.hand_points);
    for h in &scratch.hand_points {
        let x = r * h + t;
        if let Some(z0) = obj.support_z {
            let d = x.z - (z0 + obj.clearance);
            if d < 0.0 {
                e.pen -= d;
            }
        }
        if !surf.in_aabb(&x, obj.clearance) {
            continue;
        }
        let d = surf.nearest(&x).dist - obj.clearance;
        if d < 0.0 {
            e.pen -= d;
        }
    }
    e.spen = hand.self_penetration(shape).0;
    for (v, l) in q.iter().zip(&hand.limits) {
        e.joints += (v - l[1]).max(0.0) + (l[0] - v).max(0.0);
    }
    e
}
