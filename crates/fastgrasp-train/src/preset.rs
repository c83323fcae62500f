//! Training presets: one TOML file per variant of the paper's tables (§V-B, Tables I–II), each
//! holding every hyperparameter — the pipeline (guidance source, cloud, selection), the
//! objects, the env (rewards, observation switches, limits) and PPO. A preset may start with
//! `extends = "other.toml"` (relative to its own folder): the base is read first and the
//! preset's tables are merged over it key by key, so an ablation states only what it changes.

use std::path::{Path, PathBuf};

use fastgrasp_env::EnvConfig;
use fastgrasp_pipeline::pipeline::SelectionConfig;
use fastgrasp_rl::TrainConfig;

use crate::error::{Result, TrainError};

/// Where an episode's guidance comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum GuidanceSource {
    /// The paper's two-stage pipeline: CVAE candidates → filters → selection (§IV-B/C).
    #[default]
    Cvae,
    /// The documented stand-in of `fastgrasp_env::HeuristicGuidance` (tests, smoke runs).
    Heuristic,
    /// One-stage (Table I row 2): no guidance; the observation's guidance slots are zero
    /// (set `env.observation.guidance = false` with it).
    None,
}

/// The `[pipeline]` table.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PipelineConfig {
    /// Guidance source.
    pub guidance: GuidanceSource,
    /// CVAE checkpoint folder (relative paths: to the working directory).
    pub cvae: PathBuf,
    /// Candidates, selection mode, cloud kind.
    pub select: SelectionConfig,
    /// Residual action heads: the arm (and hand) joint targets are learned as differences
    /// from the measured joints (`fastgrasp_env::residual_maps`; docs/decisions.md "Residual
    /// action heads"). `none` = the paper's plain actor.
    pub residual_actions: fastgrasp_env::ResidualActions,
}

impl Default for PipelineConfig {
    fn default() -> Self {
        PipelineConfig {
            guidance: GuidanceSource::Cvae,
            cvae: PathBuf::from("models/cvae-default"),
            select: SelectionConfig::default(),
            residual_actions: Default::default(),
        }
    }
}

/// The `[objects]` table: the training objects.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectsConfig {
    /// `train` (the default library's training split), `primitives`, or a set folder
    /// (`fastgrasp objects generate|import`; its train split, or all objects without one).
    pub source: String,
    /// Seed of the default library.
    pub library_seed: u64,
    /// Use only the first `limit` objects (0 = all).
    pub limit: usize,
}

impl Default for ObjectsConfig {
    fn default() -> Self {
        ObjectsConfig {
            source: "train".into(),
            library_seed: 0,
            limit: 0,
        }
    }
}

/// The `[run]` table: how the run uses the machine and what it writes besides PPO's logs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// Env worker threads (0 = all cores).
    pub threads: usize,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig { threads: 2 }
    }
}

/// A whole training preset.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainPreset {
    /// Short name (reports, run folders).
    pub name: String,
    /// What the variant is (the table row it reproduces).
    pub description: String,
    pub pipeline: PipelineConfig,
    pub objects: ObjectsConfig,
    pub env: EnvConfig,
    pub ppo: TrainConfig,
    pub run: RunConfig,
    /// Behaviour-cloning warm start before PPO (docs/decisions.md "warm start").
    pub warm_start: crate::warm_start::WarmStartConfig,
}

/// The main preset (`configs/fastgrasp.toml`): the recipe of the shipped policy
/// (`models/policy-default`, docs/decisions.md "modifiers of the demonstrator"). Ours (TS+ES)
/// on the default robot: the table-aware generator `models/cvae-table-path`, its refined and
/// reach-aware choice as g (the reach check posed as the follower executes it), and PPO on
/// four corrections of the reach follower run in the env (192 envs, σ₀ = 0.2, the actor's
/// outputs starting at 0, no warm start, no curriculum). Every Table I/II variant in
/// `configs/train/` is one key away from it; [`TrainPreset::paper_recipe`] is the paper's
/// joint-space recipe the legacy-robot policies were trained with.
impl Default for TrainPreset {
    fn default() -> Self {
        let mut p = TrainPreset::paper_recipe();
        p.name = "ours-full".into();
        p.description = "Ours (TS+ES), full point cloud: PPO on four corrections (palm offset, \
                         squeeze) of the reach follower, the shipped recipe"
            .into();
        let pl = &mut p.pipeline;
        pl.cvae = "models/cvae-table-path".into();
        pl.select.refine.enabled = true;
        pl.select.refine.top_k = 3;
        pl.select.refine.choose = fastgrasp_pipeline::refine::RefinedChoice::Energy;
        pl.select.refine.reach_aware = true;
        pl.select.reach.max_checks = 64;
        pl.select.reach.params.pregrasp_hand_fraction = 0.5;
        pl.select.reach.params.descent_checks = 4;
        let env = &mut p.env;
        env.curriculum.enabled = false;
        env.observation.demonstrator = Some(fastgrasp_eval::reach_follower::NAME.into());
        env.actions.mode = fastgrasp_env::ActionMode::DemonstratorModifiers;
        let ppo = &mut p.ppo;
        ppo.runner.num_envs = 192;
        ppo.policy.init_noise_std = 0.2;
        ppo.policy.zero_init_actions = true;
        ppo.algorithm.critic_warmup_iterations = 8;
        ppo.algorithm.bc_coef_decay = 0.98;
        // Off: the modifiers leave nothing to clone. Its other keys are those the shipped run
        // recorded (a DAgger warm start from the reach follower, if switched on).
        let ws = &mut p.warm_start;
        ws.enabled = false;
        ws.controller = fastgrasp_eval::reach_follower::NAME.into();
        ws.episodes = 800;
        ws.difficulties = vec![1.0];
        ws.bc.init_noise_std = 0.03;
        ws.dagger.rounds = 4;
        ws.dagger.episodes = 400;
        ws.dagger.beta = 0.5;
        ws.dagger.epochs = 10;
        p
    }
}

impl TrainPreset {
    /// The paper's recipe as this project first trained it (`configs/train/paper-recipe.toml`):
    /// joint-space actions (the paper's A_t), the CVAE `models/cvae-default`, the training
    /// curriculum, a Burgess warm start, 48 envs. The legacy-robot policies
    /// (`models/policy-legacy`, `models/ablations`) extend it.
    pub fn paper_recipe() -> Self {
        TrainPreset {
            name: "paper-recipe".into(),
            description: "The paper's recipe: joint-space actions, Burgess warm start, \
                          curriculum, models/cvae-default"
                .into(),
            pipeline: PipelineConfig::default(),
            objects: ObjectsConfig::default(),
            env: fastgrasp_env_config(),
            ppo: fastgrasp_ppo(),
            run: RunConfig::default(),
            warm_start: fastgrasp_warm_start(),
        }
    }
}

/// The env of FastGrasp training: the paper's settings with the training curriculum on
/// (docs/decisions.md "curriculum"; evaluation always runs at the paper's settings), episodes
/// that run to the time limit with the object held to the end ("success" as §V-A defines it;
/// ending at 2 s of holding cut R_stable's growing payment short, docs/decisions.md "episode
/// end"), and R_reach on the palm's closing speed (docs/decisions.md "R_reach velocity").
pub fn fastgrasp_env_config() -> EnvConfig {
    let mut env = EnvConfig::default();
    env.curriculum.enabled = true;
    env.episode.end_on_success = false;
    env.rewards.params.reach_velocity = fastgrasp_env::rewards::ReachVelocity::Closing;
    env
}

/// The env a trained policy is evaluated in: its training env with evaluation's success
/// criterion, the same for every controller — the first 2 s of holding ends the episode as a
/// success (`end_on_success`; training runs episodes to the limit, docs/decisions.md "episode
/// end in training"). Difficulty is a single env's default, 1 (the paper's setting).
pub fn evaluation_env(mut env: EnvConfig) -> EnvConfig {
    env.episode.end_on_success = true;
    env
}

/// FastGrasp's warm start (docs/decisions.md "warm start"): 1 500 Burgess episodes spread
/// over the five curriculum levels, the collision-free ones cloned (≈ 47 % of them, ≈ 77 k
/// transitions), 30 epochs, then PPO from σ = 0.3.
pub fn fastgrasp_warm_start() -> crate::warm_start::WarmStartConfig {
    crate::warm_start::WarmStartConfig {
        enabled: true,
        episodes: 1500,
        ..Default::default()
    }
}

/// The text of configs/fastgrasp.toml: a header, then the default preset with every key.
pub fn default_preset_file() -> String {
    format!(
        "# FastGrasp main training preset: Ours (TS+ES), full point cloud (paper §IV-D, §V-B), the\n\
         # recipe of the shipped policy models/policy-default: PPO on four corrections of the reach\n\
         # follower (docs/decisions.md \"modifiers of the demonstrator\").\n\
         # Every hyperparameter is written out; it equals TrainPreset::default() (a test checks).\n\
         # Table I/II variants in configs/train/ extend this file and change one key each.\n\
         # Units: crates/fastgrasp-env/src/config.rs, rewards.rs, randomization.rs;\n\
         # PPO keys: crates/fastgrasp-rl/src/config.rs; pipeline keys: crates/fastgrasp-pipeline.\n\n{}",
        TrainPreset::default().to_toml_string()
    )
}

/// The text of configs/train/paper-recipe.toml: a header, then [`TrainPreset::paper_recipe`]
/// with every key.
pub fn paper_recipe_file() -> String {
    format!(
        "# The paper's recipe as this project first trained it: joint-space actions (the paper's\n\
         # A_t), models/cvae-default, the curriculum, a Burgess warm start, 48 envs. The\n\
         # legacy-robot policies (models/policy-legacy, models/ablations) and the experiments\n\
         # before the modifiers recipe extend it. Every key is written out; it equals\n\
         # TrainPreset::paper_recipe() (a test checks).\n\n{}",
        TrainPreset::paper_recipe().to_toml_string()
    )
}

/// FastGrasp's PPO settings (docs/decisions.md, "Policy training"): the paper's 48 envs;
/// 32 steps per env (1536 transitions per update, a quarter of an 8 s episode); a
/// 256-128-64 ELU actor and critic (a quarter of rsl_rl's 512-256-128 cost on 2 CPU cores);
/// value clipping off (returns reach the hundreds; clipping V to ±0.2 per update stalled the
/// critic on cartpole-swingup, docs/ppo.md); the adaptive learning rate capped at 1e-3;
/// `log_std_scale` 20 (a first run's adaptive LR sat at its 1e-5 floor for 300 iterations and
/// σ stayed at 1.0: Adam moved log σ by only 2e-4 per update); no entropy bonus (with the
/// faster σ, rsl_rl's 0.005 grew σ from 1.0 to 1.16 in 300 iterations while the gated
/// reaching terms stayed at zero); a long
/// horizon of iterations, run across sessions with `--resume`.
pub fn fastgrasp_ppo() -> TrainConfig {
    let mut c = TrainConfig::default();
    c.runner.num_envs = 48;
    c.runner.num_steps_per_env = 32;
    c.runner.max_iterations = 20_000;
    c.runner.save_interval = 25;
    c.runner.plot_interval = 25;
    c.runner.seed = 1;
    c.runner.obs_clip = 5.0;
    c.algorithm.learning_rate = 3e-4;
    c.algorithm.max_lr = 1e-3;
    c.algorithm.use_clipped_value_loss = false;
    c.algorithm.entropy_coef = 0.0;
    c.policy.actor_hidden_dims = vec![256, 128, 64];
    c.policy.critic_hidden_dims = vec![256, 128, 64];
    c.policy.log_std_scale = 20.0;
    // With the warm start (σ = 0.3): the critic learns the cloned policy's returns for 20
    // iterations before the actor moves; the adaptive LR floor and KL target are raised
    // because at σ = 0.3 the KL of even 1e-5 steps sat above 0.01 and pinned the LR (and
    // the critic with it) at the 1e-5 floor (docs/decisions.md "warm start").
    c.algorithm.critic_warmup_iterations = 20;
    c.algorithm.desired_kl = 0.02;
    c.algorithm.min_lr = 5e-5;
    c
}

/// Merge `over` into `base`, table by table (values of `over` win).
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Read `path` as a TOML table with its `extends` chain resolved (at most 8 deep).
fn resolved_table(path: &Path, depth: usize) -> Result<toml::Table> {
    if depth > 8 {
        return Err(TrainError::Preset {
            path: path.to_path_buf(),
            msg: "`extends` chain deeper than 8 (a cycle?)".into(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| TrainError::Io {
        what: "preset",
        path: path.to_path_buf(),
        source,
    })?;
    let mut t: toml::Table = text.parse().map_err(|source| TrainError::PresetToml {
        path: path.to_path_buf(),
        source,
    })?;
    match t.remove("extends") {
        None => Ok(t),
        Some(toml::Value::String(rel)) => {
            let base_path = path.parent().unwrap_or(Path::new(".")).join(&rel);
            let mut base =
                resolved_table(&base_path, depth + 1).map_err(|e| TrainError::Extends {
                    path: path.to_path_buf(),
                    base: rel.clone(),
                    source: Box::new(e),
                })?;
            merge(&mut base, t);
            Ok(base)
        }
        Some(other) => Err(TrainError::Preset {
            path: path.to_path_buf(),
            msg: format!("`extends` must be a file name string, got {other}"),
        }),
    }
}

impl TrainPreset {
    /// Load a preset file (resolving `extends`) and validate it; errors name the file and key.
    pub fn load(path: &Path) -> Result<Self> {
        let in_file = |e: TrainError| TrainError::PresetFile {
            path: path.to_path_buf(),
            source: Box::new(e),
        };
        let t = resolved_table(path, 0)?;
        let p: TrainPreset = toml::Value::Table(t)
            .try_into()
            .map_err(|e| in_file(TrainError::PresetSyntax(e)))?;
        p.validate().map_err(in_file)?;
        Ok(p)
    }

    /// Parse preset text without `extends` (tests, embedded presets).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let p: TrainPreset = toml::from_str(text).map_err(TrainError::PresetSyntax)?;
        p.validate()?;
        Ok(p)
    }

    /// The fully resolved preset as TOML (written next to every run).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("preset serialises")
    }

    /// Check every part; errors name the key.
    pub fn validate(&self) -> Result<()> {
        self.pipeline.select.validate()?;
        self.env.validate().map_err(TrainError::EnvConfig)?;
        self.ppo.validate().map_err(TrainError::PpoConfig)?;
        self.warm_start.validate()?;
        if self.pipeline.guidance == GuidanceSource::None && self.env.observation.guidance {
            return Err(TrainError::value(
                "pipeline.guidance",
                "\"none\"",
                "needs env.observation.guidance = false (one-stage)",
            ));
        }
        if self.pipeline.residual_actions == fastgrasp_env::ResidualActions::ArmPlan
            && !self.env.observation.reach_plan
        {
            return Err(TrainError::value(
                "pipeline.residual_actions",
                "\"arm_plan\"",
                "passes the observation's reach plan through: needs env.observation.reach_plan = true",
            ));
        }
        if self.pipeline.residual_actions == fastgrasp_env::ResidualActions::Demonstrator
            && self.env.observation.demonstrator.is_none()
        {
            return Err(TrainError::value(
                "pipeline.residual_actions",
                "\"demonstrator\"",
                "passes the demonstrator's action through: needs env.observation.demonstrator = \"reach-follower\"",
            ));
        }
        // The in-env demonstrator's parameters, checked now rather than at the first reset.
        if self.env.observation.demonstrator.as_deref() == Some("reach-follower") {
            fastgrasp_eval::priors::follower_params(&self.env.observation.demonstrator_params)
                .map_err(TrainError::EnvConfig)?;
        }
        if self.env.actions.mode == fastgrasp_env::ActionMode::DemonstratorModifiers {
            if self.pipeline.residual_actions != fastgrasp_env::ResidualActions::None {
                return Err(TrainError::value(
                    "pipeline.residual_actions",
                    "a pass-through",
                    "adds joint-space actions, but env.actions.mode = \"demonstrator_modifiers\" makes the action the demonstrator's corrections: set residual_actions = \"none\"",
                ));
            }
            if self.warm_start.enabled {
                return Err(TrainError::value(
                    "warm_start.enabled",
                    "true",
                    "clones joint-space actions, but env.actions.mode = \"demonstrator_modifiers\" makes the action the demonstrator's corrections: set warm_start.enabled = false",
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// configs/fastgrasp.toml is the default preset and configs/train/paper-recipe.toml the
    /// paper's recipe (every hyperparameter written out; `FASTGRASP_WRITE_PRESET=1`
    /// regenerates both).
    #[test]
    fn the_shipped_main_preset_is_the_default() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        for (file, text, preset) in [
            (
                "fastgrasp.toml",
                default_preset_file(),
                TrainPreset::default(),
            ),
            (
                "train/paper-recipe.toml",
                paper_recipe_file(),
                TrainPreset::paper_recipe(),
            ),
        ] {
            let path = root.join(file);
            if std::env::var_os("FASTGRASP_WRITE_PRESET").is_some() {
                std::fs::write(&path, text).unwrap();
            }
            let p = TrainPreset::load(&path).unwrap();
            assert_eq!(p, preset, "regenerate configs/{file}");
        }
        assert_ne!(TrainPreset::default(), TrainPreset::paper_recipe());
    }

    #[test]
    fn an_ablation_states_only_what_it_changes() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("base.toml"),
            "name = \"base\"\n[env.rewards.weights]\ntactile = 0.3\nstable = 1.0\n[ppo.runner]\nnum_envs = 8\n",
        )
        .unwrap();
        std::fs::write(
            dir.path().join("abl.toml"),
            "extends = \"base.toml\"\nname = \"wo-tactile-reward\"\n[env.rewards.weights]\ntactile = 0.0\n",
        )
        .unwrap();
        let p = TrainPreset::load(&dir.path().join("abl.toml")).unwrap();
        assert_eq!(p.name, "wo-tactile-reward");
        assert_eq!(p.env.rewards.weights.tactile, 0.0);
        assert_eq!(p.env.rewards.weights.stable, 1.0);
        assert_eq!(p.ppo.runner.num_envs, 8);
    }

    /// `ours-follower-residual`: every action entry passes the follower's action through, no
    /// warm start; the residual mode without the observation's demonstrator block is refused.
    #[test]
    fn the_follower_residual_preset_passes_the_demonstrator_through() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs/train/ours-follower-residual.toml");
        let p = TrainPreset::load(&path).unwrap();
        assert_eq!(
            p.pipeline.residual_actions,
            fastgrasp_env::ResidualActions::Demonstrator
        );
        assert_eq!(
            p.env.observation.demonstrator.as_deref(),
            Some("reach-follower")
        );
        assert!(!p.warm_start.enabled);
        assert_eq!(
            p.env.observation.obs_dim(),
            fastgrasp_env::OBS_DIM + fastgrasp_env::ACT_DIM
        );
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("no-block.toml");
        // On the paper's recipe (joint-space actions; the main preset's modifiers refuse any
        // pass-through).
        let paper = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs/train/paper-recipe.toml")
            .display()
            .to_string()
            .replace('\\', "/");
        std::fs::write(
            &f,
            format!("extends = {paper:?}\n[pipeline]\nresidual_actions = \"demonstrator\"\n"),
        )
        .unwrap();
        let e = TrainPreset::load(&f).unwrap_err().to_string();
        assert!(e.contains("env.observation.demonstrator"), "{e}");
    }

    /// The main preset (the modifiers recipe): the action is the follower's 4 corrections,
    /// outputs start at 0; a pass-through or a warm start with it, or the mode without a
    /// demonstrator, is refused with the key to change.
    #[test]
    fn the_follower_modifiers_preset_acts_through_the_follower() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/fastgrasp.toml");
        let p = TrainPreset::load(&path).unwrap();
        assert_eq!(
            p.env.actions.mode,
            fastgrasp_env::ActionMode::DemonstratorModifiers
        );
        assert_eq!(p.env.actions.act_dim(), fastgrasp_env::MOD_DIM);
        assert!(p.ppo.policy.zero_init_actions && !p.warm_start.enabled);
        assert_eq!(
            p.pipeline.residual_actions,
            fastgrasp_env::ResidualActions::None
        );
        let dir = tempfile::tempdir().unwrap();
        let base = path.display().to_string().replace('\\', "/");
        for (body, key) in [
            (
                "[pipeline]\nresidual_actions = \"demonstrator\"\n",
                "pipeline.residual_actions",
            ),
            ("[warm_start]\nenabled = true\n", "warm_start.enabled"),
            // The in-env follower's parameters: a bad value and an unknown key, at load time.
            (
                "[env.observation.demonstrator_params]\nslow_fraction = 2.0\n",
                "observation.demonstrator_params.slow_fraction",
            ),
            (
                "[env.observation.demonstrator_params]\nslow_fractoin = 0.1\n",
                "slow_fractoin",
            ),
            (
                "[env.observation.demonstrator_params]\nsqueeze_source = \"voxels\"\n",
                "squeeze_source",
            ),
        ] {
            let f = dir.path().join("bad.toml");
            std::fs::write(&f, format!("extends = \"{base}\"\n{body}")).unwrap();
            let e = TrainPreset::load(&f).unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
        let f = dir.path().join("no-demonstrator.toml");
        std::fs::write(&f, "[env.actions]\nmode = \"demonstrator_modifiers\"\n").unwrap();
        let e = TrainPreset::load(&f).unwrap_err().to_string();
        assert!(e.contains("observation.demonstrator"), "{e}");
    }

    #[test]
    fn bad_presets_name_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("bad.toml");
        std::fs::write(&f, "[pipeline.select]\nselection = \"best\"\n").unwrap();
        let e = TrainPreset::load(&f).unwrap_err().to_string();
        assert!(
            e.contains("pipeline.selection") && e.contains("bad.toml"),
            "{e}"
        );
        std::fs::write(&f, "extends = \"missing.toml\"\n").unwrap();
        let e = TrainPreset::load(&f).unwrap_err().to_string();
        assert!(e.contains("missing.toml"), "{e}");
        std::fs::write(&f, "[pipeline]\nguidanse = \"cvae\"\n").unwrap();
        let e = TrainPreset::load(&f).unwrap_err().to_string();
        assert!(e.contains("guidanse"), "{e}");
        std::fs::write(&f, "extends = \"bad.toml\"\n").unwrap();
        let e = TrainPreset::load(&f).unwrap_err().to_string();
        assert!(e.contains("deeper"), "{e}");
    }
}
