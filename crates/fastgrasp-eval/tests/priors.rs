//! The reach follower as an env action prior (`observation.demonstrator = "reach-follower"`):
//! a controller that executes the observation's demonstrator block unchanged — what a
//! `residual_actions = "demonstrator"` policy does before training — grasps and holds (2 s,
//! the evaluation's success criterion) where the follower itself does, at the paper's
//! setting (1.3 m/s) from reachable dataset guidance, fingertips allowed on the table; and
//! under `[env.actions] mode = "demonstrator_modifiers"` zero corrections do the same while a
//! palm offset moves the palm.

mod common;

use std::sync::Arc;

use fastgrasp_env::{ACT_DIM, EnvConfig, ModelBank};
use fastgrasp_eval::CloudKind;
use fastgrasp_eval::controller::{Controller, ControllerFactory};
use fastgrasp_eval::dataset_guidance::ReachableDatasetGuidance;
use fastgrasp_eval::trial::TrialRunner;
use fastgrasp_eval::{ControlError, StateView};

/// Executes the demonstrator's block of the observation.
struct PassThrough(usize);

impl Controller for PassThrough {
    fn name(&self) -> &str {
        "demonstrator-block"
    }
    fn act(
        &mut self,
        obs: &[f32],
        _state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        Ok(std::array::from_fn(|i| obs[self.0 + i]))
    }
}

struct PassThroughFactory(usize);

impl ControllerFactory for PassThroughFactory {
    fn name(&self) -> String {
        "demonstrator-block".into()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(PassThrough(self.0))
    }
}

/// The env (fingertips allowed on the table, the follower as the demonstrator; its actions
/// as modifiers when `modifiers`) and reachable dataset guidance on the test objects.
struct Setup {
    cfg: Arc<EnvConfig>,
    bank: Arc<ModelBank>,
    guidance: Arc<ReachableDatasetGuidance>,
}

impl Setup {
    fn new(modifiers: bool) -> Self {
        fastgrasp_eval::priors::register();
        let objects = fastgrasp_eval::objects::load_objects("test", 0).unwrap();
        let mut cfg = EnvConfig::default();
        cfg.episode.finger_table_allowed = true;
        cfg.observation.demonstrator = Some("reach-follower".into());
        if modifiers {
            cfg.actions.mode = fastgrasp_env::ActionMode::DemonstratorModifiers;
        }
        cfg.validate().unwrap();
        assert_eq!(cfg.robot.max_forward_speed, 1.3, "the paper's speed (m/s)");
        let (bank, guidance) = common::follower_guidance(&objects, &cfg);
        Setup {
            cfg: Arc::new(cfg),
            bank,
            guidance,
        }
    }

    /// Run `trials` (seed 0, 5 per object) with `factory`'s controllers; prints each end and
    /// returns how many held the object 2 s.
    fn held(&self, factory: &dyn ControllerFactory, label: &str, trials: &[u64]) -> usize {
        let runner = TrialRunner {
            env_config: self.cfg.clone(),
            bank: self.bank.clone(),
            guidance: self.guidance.clone(),
            factory,
            point_cloud: CloudKind::Full,
            seed: 0,
            trials_per_object: 5,
        };
        let recs = runner.run_listed(trials, label).unwrap();
        recs.iter().filter(|r| r.success).count()
    }
}

/// box_026, cylinder_032, sphere_012, sphere_023, can_018, l_shape_013: held by the follower
/// (tests/reach_coverage.rs, 5 or more of 6).
const HELD_TRIALS: [u64; 6] = [18, 86, 115, 126, 246, 407];

#[test]
fn the_follower_prior_holds_what_the_follower_holds() {
    let s = Setup::new(false);
    let factory = PassThroughFactory(s.cfg.observation.demonstrator_offset());
    let held = s.held(&factory, "pass-through", &HELD_TRIALS);
    assert!(held >= 5, "{held} of 6 trials held the object 2 s");
}

/// Sends constant modifiers (`[env.actions] mode = "demonstrator_modifiers"`) and records
/// the palm's lowest height (m) over the episode.
struct ConstModifiers {
    m: [f32; fastgrasp_env::MOD_DIM],
    min_palm_z: Arc<std::sync::Mutex<f64>>,
}

impl Controller for ConstModifiers {
    fn name(&self) -> &str {
        "const-modifiers"
    }
    fn act(
        &mut self,
        _obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; ACT_DIM], ControlError> {
        if let Some(s) = state {
            let z = s.data().xpos()[s.layout().body_palm][2];
            let mut m = self.min_palm_z.lock().unwrap();
            *m = m.min(z);
        }
        Ok(std::array::from_fn(|i| {
            self.m.get(i).copied().unwrap_or(0.0)
        }))
    }
}

struct ConstModifiersFactory {
    m: [f32; fastgrasp_env::MOD_DIM],
    min_palm_z: Arc<std::sync::Mutex<f64>>,
}

impl ControllerFactory for ConstModifiersFactory {
    fn name(&self) -> String {
        "const-modifiers".into()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(ConstModifiers {
            m: self.m,
            min_palm_z: self.min_palm_z.clone(),
        })
    }
}

/// Under `[env.actions] mode = "demonstrator_modifiers"` zero modifiers are the follower
/// (it holds the trials the pass-through above holds), and a full-scale +z palm offset
/// (3 cm) keeps the palm's lowest point 1.5–4 cm higher over the episode.
#[test]
fn zero_modifiers_are_the_follower_and_a_palm_offset_raises_the_palm() {
    let s = Setup::new(true);
    // The lowest palm height (m) of `trials` with constant modifiers `m`, and how many held.
    let run = |m: [f32; fastgrasp_env::MOD_DIM], trials: &[u64]| {
        let min_palm_z = Arc::new(std::sync::Mutex::new(f64::INFINITY));
        let factory = ConstModifiersFactory {
            m,
            min_palm_z: min_palm_z.clone(),
        };
        let held = s.held(&factory, &format!("modifiers {m:?}"), trials);
        let z = *min_palm_z.lock().unwrap();
        (held, z)
    };
    let (held, _) = run([0.0; fastgrasp_env::MOD_DIM], &HELD_TRIALS);
    assert!(held >= 5, "{held} of 6 trials held the object 2 s");
    // box_026: the lowest palm height with and without a +3 cm offset of every palm target.
    let (_, z0) = run([0.0; fastgrasp_env::MOD_DIM], &[18]);
    let (_, z1) = run([0.0, 0.0, 1.0, 0.0], &[18]);
    eprintln!("lowest palm z: {z0:.4} m without, {z1:.4} m with the +3 cm offset");
    // 3 cm, less what the unmodified descent stops short of its target when a touch
    // starts the closing (measured: 2.1 cm).
    let dz = z1 - z0;
    assert!(
        (0.015..0.04).contains(&dz),
        "the palm's lowest point rose {dz:.4} m (want ≈ 0.03 m)"
    );
}
