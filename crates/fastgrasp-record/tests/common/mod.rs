//! Shared fixtures of the integration tests: a run over the primitives, the shipped CVAE's
//! pipeline, and a short episode (time limit cut so a test takes seconds).

#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use fastgrasp_env::{EnvConfig, GuidanceProvider, HeuristicGuidance, ModelBank};
use fastgrasp_eval::trial::TrialRunner;
use fastgrasp_eval::{CloudKind, ControllerFactory};
use fastgrasp_pipeline::GraspPipeline;
use fastgrasp_pipeline::pipeline::SelectionConfig;

/// The shipped CVAE checkpoint.
pub fn shipped_cvae() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/cvae-default")
}

/// The grasp pipeline over the shipped CVAE (paper defaults: 150 candidates, ES selection).
pub fn pipeline(cloud: CloudKind) -> Arc<GraspPipeline> {
    let sampler = fastgrasp_pipeline::cvae_sampler::load(&shipped_cvae()).expect("shipped CVAE");
    let cfg = SelectionConfig {
        cloud,
        ..Default::default()
    };
    Arc::new(GraspPipeline::new(cfg, sampler, 1).expect("pipeline"))
}

/// The primitive objects' model bank.
pub fn primitives() -> Arc<ModelBank> {
    let objects = fastgrasp_eval::objects::load_objects("primitives", 0).expect("primitives");
    Arc::new(ModelBank::new(objects, Default::default()).expect("bank"))
}

/// The default env config, with the episode cut to `time_limit_s` when given.
pub fn env_config(time_limit_s: Option<f64>) -> Arc<EnvConfig> {
    let mut c = EnvConfig::default();
    if let Some(t) = time_limit_s {
        c.episode.time_limit_s = t;
    }
    c.validate().expect("env config");
    Arc::new(c)
}

/// A runner over `bank` (1 trial per object, seed 0).
pub fn runner<'a>(
    env_config: Arc<EnvConfig>,
    bank: Arc<ModelBank>,
    guidance: Arc<dyn GuidanceProvider>,
    factory: &'a dyn ControllerFactory,
    point_cloud: CloudKind,
) -> TrialRunner<'a> {
    TrialRunner {
        env_config,
        bank,
        guidance,
        factory,
        point_cloud,
        seed: 0,
        trials_per_object: 1,
    }
}

/// The heuristic guidance of scripted controllers.
pub fn heuristic() -> Arc<dyn GuidanceProvider> {
    Arc::new(HeuristicGuidance)
}
