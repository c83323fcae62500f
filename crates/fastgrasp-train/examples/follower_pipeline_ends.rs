//! Why the reach follower's episodes end when it follows the grasp pipeline's guidance (the
//! guidance a policy trained with that preset sees): runs it on the held-out test objects at
//! the paper's setting and prints one line per trial — `T trial object height_m phase reason
//! detail steps t_close_s t_lift_s` (phase = the follower's phase at the end, `unplanned` when
//! g was not reachable; times −1 when the phase was never reached) — for a script to tally by
//! height bin. The dataset-guided counterpart is `fastgrasp-eval`'s `follower_ends` example.
//!
//! `cargo run --release -p fastgrasp-train --example follower_pipeline_ends -- PRESET.toml TRIALS_PER_OBJECT ENV.toml [FOLLOWER.toml|-]`

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::{Arc, Mutex};

use fastgrasp_env::{EnvConfig, ModelBank};
use fastgrasp_eval::reach_follower::{ReachFollower, ReachFollowerParams};
use fastgrasp_eval::trial::TrialRunner;
use fastgrasp_eval::{CloudKind, Controller, ControllerFactory, EpisodeContext, StateView};
use rayon::prelude::*;

/// Per trial: the phase after the last action, when closing and lifting began (s).
type Phases = Arc<Mutex<BTreeMap<u64, (&'static str, f64, f64)>>>;

struct Probe {
    inner: ReachFollower,
    trial: u64,
    t: f64,
    phases: Phases,
}

impl Controller for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), fastgrasp_eval::ControlError> {
        (self.trial, self.t) = (ctx.trial, 0.0);
        self.inner.reset(ctx)?;
        let first = (self.inner.phase_name(), -1.0, -1.0);
        self.phases.lock().unwrap().insert(self.trial, first);
        Ok(())
    }
    fn act(
        &mut self,
        obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; fastgrasp_env::ACT_DIM], fastgrasp_eval::ControlError> {
        let a = self.inner.act(obs, state)?;
        self.t += fastgrasp_eval::require_state("probe", state)?
            .config()
            .control
            .policy_dt();
        let ph = self.inner.phase_name();
        let mut m = self.phases.lock().unwrap();
        let e = m.entry(self.trial).or_insert((ph, -1.0, -1.0));
        if ph == "closing" && e.1 < 0.0 {
            e.1 = self.t;
        }
        if ph == "lift" && e.2 < 0.0 {
            e.2 = self.t;
        }
        e.0 = ph;
        Ok(a)
    }
}

struct ProbeFactory {
    params: ReachFollowerParams,
    phases: Phases,
}

impl ControllerFactory for ProbeFactory {
    fn name(&self) -> String {
        "reach-follower-probe".into()
    }
    fn params(&self) -> serde_json::Value {
        serde_json::Value::Null
    }
    fn make(&self) -> Box<dyn Controller> {
        Box::new(Probe {
            inner: ReachFollower::new(self.params.clone()),
            trial: 0,
            t: 0.0,
            phases: self.phases.clone(),
        })
    }
}

fn main() -> anyhow::Result<()> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let usage =
        "usage: follower_pipeline_ends PRESET.toml TRIALS_PER_OBJECT ENV.toml [FOLLOWER.toml|-]";
    let (Some(preset), Some(per), Some(env)) = (a.first(), a.get(1), a.get(2)) else {
        anyhow::bail!(usage);
    };
    let preset = fastgrasp_train::TrainPreset::load(Path::new(preset))?;
    let per: u32 = per
        .parse()
        .map_err(|e| anyhow::anyhow!("TRIALS_PER_OBJECT: {e}"))?;
    let cfg = EnvConfig::from_toml_file(Path::new(env))?;
    let params = fastgrasp_eval::scripted::follower_params(
        a.get(3).filter(|p| p.as_str() != "-").map(Path::new),
    )?;
    let objects = fastgrasp_eval::objects::load_objects("test", 0)?;
    let bank = Arc::new(ModelBank::for_robot(
        objects.clone(),
        Default::default(),
        &cfg.robot,
    )?);
    let (guidance, _) = fastgrasp_train::train::guidance_provider(&preset, 2)?;
    let phases: Phases = Arc::default();
    let factory = ProbeFactory {
        params,
        phases: phases.clone(),
    };
    let runner = TrialRunner {
        env_config: Arc::new(cfg),
        bank,
        guidance,
        factory: &factory,
        point_cloud: CloudKind::Full,
        seed: 0,
        trials_per_object: per,
    };
    let n = objects.len() as u64 * per as u64;
    let recs = (0..n)
        .into_par_iter()
        .map(|t| runner.run(t))
        .collect::<fastgrasp_core::Result<Vec<_>>>()?;
    let ph = phases.lock().unwrap().clone();
    for r in &recs {
        let (p, tc, tl) = ph.get(&r.trial).copied().unwrap_or(("?", -1.0, -1.0));
        let o = &objects[r.object];
        let detail = if r.detail.is_empty() {
            "-".to_string()
        } else {
            r.detail.replace(' ', "_")
        };
        println!(
            "T {} {} {:.3} {p} {} {detail} {} {tc:.2} {tl:.2}",
            r.trial, o.id, o.dims_m[2], r.reason, r.length
        );
    }
    Ok(())
}
