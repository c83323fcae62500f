//! Replay one evaluation trial and gather its [`Episode`]: the harness's own trial loop
//! (`fastgrasp_eval::trial::TrialRunner::run_observed_with`, so the record is the scored one;
//! test `replay_scores_like_the_harness`), observed after the reset and after every step.

use std::sync::Arc;

use fastgrasp_env::{FastGraspEnv, StepResult};
use fastgrasp_eval::trial::{TrialEvent, TrialRunner};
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
    let model = runner.bank.object(object);
    let dt = runner.env_config.control.policy_dt();
    let tap = Arc::new(RequestTap::new(runner.guidance.clone()));
    let mut frames = Vec::new();
    let mut at_reset: Option<(SceneBodies, fastgrasp_env::Guidance, f64)> = None;
    let record = runner.run_observed_with(trial, tap.clone(), &mut |event, env| match event {
        TrialEvent::Reset => {
            let bodies = SceneBodies::new(env.data().model(), env.layout());
            frames.push(frame(0, env, &bodies, &StepResult::default(), dt));
            at_reset = Some((bodies, *env.guidance(), env.table_top()));
        }
        TrialEvent::Step { step, result } => {
            let bodies = &at_reset.as_ref().expect("reset comes first").0;
            frames.push(frame(step + 1, env, bodies, result, dt));
        }
    })?;
    let (bodies, guidance, table_top) = at_reset.expect("the trial ran a reset");
    let (candidates, candidates_error) = match (pipeline, tap.take()) {
        (None, _) => (None, Some("no grasp pipeline given".to_string())),
        (Some(_), None) => (None, Some("the env asked for no guidance".to_string())),
        (Some(p), Some(req)) => match episode_candidates(p, &req.request(model)) {
            Ok(c) => (Some(c), None),
            Err(e) => (None, Some(e.to_string())),
        },
    };
    let guidance_is_chosen = candidates
        .as_ref()
        .is_some_and(|c| c.chosen_guidance == guidance);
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
        table_top,
        frames,
    })
}
