//! The synthesis configuration (`configs/synth.toml` = [`SynthConfig::default`]): initialisation,
//! energy weights, optimiser, validation, diversity and dataset sizes, each with units and the
//! reference it follows (DexGraspNet = Wang et al., ICRA 2023; BODex = Chen et al., ICRA 2025
//! (arXiv 2024); DexGraspBench = Chen et al. 2025).

use fastgrasp_core::HAND_DOF;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::close::CloseParams;
use crate::error::SynthError;
use crate::resolve::ResolveParams;
use crate::validation::ValidationParams;

/// How a proposal starts (DexGraspNet §IV-B "initialization": palm facing the object from
/// outside, jittered distance, orientation and joints).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitParams {
    /// Distance of the palm face (`palm_center` site) from the surface point it faces,
    /// uniform in `[lo, hi]` (m).
    pub distance_m: [f64; 2],
    /// Largest angle between the palm normal and the inward surface normal (rad), uniform cone.
    pub normal_jitter_rad: f64,
    /// Open pre-shape the joints start from (rad, LEAP order), jittered by `joint_jitter_rad`.
    pub preshape: [f64; HAND_DOF],
    /// Uniform joint jitter half-width around `preshape` (rad).
    pub joint_jitter_rad: f64,
    /// Collision-free start (DexGraspNet initialises the hand outside the object's inflated
    /// convex hull): while the initial pose's penetration term is > 0 the palm backs off along
    /// its approach axis in steps of this length (m) ...
    pub clear_step_m: f64,
    /// ... at most this far in total (m; 0 = off). Thin plates and discs otherwise start with
    /// the pre-shaped fingers through the object, where the optimiser cannot pull them out.
    pub clear_max_m: f64,
    /// Approach cone: the faced surface point is drawn among the samples whose outward normal
    /// lies within this angle of `approach_axis` (deg; 180 = any point, the default). With the
    /// axis up (+z of the object's resting frame) and ≈ 70° the proposals are top-down and
    /// pitched grasps, which the robot reaches at any object yaw (docs/synth.md "approach
    /// cone"; docs/robot.md "reach").
    pub approach_cone_deg: f64,
    /// Axis of the approach cone in the object frame (any length; default up, (0, 0, 1)).
    pub approach_axis: [f64; 3],
}

impl Default for InitParams {
    fn default() -> Self {
        InitParams {
            distance_m: [0.005, 0.025],
            normal_jitter_rad: 0.3,
            preshape: [
                0.5, 0.0, 0.4, 0.3, 0.5, 0.0, 0.4, 0.3, 0.5, 0.0, 0.4, 0.3, 1.4, 0.3, 0.4, 0.3,
            ],
            joint_jitter_rad: 0.2,
            clear_step_m: 0.002,
            clear_max_m: 0.0,
            approach_cone_deg: 180.0,
            approach_axis: [0.0, 0.0, 1.0],
        }
    }
}

/// Weights of the energy terms (dimensionless multipliers of terms in SI units).
///
/// `E = w_dist·E_dist + w_fc·E_fc + w_pen·E_pen + w_spen·E_spen + w_joints·E_joints`
/// (DexGraspNet eq. 6; BODex keeps the same contact / penetration structure with a
/// wrench-space objective).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnergyWeights {
    /// Contact distance `Σ|d(x_i)|` of the 4 fingertip pads to the surface (m⁻¹); DexGraspNet `E_dis`.
    pub dist: f64,
    /// Force-closure residual `‖G·c‖` with unit inward normals (dimensionless); DexGraspNet `E_fc`
    /// (relaxed form of Dai et al.), the wrench term BODex replaces by a QP.
    pub fc: f64,
    /// Hand–object penetration: object points inside hand boxes + hand points inside the
    /// object, summed depths (m⁻¹); DexGraspNet `E_pen`.
    pub pen: f64,
    /// Hand self-penetration: overlap of sphere proxies on different fingers and of distal
    /// links with the palm (m⁻¹); DexGraspNet `E_spen`.
    pub spen: f64,
    /// Joint-limit violation `Σ relu(q − q_hi) + relu(q_lo − q)` (rad⁻¹); DexGraspNet `E_joints`.
    pub joints: f64,
}

impl Default for EnergyWeights {
    fn default() -> Self {
        EnergyWeights {
            dist: 100.0,
            fc: 1.0,
            pen: 300.0,
            spen: 300.0,
            joints: 10.0,
        }
    }
}

/// Surface model of the object for the energy (sampled from its mesh).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfaceParams {
    /// Area-weighted surface samples with face normals for signed distance (count).
    pub samples: usize,
    /// Bucket size of the nearest-sample grid (m).
    pub cell_m: f64,
    /// Clearance the penetration term keeps: hand and object closer than this count as
    /// penetrating (m), so optimised grasps stay clear of MuJoCo's contact depth bound.
    pub clearance_m: f64,
    /// The object rests on a table (the env's setting): hand box points below the support
    /// plane z = −rest_z of the object frame count as penetration in `pen`, and a grasp with a
    /// hand box point deeper than `validation.max_penetration_m` below it fails as
    /// `penetration` (default false: the hand-only grasps of DexGraspNet/BODex; docs/synth.md
    /// "support plane").
    pub support_plane: bool,
    /// With `support_plane`: hand postures of the closing path also checked against the table
    /// (count; 0 = off, the default). The palm stays at g and the joints take
    /// `closing_path_checks` fractions evenly spaced from `closing_path_start` × g's joints up
    /// to g's (g itself is checked anyway); a hand box point deeper below the plane than
    /// `validation.max_penetration_m` at any of them fails the grasp as `penetration`
    /// ([`crate::energy::closing_path_depth`]). A grasp that clears the table at g can reach it
    /// while the fingers curl in (docs/decisions.md "follower closing collisions"). Left out of
    /// the run's recorded config when at its default, so runs started before it existed resume.
    #[serde(skip_serializing_if = "is_zero_u32")]
    pub closing_path_checks: u32,
    /// Where the checked closing path starts, as a fraction of g's joints (0 = the open hand;
    /// default 0.5, the reach follower's `preshape_fraction`).
    #[serde(skip_serializing_if = "is_default_path_start")]
    pub closing_path_start: f64,
}

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

fn is_default_path_start(v: &f64) -> bool {
    *v == 0.5
}

impl Default for SurfaceParams {
    fn default() -> Self {
        SurfaceParams {
            samples: 4096,
            cell_m: 0.01,
            clearance_m: 0.001,
            support_plane: false,
            closing_path_checks: 0,
            closing_path_start: 0.5,
        }
    }
}

/// The optimiser: RMSProp-normalised gradient descent on (position, rotation, joints) with a
/// geometric step decay, the gradient by forward finite differences (joints through MuJoCo FK),
/// the best iterate kept (DexGraspNet uses the same RMSProp step normalisation inside its
/// annealed MALA; we keep only the descent part).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimizerParams {
    /// Iterations per proposal.
    pub iterations: usize,
    /// Initial step of the palm position (m).
    pub step_pos_m: f64,
    /// Initial step of the palm rotation (rad, axis-angle in the object frame).
    pub step_rot_rad: f64,
    /// Initial step of each joint (rad).
    pub step_joint_rad: f64,
    /// Step multiplier per iteration (steps decay to `decay^iterations` of the initial).
    pub decay: f64,
    /// RMSProp smoothing of the squared gradient.
    pub rmsprop_beta: f64,
    /// Finite-difference step for position (m), rotation (rad) and joints (rad).
    pub fd_eps: f64,
    /// Reject a step that raises the energy (keep the old state, halve the step multiplier;
    /// an accepted step grows it back ×1.25 up to 1): the zero-temperature limit of the
    /// Metropolis acceptance in DexGraspNet's annealed MALA. Without it a full-size
    /// RMSProp step can jump a finger link into a thin object, where the penetration
    /// gradient cannot pull it back out.
    pub reject_uphill: bool,
    /// Finite-difference probes reuse the current state's evaluation (`energy::evaluate_near`:
    /// unchanged boxes keep their penetration terms, moved ones scan only the surface samples
    /// recorded near them). Same energies bit for bit, ~N× fewer operations; `false` evaluates
    /// every probe in full (the reference the test and the benchmark compare against).
    pub fd_reuse: bool,
}

impl Default for OptimizerParams {
    fn default() -> Self {
        OptimizerParams {
            iterations: 300,
            step_pos_m: 0.002,
            step_rot_rad: 0.02,
            step_joint_rad: 0.04,
            decay: 0.993,
            rmsprop_beta: 0.9,
            fd_eps: 1e-5,
            reject_uphill: false,
            fd_reuse: true,
        }
    }
}

/// Near-duplicate test of the diversity filter: two grasps are duplicates when their palm
/// positions, rotations and joints are all within these thresholds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DiversityParams {
    /// Palm-origin distance (m).
    pub pos_m: f64,
    /// Relative rotation angle (rad).
    pub rot_rad: f64,
    /// Euclidean joint distance over the 16 joints (rad).
    pub joints_rad: f64,
}

impl Default for DiversityParams {
    fn default() -> Self {
        DiversityParams {
            pos_m: 0.01,
            rot_rad: 0.26,
            joints_rad: 0.3,
        }
    }
}

/// Dataset sizes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DatasetParams {
    /// Kept (valid, diverse) grasps wanted per object (paper §V-A: 100).
    pub grasps_per_object: usize,
    /// Proposals per round; rounds repeat until `grasps_per_object` are kept or
    /// `max_rounds` are done.
    pub proposals_per_round: usize,
    /// Most rounds per object.
    pub max_rounds: usize,
    /// Points of the full surface cloud stored per shard (farthest-point sampled).
    pub cloud_points: usize,
}

impl Default for DatasetParams {
    fn default() -> Self {
        DatasetParams {
            grasps_per_object: 100,
            proposals_per_round: 100,
            max_rounds: 3,
            cloud_points: 2048,
        }
    }
}

/// Everything `fastgrasp synth` needs; `configs/synth.toml` holds exactly these defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct SynthConfig {
    /// Seed of every random draw (`fastgrasp_core::seeded_rng(seed, Misc, ·)`).
    pub seed: u64,
    pub init: InitParams,
    pub energy: EnergyWeights,
    pub surface: SurfaceParams,
    pub optimizer: OptimizerParams,
    pub close: CloseParams,
    pub resolve: ResolveParams,
    pub validation: ValidationParams,
    pub diversity: DiversityParams,
    pub dataset: DatasetParams,
}

fn check(ok: bool, key: &str, msg: &str) -> Result<(), SynthError> {
    if ok {
        Ok(())
    } else {
        Err(SynthError::config(key, msg))
    }
}

fn pos(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

impl SynthConfig {
    /// Read a TOML file (missing keys take their defaults, unknown keys are errors) and check it.
    pub fn from_toml_file(path: &Path) -> Result<Self, SynthError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SynthError::io(path, format!("cannot read the synth config: {e}")))?;
        let cfg: SynthConfig = toml::from_str(&text).map_err(|e| {
            SynthError::io(
                path,
                format!("not a valid synth config ({e}); compare with configs/synth.toml"),
            )
        })?;
        cfg.validate()
            .map_err(|e| SynthError::io(path, format!("{e}; fix the value in this file")))?;
        Ok(cfg)
    }

    /// Reject values that would make the optimiser or MuJoCo misbehave.
    pub fn validate(&self) -> Result<(), SynthError> {
        let i = &self.init;
        check(
            i.distance_m.iter().all(|d| d.is_finite() && *d >= 0.0)
                && i.distance_m[0] <= i.distance_m[1],
            "init.distance_m",
            "must be finite, >= 0 and [lo, hi] with lo <= hi (m)",
        )?;
        check(
            i.normal_jitter_rad.is_finite() && (0.0..=1.6).contains(&i.normal_jitter_rad),
            "init.normal_jitter_rad",
            "must be in [0, 1.6] rad",
        )?;
        check(
            i.preshape.iter().all(|q| q.is_finite()),
            "init.preshape",
            "every joint must be a finite angle (rad)",
        )?;
        check(
            i.joint_jitter_rad.is_finite() && i.joint_jitter_rad >= 0.0,
            "init.joint_jitter_rad",
            "must be finite and >= 0 (rad)",
        )?;
        check(
            i.approach_cone_deg.is_finite() && (0.0..=180.0).contains(&i.approach_cone_deg),
            "init.approach_cone_deg",
            "must be in [0, 180] (deg)",
        )?;
        check(
            i.approach_axis.iter().all(|v| v.is_finite())
                && i.approach_axis.iter().map(|v| v * v).sum::<f64>() > 1e-12,
            "init.approach_axis",
            "must be a finite, non-zero direction",
        )?;
        for (k, v) in [
            ("init.clear_step_m", i.clear_step_m),
            ("init.clear_max_m", i.clear_max_m),
        ] {
            check(
                v.is_finite() && (0.0..=0.2).contains(&v),
                k,
                "must be in [0, 0.2] m",
            )?;
        }
        let e = &self.energy;
        for (k, v) in [
            ("energy.dist", e.dist),
            ("energy.fc", e.fc),
            ("energy.pen", e.pen),
            ("energy.spen", e.spen),
            ("energy.joints", e.joints),
        ] {
            check(
                v.is_finite() && v >= 0.0,
                k,
                "weights must be finite and >= 0",
            )?;
        }
        let s = &self.surface;
        check(
            (64..=200_000).contains(&s.samples),
            "surface.samples",
            "must be in 64..=200000",
        )?;
        check(
            pos(s.cell_m) && s.cell_m >= 0.002,
            "surface.cell_m",
            "must be >= 0.002 m",
        )?;
        check(
            s.clearance_m.is_finite() && (0.0..=0.01).contains(&s.clearance_m),
            "surface.clearance_m",
            "must be in [0, 0.01] m",
        )?;
        check(
            s.closing_path_checks <= 64,
            "surface.closing_path_checks",
            "must be in 0..=64",
        )?;
        check(
            s.closing_path_start.is_finite() && (0.0..=1.0).contains(&s.closing_path_start),
            "surface.closing_path_start",
            "must be in [0, 1]",
        )?;
        let o = &self.optimizer;
        check(
            o.iterations <= 100_000,
            "optimizer.iterations",
            "must be <= 100000",
        )?;
        for (k, v) in [
            ("optimizer.step_pos_m", o.step_pos_m),
            ("optimizer.step_rot_rad", o.step_rot_rad),
            ("optimizer.step_joint_rad", o.step_joint_rad),
            ("optimizer.fd_eps", o.fd_eps),
        ] {
            check(pos(v), k, "must be finite and > 0")?;
        }
        check(
            pos(o.decay) && o.decay <= 1.0,
            "optimizer.decay",
            "must be in (0, 1]",
        )?;
        check(
            o.rmsprop_beta.is_finite() && (0.0..1.0).contains(&o.rmsprop_beta),
            "optimizer.rmsprop_beta",
            "must be in [0, 1)",
        )?;
        let c = &self.close;
        for (k, v) in [
            ("close.step_m", c.step_m),
            ("close.reach_m", c.reach_m),
            ("close.damping_m", c.damping_m),
        ] {
            check(
                v.is_finite() && (0.0..=0.05).contains(&v),
                k,
                "must be in [0, 0.05] m",
            )?;
        }
        check(
            c.max_passes <= 10_000,
            "close.max_passes",
            "must be <= 10000",
        )?;
        let rs = &self.resolve;
        for (k, v) in [
            ("resolve.target_m", rs.target_m),
            ("resolve.overshoot_m", rs.overshoot_m),
            ("resolve.damping_m", rs.damping_m),
            ("resolve.backoff_step_m", rs.backoff_step_m),
        ] {
            check(
                v.is_finite() && (0.0..=0.05).contains(&v),
                k,
                "must be in [0, 0.05] m",
            )?;
        }
        check(
            rs.max_iters <= 10_000 && rs.backoff_steps <= 10_000,
            "resolve.max_iters",
            "max_iters and backoff_steps must be <= 10000",
        )?;
        self.validation.validate()?;
        let d = &self.diversity;
        for (k, v) in [
            ("diversity.pos_m", d.pos_m),
            ("diversity.rot_rad", d.rot_rad),
            ("diversity.joints_rad", d.joints_rad),
        ] {
            check(v.is_finite() && v >= 0.0, k, "must be finite and >= 0")?;
        }
        let ds = &self.dataset;
        check(
            (1..=100_000).contains(&ds.grasps_per_object),
            "dataset.grasps_per_object",
            "must be in 1..=100000",
        )?;
        check(
            (1..=100_000).contains(&ds.proposals_per_round),
            "dataset.proposals_per_round",
            "must be in 1..=100000",
        )?;
        check(
            (1..=1000).contains(&ds.max_rounds),
            "dataset.max_rounds",
            "must be in 1..=1000",
        )?;
        check(
            (16..=100_000).contains(&ds.cloud_points),
            "dataset.cloud_points",
            "must be in 16..=100000",
        )?;
        Ok(())
    }
}
