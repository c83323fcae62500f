//! A trained policy as an evaluation controller: the preset it was trained with (found from
//! its checkpoint), its grasp pipeline's guidance and its evaluation env — what `eval`,
//! `tables`, `demo`, `deploy` and `eval record` need from a `--ckpt`.

use std::path::Path;
use std::sync::Arc;

use fastgrasp_env::{EnvConfig, GuidanceProvider};
use fastgrasp_pipeline::{CloudKind, GraspPipeline};

use crate::{PolicyFactory, Result, TrainError, TrainPreset};

/// The preset a checkpoint was trained with: `preset` if given, else `preset.toml` in the
/// checkpoint folder or up to two folders above it (run/checkpoints/iter_N → run).
pub fn preset_of(ckpt: &Path, preset: Option<&Path>) -> Result<TrainPreset> {
    let path = match preset {
        Some(p) => p.to_path_buf(),
        None => ckpt
            .ancestors()
            .take(3)
            .map(|d| d.join("preset.toml"))
            .find(|p| p.is_file())
            .ok_or_else(|| TrainError::Preset {
                path: ckpt.to_path_buf(),
                msg: "no preset.toml in its run folder; pass --preset with the training preset"
                    .into(),
            })?,
    };
    TrainPreset::load(&path)
}

/// A learned policy ready to evaluate.
pub struct LearnedSetup {
    /// The policy as a controller factory.
    pub factory: PolicyFactory,
    /// The guidance its preset's pipeline gives (the heuristic when the preset has none).
    pub guidance: Arc<dyn GuidanceProvider>,
    /// The preset's env with the evaluation's episode rule
    /// ([`crate::preset::evaluation_env`]).
    pub env: EnvConfig,
    /// The grasp pipeline itself, when the guidance comes from one (`eval record` shows its
    /// cloud and candidates).
    pub pipeline: Option<Arc<GraspPipeline>>,
}

/// The policy at `ckpt` with its preset (`preset`, else from its run folder), the preset's
/// point cloud replaced by `cloud`, and `threads` guidance selectors (one per worker).
pub fn learned_setup(
    ckpt: &Path,
    preset: Option<&Path>,
    cloud: CloudKind,
    threads: usize,
) -> Result<LearnedSetup> {
    let mut preset = preset_of(ckpt, preset)?;
    preset.pipeline.select.cloud = cloud;
    // `env.observation.demonstrator` names a scripted demonstrator run inside the env.
    fastgrasp_eval::priors::register();
    let factory = PolicyFactory::load(ckpt)?;
    let (guidance, pipeline) = crate::train::guidance_provider(&preset, threads.max(1))?;
    Ok(LearnedSetup {
        factory,
        guidance,
        env: crate::preset::evaluation_env(preset.env),
        pipeline,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_without_a_run_folder_preset_is_refused_with_the_fix() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        let ck = d.join("run/checkpoints/iter_000001");
        std::fs::create_dir_all(&ck).unwrap();
        let e = preset_of(&ck, None).err().unwrap().to_string();
        assert!(e.contains("iter_000001") && e.contains("--preset"), "{e}");
        // Found two folders up (run/checkpoints/iter_N → run/preset.toml).
        std::fs::write(d.join("run/preset.toml"), "name = \"x\"\n").unwrap();
        let p = preset_of(&ck, None).unwrap();
        assert_eq!(p.name, "x");
    }
}
