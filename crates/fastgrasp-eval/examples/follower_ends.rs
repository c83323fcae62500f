//! Why the reach follower's episodes end: runs `--controller reach-follower` with the
//! reach-filtered dataset guidance on the held-out test objects at the paper's setting and
//! prints, per (phase at the end, end reason), the count and the mean end step, and per height
//! bin the planned share and the successes. A diagnostic for the guided demonstrator.
//!
//! `cargo run --release -p fastgrasp-eval --example follower_ends -- DATASET [TRIALS_PER_OBJECT] [PARAMS.toml|-] [ENV.toml]`

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use fastgrasp_env::{EnvConfig, ModelBank};
use fastgrasp_eval::dataset_guidance::{ReachableDatasetGuidance, load_dataset};
use fastgrasp_eval::reach_follower::{ReachFollower, ReachFollowerParams};
use fastgrasp_eval::trial::TrialEvent;
use fastgrasp_eval::trial::TrialRunner;
use fastgrasp_eval::{CloudKind, Controller, ControllerFactory, EpisodeContext, StateView};
use fastgrasp_sim::Part;
use fastgrasp_sim::mujoco_rs::wrappers::mj_model::MjtObjBase;
use rayon::prelude::*;

/// The robot bodies touching the table or the floor in `s` (`"link3+table"`, ...).
fn table_contacts(s: &StateView<'_>) -> String {
    let d = s.data();
    let m = d.model();
    let l = s.layout();
    let f = m.ffi();
    let body = |g: usize| {
        // SAFETY: g < ngeom (a contact's geom).
        let b = unsafe { *f.geom_bodyid.add(g) } as usize;
        m.id_to_name(MjtObjBase::mjOBJ_BODY, b)
            .unwrap_or("?")
            .to_string()
    };
    let mut out = Vec::new();
    for c in d.contact() {
        let (g1, g2) = (c.geom1 as usize, c.geom2 as usize);
        let (a, b) = (l.geom_part[g1], l.geom_part[g2]);
        let env_part = |p: Part| matches!(p, Part::Table | Part::Floor);
        let robot = |p: Part| matches!(p, Part::Arm | Part::Hand | Part::Base);
        if (env_part(a) && robot(b)) || (env_part(b) && robot(a)) {
            let n = if robot(a) { body(g1) } else { body(g2) };
            if !out.contains(&n) {
                out.push(n);
            }
        }
    }
    out.join("+")
}

/// Phase of each trial's follower after its last action.
type Phases = Arc<Mutex<BTreeMap<u64, &'static str>>>;

struct Probe {
    inner: ReachFollower,
    trial: u64,
    phases: Phases,
}

impl Controller for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), fastgrasp_eval::ControlError> {
        self.trial = ctx.trial;
        self.inner.reset(ctx)?;
        self.phases
            .lock()
            .unwrap()
            .insert(self.trial, self.inner.phase_name());
        Ok(())
    }
    fn act(
        &mut self,
        obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; fastgrasp_env::ACT_DIM], fastgrasp_eval::ControlError> {
        let a = self.inner.act(obs, state)?;
        self.phases
            .lock()
            .unwrap()
            .insert(self.trial, self.inner.phase_name());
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
            phases: self.phases.clone(),
        })
    }
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dataset = args
        .first()
        .ok_or("usage: follower_ends DATASET [TRIALS] [PARAMS.toml]")?;
    let per: u32 = args
        .get(1)
        .map_or(Ok(1), |s| s.parse())
        .map_err(|e| format!("TRIALS_PER_OBJECT: {e}"))?;
    let params: ReachFollowerParams = fastgrasp_eval::scripted::follower_params(
        args.get(2)
            .filter(|p| p.as_str() != "-")
            .map(std::path::Path::new),
    )
    .map_err(|e| e.to_string())?;
    let cfg = match args.get(3) {
        Some(p) => EnvConfig::from_toml_file(std::path::Path::new(p)).map_err(|e| e.to_string())?,
        None => EnvConfig::default(),
    };
    let objects = fastgrasp_eval::objects::load_objects("test", 0).map_err(|e| e.to_string())?;
    let grasps =
        load_dataset(std::path::Path::new(dataset), &objects, 0).map_err(|e| e.to_string())?;
    let n = objects.len() as u64 * per as u64;
    let bank = Arc::new(
        ModelBank::for_robot(objects.clone(), Default::default(), &cfg.robot)
            .map_err(|e| e.to_string())?,
    );
    let guidance = Arc::new(
        ReachableDatasetGuidance::for_follower(bank.clone(), grasps, cfg.clone(), &params)
            .map_err(|e| e.to_string())?,
    );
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
    if let Ok(t) = std::env::var("TRACE") {
        let t: u64 = t.parse().map_err(|e| format!("TRACE: {e}"))?;
        let ph = phases.clone();
        let rec = runner
            .run_observed(t, &mut |ev, env| {
                if let TrialEvent::Step { step, result } = ev {
                    let s = StateView::new(env);
                    let p = s.palm_center();
                    let o = s.object_point();
                    let nc = s
                        .data()
                        .contact()
                        .iter()
                        .filter(|c| {
                            let l = s.layout();
                            let (a, b) = (l.geom_part[c.geom1 as usize], l.geom_part[c.geom2 as usize]);
                            matches!((a, b), (Part::Hand, Part::Object) | (Part::Object, Part::Hand))
                        })
                        .count();
                    let g = *env.guidance();
                    let l = s.layout();
                    let pp = s.data().xpos()[l.body_palm];
                    let pr = nalgebra::Matrix3::from_row_slice(&s.data().xmat()[l.body_palm]);
                    let gr = fastgrasp_core::matrix_from_euler(g.rot);
                    let ep = ((pp[0] - g.pos[0]).powi(2) + (pp[1] - g.pos[1]).powi(2) + (pp[2] - g.pos[2]).powi(2)).sqrt();
                    let er = nalgebra::Rotation3::from_matrix_unchecked(gr.transpose() * pr).angle();
                    let touch: String = s.touch().iter().map(|&b| if b { '1' } else { '0' }).collect();
                    let q = s.arm_q();
                    let dq: Vec<String> = (0..5)
                        .map(|i| format!("{:+.3}", env.desired_commands().arm[i] - q[i]))
                        .collect();
                    // How far each arm command is inside the action box (rad; 0 = on its edge).
                    let rc = &s.config().robot;
                    let margin: Vec<String> = (0..5)
                        .map(|i| {
                            let c = env.desired_commands().arm[i] - rc.arm_home[i];
                            format!("{:.2}", rc.arm_action_half_range[i] - c.abs())
                        })
                        .collect();
                    let hq = s.data().qpos();
                    let hl = s.layout().hand_qpos;
                    let hand_lag = (0..16)
                        .map(|i| (env.desired_commands().hand[i] - hq[hl[i]]).abs())
                        .fold(0.0, f64::max);
                    let hand_sent = (0..16)
                        .map(|i| (env.desired_commands().hand[i] - env.sent_commands().hand[i]).abs())
                        .fold(0.0, f64::max);
                    println!(
                        "{step:3} {:9} x {:.3} hand cmd-q {hand_lag:.2} cmd-sent {hand_sent:.2} palm {:.3} {:.3} {:.3} obj {:.3} {:.3} {:.3} g err {:.3} m [{:+.3} {:+.3} {:+.3}] {:.2} rad hand-obj {nc:2} touch {touch} tbl [{}] {:?} cmd-q [{}] box margin [{}]",
                        ph.lock().unwrap().get(&t).copied().unwrap_or("?"),
                        s.base_pose()[0], p[0], p[1], p[2], o[0], o[1], o[2], ep, pp[0] - g.pos[0], pp[1] - g.pos[1], pp[2] - g.pos[2], er,
                        table_contacts(&s),
                        result.end,
                        dq.join(" "),
                        margin.join(" ")
                    );
                }
            })
            .map_err(|e| e.to_string())?;
        println!("{rec:?} object {}", objects[rec.object].id);
        return Ok(());
    }
    let recs: Vec<_> = (0..n)
        .into_par_iter()
        .map(|t| {
            let mut bodies = String::new();
            let rec = runner
                .run_observed(t, &mut |ev, env| {
                    if let TrialEvent::Step { result, .. } = ev
                        && result.end.is_some()
                    {
                        bodies = table_contacts(&StateView::new(env));
                    }
                })
                .map_err(|e| e.to_string())?;
            Ok((rec, bodies))
        })
        .collect::<Result<_, String>>()?;
    let mut pairs: BTreeMap<String, u32> = BTreeMap::new();
    for (r, b) in &recs {
        if r.reason == "collision" {
            *pairs.entry(format!("{} {b}", r.detail)).or_default() += 1;
        }
    }
    let recs: Vec<_> = recs.into_iter().map(|(r, _)| r).collect();
    println!("collision bodies at the end step:");
    for (k, c) in &pairs {
        println!("{c:5}  {k}");
    }
    let phases = phases.lock().unwrap().clone();
    let mut by: BTreeMap<String, (u32, f64)> = BTreeMap::new();
    // height bin -> (trials, planned, successes)
    let mut bins: BTreeMap<usize, (u32, u32, u32)> = BTreeMap::new();
    for r in &recs {
        let ph = phases.get(&r.trial).copied().unwrap_or("?");
        if std::env::var("LIST").is_ok() {
            println!(
                "trial {} {} {ph} {} {}",
                r.trial, objects[r.object].id, r.reason, r.detail
            );
        }
        let key = if r.detail.is_empty() {
            format!("{ph:10} {}", r.reason)
        } else {
            format!("{ph:10} {} ({})", r.reason, r.detail)
        };
        let e = by.entry(key).or_default();
        e.0 += 1;
        e.1 += r.length as f64;
        let h = objects[r.object].dims_m[2];
        let bin = [0.06, 0.09, 0.13].iter().filter(|&&b| h >= b).count();
        let b = bins.entry(bin).or_default();
        b.0 += 1;
        b.1 += u32::from(ph != "unplanned");
        b.2 += u32::from(r.success);
    }
    println!("{n} trials (test objects × {per}), paper setting, seed 0");
    println!("count  mean steps  phase      reason");
    for (k, (c, l)) in by {
        println!("{c:5}  {:10.1}  {k}", l / c as f64);
    }
    let names = ["< 6 cm", "6-9 cm", "9-13 cm", ">= 13 cm"];
    for (b, (t, p, s)) in bins {
        println!("{:9}: {t} trials, {p} planned, {s} successes", names[b]);
    }
    let s = recs.iter().filter(|r| r.success).count();
    println!("all: {s} / {n}");
    Ok(())
}
