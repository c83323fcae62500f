//! Replay one evaluation trial and gather its [`Episode`]: the same env, seeds, controller and
//! step loop as `fastgrasp_eval::trial::TrialRunner::run_observed` (the test
//! `replay_scores_like_the_harness` checks the records are equal), plus each step's reward
//! terms, which the harness's observer does not see.

use std::sync::Arc;

use fastgrasp_env::{FastGraspEnv, OBS_DIM, ObjectSchedule, StepResult};
use fastgrasp_eval::trial::{TrialRecord, TrialRunner};
use fastgrasp_eval::{EpisodeContext, StateView};
use fastgrasp_pipeline::GraspPipeline;

use crate::bodies::SceneBodies;
use crate::candidates::{HandPose, episode_candidates};
use crate::episode::{Episode, Frame};
use crate::tap::RequestTap;

fn frame(step: u32, env: &FastGraspEnv, bodies: &SceneBodies, res: &StepResult, dt: f64) -> Frame {
    let d = env.data();
    let o = env.layout().body_object;
    Frame {
        step,
        time_s: step as f64 * dt,
        bodies: bodies.poses(d),
        object: crate::bodies::Pose {
            pos: d.xpos()[o],
            quat: d.xquat()[o],
        },
        touch: env.touch(),
        terms: res.terms,
        reward: res.reward,
        base_speed: env.base_forward_velocity(),
        ended: res.end.is_some(),
    }
}

/// Replay global trial `trial` of `runner`'s run and gather every step.
///
/// `pipeline` gives the cloud and the candidates: the run's own grasp pipeline when the env's
/// guidance comes from it (its choice is then the episode's guidance), or any pipeline (e.g.
/// the shipped CVAE) to show what it would propose for a scripted controller's episode.
/// Errors: a trial id out of range (naming the run's trial count), a failed reset.
pub fn record_trial(
    runner: &TrialRunner<'_>,
    trial: u64,
    pipeline: Option<&GraspPipeline>,
) -> fastgrasp_core::Result<Episode> {
    let per = runner.trials_per_object.max(1) as u64;
    let total = runner.bank.len() as u64 * per;
    if trial >= total {
        return Err(fastgrasp_core::Error::config(
            "trial",
            format!("{trial} is out of range: the run has {total} trials (0..{total})"),
        ));
    }
    let object = (trial / per) as usize;
    let k = (trial % per) as u32;
    let tap = Arc::new(RequestTap::new(runner.guidance.clone()));
    let mut env = FastGraspEnv::new(
        runner.env_config.clone(),
        runner.bank.clone(),
        tap.clone(),
        trial as usize,
        runner.seed,
        ObjectSchedule::Fixed(object),
    );
    let mut obs = vec![0f32; OBS_DIM];
    env.reset(&mut obs)?;
    let model = runner.bank.object(object);
    let bodies = SceneBodies::new(env.data().model(), env.layout());
    let dt = runner.env_config.control.policy_dt();
    let mut ctl = runner.factory.make();
    let guidance = *env.guidance();
    {
        let ctx = EpisodeContext {
            trial,
            seed: runner.controller_seed(trial),
            object: model,
            env_config: &runner.env_config,
            guidance: &guidance,
            point_cloud: runner.point_cloud,
            state: StateView::new(&env),
        };
        ctl.reset(&ctx);
    }
    let (candidates, candidates_error) = match (pipeline, tap.take()) {
        (None, _) => (None, Some("no grasp pipeline given".to_string())),
        (Some(_), None) => (None, Some("the env asked for no guidance".to_string())),
        (Some(p), Some(req)) => match episode_candidates(p, &req.request(model)) {
            Ok(c) => (Some(c), None),
            Err(e) => (None, Some(e)),
        },
    };
    let guidance_is_chosen = candidates
        .as_ref()
        .is_some_and(|c| c.chosen_guidance == guidance);
    let mut frames = vec![frame(0, &env, &bodies, &StepResult::default(), dt)];
    let max_steps = (runner.env_config.episode.time_limit_s / dt).ceil() as u32 + 2;
    let mut nan_action = false;
    let mut record = None;
    for step in 0..max_steps {
        let a = ctl.act(&obs, &StateView::new(&env));
        nan_action |= a.iter().any(|v| !v.is_finite());
        let res = env.step(&a, &mut obs);
        frames.push(frame(step + 1, &env, &bodies, &res, dt));
        if res.end.is_some() {
            let s = env.last_summary().expect("an ended episode has a summary");
            record = Some(TrialRecord {
                trial,
                object,
                k,
                success: s.success,
                reason: s.reason.as_str().to_string(),
                detail: s.detail.clone(),
                length: s.length,
                hod_cm: s.hod_cm,
                nan_action,
            });
            break;
        }
    }
    let record = record.ok_or_else(|| {
        fastgrasp_core::Error::Other(format!(
            "trial {trial}: episode did not end within {max_steps} steps"
        ))
    })?;
    Ok(Episode {
        record,
        object_id: model.id.clone(),
        object_vertices: model.vertices.clone(),
        object_faces: model.faces.clone(),
        controller: runner.factory.name(),
        guidance_source: runner.guidance.name().to_string(),
        point_cloud: runner.point_cloud.as_str().to_string(),
        guidance: HandPose::of_guidance(&guidance),
        guidance_raw: guidance,
        candidates,
        candidates_error,
        guidance_is_chosen,
        bodies,
        term_names: FastGraspEnv::reward_term_names(),
        policy_dt: dt,
        table_top: env.table_top(),
        frames,
    })
}
