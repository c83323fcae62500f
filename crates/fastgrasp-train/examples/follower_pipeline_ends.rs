//! Why the reach follower's episodes end when it follows the grasp pipeline's guidance (the
//! guidance a policy trained with that preset sees): runs it on the held-out test objects at
//! the paper's setting and prints one line per trial — `T trial object height_m phase reason
//! detail steps t_close_s t_lift_s d_close_cm push_cm d_lift_cm touches_lift rise_cm
//! dg_close_cm ho_close ht_close touches_close low_geom low_mm low_geom_close low_close_mm`
//! (phase = the follower's phase at the end,
//! `unplanned` when g was not reachable; times and distances −1 when the phase was never
//! reached; d_* the object COM – palm-centre distance when closing and lifting began, push the
//! object's travel in the table plane from reset to the closing, touches the touch bits set
//! (of 9) when the lift began, rise the object's highest rise above its reset height during the
//! lift; at the closing, the palm body's distance to g's palm position, the hand–object and
//! hand–table contact counts and the touch bits set; low_* the colliding hand geom lowest over
//! the table and its lowest point's height above the table top (mm) at the last step and when
//! closing began; before 2026-12-25 the wrist camera's visual box was counted too) — for a
//! script to tally by height bin.
//! The dataset-guided counterpart is `fastgrasp-eval`'s `follower_ends` example. `TRACE=N`
//! runs trial N alone and prints every step of it to stderr (phase, palm–g height, lowest
//! hand geom and its clearance, touch bits, hand–object / hand–table contacts, object rise).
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

/// What the probe saw in one trial.
#[derive(Clone, Copy)]
struct Seen {
    /// The follower's phase after its last action.
    phase: &'static str,
    /// When closing and lifting began (s; −1: never).
    t_close: f64,
    t_lift: f64,
    /// Object centre of mass at reset, world (m).
    obj0: [f64; 3],
    /// At the start of closing: object COM – palm-centre distance (m) and how far the object
    /// had been pushed in the table plane since reset (m).
    d_close: f64,
    push_close: f64,
    /// At the start of the lift: object – palm distance (m) and touch bits set (of 9).
    d_lift: f64,
    touch_lift: usize,
    /// At the start of closing: palm-body – g distance (m), hand–object and hand–table
    /// contacts, touch bits set.
    dg_close: f64,
    ho_close: usize,
    ht_close: usize,
    touch_close: usize,
    /// The object's highest rise above its reset height during the lift (m).
    rise: f64,
    /// At the last step seen: the hand geom lowest over the table and its clearance (m).
    low_geom: usize,
    low_clear: f64,
    /// The same when the closing began.
    low_geom_close: usize,
    low_clear_close: f64,
}

impl Seen {
    fn new(phase: &'static str, obj0: [f64; 3]) -> Self {
        Seen {
            phase,
            t_close: -1.0,
            t_lift: -1.0,
            obj0,
            d_close: -1.0,
            push_close: -1.0,
            d_lift: -1.0,
            touch_lift: 0,
            dg_close: -1.0,
            ho_close: 0,
            ht_close: 0,
            touch_close: 0,
            rise: 0.0,
            low_geom: 0,
            low_clear: 0.0,
            low_geom_close: 0,
            low_clear_close: -1.0,
        }
    }
}

type Phases = Arc<Mutex<BTreeMap<u64, Seen>>>;

struct Probe {
    inner: ReachFollower,
    trial: u64,
    t: f64,
    g: [f64; 3],
    phases: Phases,
    /// Print every step of the episode (`TRACE=TRIAL`).
    trace: bool,
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl Controller for Probe {
    fn name(&self) -> &str {
        "probe"
    }
    fn reset(&mut self, ctx: &EpisodeContext<'_>) -> Result<(), fastgrasp_eval::ControlError> {
        (self.trial, self.t, self.g) = (ctx.trial, 0.0, ctx.guidance.pos);
        self.inner.reset(ctx)?;
        let s = fastgrasp_eval::require_state("probe", ctx.state.as_ref())?;
        let first = Seen::new(self.inner.phase_name(), s.object_point());
        self.phases.lock().unwrap().insert(self.trial, first);
        if self.trace
            && let Some(o) = ctx.object
        {
            // Where g is against the object as simulated: its body pose and mesh.
            let d = s.data();
            let b = s.layout().body_object;
            let (p, r) = (d.xpos()[b], d.xmat()[b]);
            let world = |v: &[f64; 3]| -> [f64; 3] {
                std::array::from_fn(|i| p[i] + (0..3).map(|k| r[3 * i + k] * v[k]).sum::<f64>())
            };
            let near = o
                .vertices
                .iter()
                .map(|v| dist(world(v), self.g))
                .fold(f64::INFINITY, f64::min);
            eprintln!(
                "reset: object {} dims {:?} body {:?} com {:?}; g {:?}: nearest mesh vertex {:.1} cm",
                o.id,
                o.dims_m,
                p,
                s.object_point(),
                self.g,
                100.0 * near
            );
            // g in the object frame, validated as the synthesis validates its grasps.
            let rm = nalgebra::Matrix3::from_row_slice(&r);
            let gp = ctx.guidance;
            let go = fastgrasp_grasp::Grasp::<fastgrasp_grasp::ObjectFrame>::from_matrix(
                rm.transpose() * (nalgebra::Vector3::from(gp.pos) - nalgebra::Vector3::from(p)),
                &(rm.transpose() * fastgrasp_core::matrix_from_euler(gp.rot)),
                gp.qpos,
            );
            match fastgrasp_synth::Validator::new(o, &Default::default()) {
                Ok(mut v) => {
                    let res = v.validate(&go);
                    let dg = v.diagnose(&go);
                    eprintln!(
                        "g validated: valid {} ({:?}), penetration {:.1} mm, contacts at the grasp (if, mf, rf, th, palm) {:?}",
                        res.valid, res.fail_reason, res.penetration_mm, dg.contacts_start
                    );
                }
                Err(e) => eprintln!("g not validated: {e}"),
            }
        }
        Ok(())
    }
    fn act(
        &mut self,
        obs: &[f32],
        state: Option<&StateView<'_>>,
    ) -> Result<[f32; fastgrasp_env::ACT_DIM], fastgrasp_eval::ControlError> {
        let a = self.inner.act(obs, state)?;
        let s = fastgrasp_eval::require_state("probe", state)?;
        self.t += s.config().control.policy_dt();
        let ph = self.inner.phase_name();
        let (obj, palm) = (s.object_point(), s.palm_center());
        let mut m = self.phases.lock().unwrap();
        let e = m.entry(self.trial).or_insert(Seen::new(ph, obj));
        if ph == "closing" && e.t_close < 0.0 {
            e.t_close = self.t;
            e.d_close = dist(obj, palm);
            e.push_close = ((obj[0] - e.obj0[0]).powi(2) + (obj[1] - e.obj0[1]).powi(2)).sqrt();
            let pb = s.data().xpos()[s.layout().body_palm];
            e.dg_close = dist(pb, self.g);
            let c = s.contacts();
            (e.ho_close, e.ht_close) = (c.hand_object as usize, c.hand_table as usize);
            e.touch_close = s.touch().iter().filter(|&&b| b).count();
            (e.low_geom_close, e.low_clear_close) = s.lowest_hand_point();
        }
        if ph == "lift" {
            if e.t_lift < 0.0 {
                e.t_lift = self.t;
                e.d_lift = dist(obj, palm);
                e.touch_lift = s.touch().iter().filter(|&&b| b).count();
            }
            e.rise = e.rise.max(obj[2] - e.obj0[2]);
        }
        e.phase = ph;
        (e.low_geom, e.low_clear) = s.lowest_hand_point();
        if self.trace {
            let pb = s.data().xpos()[s.layout().body_palm];
            let c = s.contacts();
            eprintln!(
                "t {:.2} {ph:8} palm-g dz {:+.1} cm |d| {:.1} cm  low geom {} {:+.1} mm  touch {} ho {} ht {}  obj dz {:+.1} cm  base x {:.3}",
                self.t,
                100.0 * (pb[2] - self.g[2]),
                100.0 * dist(pb, self.g),
                e.low_geom,
                1000.0 * e.low_clear,
                s.touch().iter().filter(|&&b| b).count(),
                c.hand_object,
                c.hand_table,
                100.0 * (obj[2] - e.obj0[2]),
                s.base_pose()[0],
            );
        }
        Ok(a)
    }
}

struct ProbeFactory {
    params: ReachFollowerParams,
    phases: Phases,
    trace: Option<u64>,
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
            g: [0.0; 3],
            phases: self.phases.clone(),
            trace: self.trace.is_some(),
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
    let trace: Option<u64> = std::env::var("TRACE").ok().and_then(|t| t.parse().ok());
    let factory = ProbeFactory {
        params,
        phases: phases.clone(),
        trace,
    };
    let runner = TrialRunner {
        env_config: Arc::new(cfg),
        bank: bank.clone(),
        guidance,
        factory: &factory,
        point_cloud: CloudKind::Full,
        seed: 0,
        trials_per_object: per,
    };
    let n = objects.len() as u64 * per as u64;
    let trials: Vec<u64> = match trace {
        Some(t) => vec![t],
        None => (0..n).collect(),
    };
    let recs = trials
        .into_par_iter()
        .map(|t| runner.run(t))
        .collect::<fastgrasp_core::Result<Vec<_>>>()?;
    let ph = phases.lock().unwrap().clone();
    let scene = bank.scene(0)?;
    let gname = |g: usize| {
        scene
            .model
            .id_to_name(
                fastgrasp_sim::mujoco_rs::wrappers::mj_model::MjtObjBase::mjOBJ_GEOM,
                g,
            )
            .unwrap_or("?")
            .to_string()
    };
    for r in &recs {
        let e = ph
            .get(&r.trial)
            .copied()
            .unwrap_or(Seen::new("?", [0.0; 3]));
        let o = &objects[r.object];
        let detail = if r.detail.is_empty() {
            "-".to_string()
        } else {
            r.detail.replace(' ', "_")
        };
        let cm = |x: f64| if x < 0.0 { -1.0 } else { 100.0 * x };
        println!(
            "T {} {} {:.3} {} {} {detail} {} {:.2} {:.2} {:.1} {:.1} {:.1} {} {:.1} {:.1} {} {} {} {} {:.1} {} {:.1}",
            r.trial,
            o.id,
            o.dims_m[2],
            e.phase,
            r.reason,
            r.length,
            e.t_close,
            e.t_lift,
            cm(e.d_close),
            cm(e.push_close),
            cm(e.d_lift),
            e.touch_lift,
            100.0 * e.rise,
            cm(e.dg_close),
            e.ho_close,
            e.ht_close,
            e.touch_close,
            gname(e.low_geom),
            1000.0 * e.low_clear,
            gname(e.low_geom_close),
            1000.0 * e.low_clear_close
        );
    }
    Ok(())
}
