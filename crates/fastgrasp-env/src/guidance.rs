//! The grasp guidance g (paper §IV-D Observation): palm position (3), Euler rotation (3) and
//! hand joints (16), an episode input given by the caller through [`GuidanceProvider`].
//!
//! The paper's guidance comes from the grasp pipeline (CVAE candidates + selection,
//! `fastgrasp_pipeline::GraspPipeline`); other providers are a synthesized dataset
//! (`fastgrasp_eval::dataset_guidance`) and [`HeuristicGuidance`], a forward grasp at the
//! object's centre with an open hand for tests and baselines — each named in logs.

use fastgrasp_core::HAND_DOF;
use fastgrasp_core::{ObjectModel, matrix_from_euler};
use nalgebra::{Matrix3, Vector3};

/// A grasp guidance in the world frame at episode start (m, rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Guidance {
    /// Palm-frame origin position (world, m).
    pub pos: [f64; 3],
    /// Palm orientation, fixed-axis XYZ Euler (world, rad).
    pub rot: [f64; 3],
    /// Hand joint targets (rad), LEAP order.
    pub qpos: [f64; HAND_DOF],
}

/// What a provider sees when it must choose the guidance of an episode.
pub struct GuidanceRequest<'a> {
    pub env_index: usize,
    pub object: &'a ObjectModel,
    /// Object pose at reset: position (world, m) and rotation matrix (object → world).
    pub object_pos: [f64; 3],
    pub object_rot: Matrix3<f64>,
    /// Unit vector (world) from the object towards the robot's driving line.
    pub toward_robot: [f64; 3],
    /// Wrist camera (`wrist_cam`) pose at reset: position (world, m) and its frame as a
    /// row-major rotation matrix (MuJoCo `cam_xmat`; the camera looks along its −z axis).
    /// Partial-cloud pipelines render the object from here.
    pub camera_pos: [f64; 3],
    pub camera_xmat: [f64; 9],
    /// Episode counter of this env (1 for the first episode): with `env_index` it makes a
    /// provider's per-episode randomness deterministic.
    pub episode: u64,
}

/// The one interface through which guidance enters an episode.
pub trait GuidanceProvider: Send + Sync {
    /// Short name for logs and reports (e.g. `"heuristic"`, `"cvae+es"`).
    fn name(&self) -> &str;
    /// The guidance for this episode, world frame.
    fn guidance(&self, req: &GuidanceRequest<'_>) -> Guidance;
    /// The guidance and the point cloud it was computed from (world frame, m; the object as
    /// the provider's perception saw it), where the provider perceives one; `None` for
    /// providers that do not (the heuristic, the dataset's grasps). The env keeps the cloud
    /// for its scripted controllers ([`crate::controller::StateView::guidance_cloud`]).
    fn guidance_with_cloud(&self, req: &GuidanceRequest<'_>) -> (Guidance, Option<PerceivedCloud>) {
        (self.guidance(req), None)
    }
}

/// The point cloud a guidance provider computed g from.
#[derive(Debug, Clone, PartialEq)]
pub struct PerceivedCloud {
    /// The points (world, m).
    pub points: Vec<[f64; 3]>,
    /// Full (the whole surface) or partial (the wrist camera's view from
    /// [`GuidanceRequest::camera_pos`]).
    pub kind: fastgrasp_core::CloudKind,
}

/// The documented stand-in: palm centred on the object, approaching from the robot side
/// (palm normal = −toward_robot), fingers pointing along world +x (the driving direction),
/// hand open (q = 0).
#[derive(Debug, Clone, Default)]
pub struct HeuristicGuidance;

/// Palm-centre offset in the palm frame (m): `palm_center` site of the LEAP MJCF.
pub const PALM_CENTER_IN_PALM: [f64; 3] = [-0.049, -0.0355, -0.035];

impl GuidanceProvider for HeuristicGuidance {
    fn name(&self) -> &str {
        "heuristic"
    }
    fn guidance(&self, req: &GuidanceRequest<'_>) -> Guidance {
        heuristic_at(req.object_pos, req.object.dims_m, req.toward_robot)
    }
}

/// The heuristic rule for an object centred at `centre` (world, m) with axis-aligned extent
/// `dims` (m), seen from `toward_robot` (world unit vector).
pub fn heuristic_at(centre: [f64; 3], dims: [f64; 3], toward_robot: [f64; 3]) -> Guidance {
    let n = Vector3::from(toward_robot).normalize();
    // Palm frame axes in world: x = fingers = +x_world projected ⟂ n; z = −(palm normal) = n.
    let z = n;
    let mut x = Vector3::x() - z * z.dot(&Vector3::x());
    if x.norm() < 1e-6 {
        x = Vector3::z() - z * z.dot(&Vector3::z());
    }
    let x = x.normalize();
    let y = z.cross(&x);
    let r = Matrix3::from_columns(&[x, y, z]);
    let rot = fastgrasp_core::euler_from_matrix(&r);
    // Put the palm centre 2 cm outside the object's surface on the robot side.
    let half_depth = 0.5 * dims[0].min(dims[1]);
    let c = Vector3::from(centre) + n * (half_depth + 0.02);
    let pos = c - matrix_from_euler(rot) * Vector3::from(PALM_CENTER_IN_PALM);
    Guidance {
        pos: [pos.x, pos.y, pos.z],
        rot,
        qpos: [0.0; HAND_DOF],
    }
}

/// Guidance computed from a point cloud alone (the real robot has no object model): the
/// deployment loop calls this once at episode start with the captured cloud.
pub trait CloudGuidance: Send {
    /// Short name for logs and reports.
    fn name(&self) -> &str;
    /// The guidance for an object seen as `cloud_world` (N×3, world frame, m, z up), with
    /// `toward_robot` the unit vector (world) from the object towards the robot's driving line.
    /// Errors name the input: [`fastgrasp_core::Error::Cloud`] for an empty cloud or a
    /// non-finite point, else the implementation's own failure.
    fn guidance_from_cloud(
        &mut self,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
    ) -> fastgrasp_core::Result<Guidance>;
    /// [`Self::guidance_from_cloud`] for an object on a table whose top is at `table_top` (m,
    /// world): what a provider with a reach filter needs to check the robot's reach on a robot
    /// (no object pose there). Default: the table is not used.
    fn guidance_on_table(
        &mut self,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
        table_top: f64,
    ) -> fastgrasp_core::Result<Guidance> {
        let _ = table_top;
        self.guidance_from_cloud(cloud_world, toward_robot)
    }
}

/// Check a cloud before any pipeline uses it: non-empty and finite
/// ([`fastgrasp_core::Error::Cloud`] saying which and where to look).
pub fn check_cloud(cloud: &[[f64; 3]]) -> fastgrasp_core::Result<()> {
    use fastgrasp_core::Error;
    if cloud.is_empty() {
        return Err(Error::Cloud(
            "the object point cloud is empty; check the camera/cropping".into(),
        ));
    }
    if let Some(i) = cloud.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(Error::Cloud(format!(
            "point {i} of the object point cloud is not finite"
        )));
    }
    Ok(())
}

impl CloudGuidance for HeuristicGuidance {
    fn name(&self) -> &str {
        "heuristic"
    }
    /// The same rule as [`GuidanceProvider::guidance`], with the object's centre and depth taken
    /// from the cloud's axis-aligned bounds.
    fn guidance_from_cloud(
        &mut self,
        cloud_world: &[[f64; 3]],
        toward_robot: [f64; 3],
    ) -> fastgrasp_core::Result<Guidance> {
        check_cloud(cloud_world)?;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in cloud_world {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let centre = [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ];
        let dims = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
        Ok(heuristic_at(centre, dims, toward_robot))
    }
}
