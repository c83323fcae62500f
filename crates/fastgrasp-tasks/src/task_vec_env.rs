//! [`TaskVecEnv`]: N copies of a [`Task`] stepped with rayon behind `fastgrasp_core::VecEnv`.
//!
//! One shared `MjModel`, one `MjData` and one ChaCha8 reset stream per env
//! (`seeded_rng(seed, SeedStream::Reset, env)`); every env only touches its own state, so
//! results are bitwise identical whatever the rayon thread count.

use crate::task::{Data, Task};
use fastgrasp_core::{EpisodeInfo, Error, Result, SeedStream, StepOut, VecEnv, seeded_rng};
use mujoco_rs::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;

/// One env: its simulation data, reset stream and running episode counters.
struct Slot {
    data: Data,
    rng: ChaCha8Rng,
    steps: u32,
    /// Policy steps after which this episode is truncated (`max_steps`, or a random
    /// shorter first episode with [`TaskVecEnv::with_random_start`]).
    limit: u32,
    ret: f64,
    term_sums: Vec<f64>,
}

/// What one env reports from one step (gathered in env order).
struct SlotStep {
    reward: f32,
    terminated: bool,
    truncated: bool,
    episode: Option<EpisodeInfo>,
}

/// A batch of `num_envs` copies of task `T`.
pub struct TaskVecEnv<T: Task> {
    task: T,
    model: Arc<MjModel>,
    slots: Vec<Slot>,
    /// Rayon chunk size: envs per work item.
    min_len: usize,
    /// First episodes after `reset` end at a random step in [1, max_steps].
    random_start: bool,
}

impl<T: Task> TaskVecEnv<T> {
    /// Compile the task's MJCF and make `num_envs` envs (not yet reset: call `reset`).
    pub fn new(task: T, num_envs: usize) -> Result<Self> {
        if num_envs == 0 {
            return Err(Error::config("num_envs", "must be at least 1"));
        }
        let model = MjModel::from_xml_string(task.xml()).map_err(|e| Error::Model {
            name: task.name().into(),
            msg: format!("{e:?}"),
        })?;
        if model.ffi().nu as usize != task.act_dim() {
            return Err(Error::Model {
                name: task.name().into(),
                msg: format!(
                    "{} actuators but act_dim {}",
                    model.ffi().nu,
                    task.act_dim()
                ),
            });
        }
        let model = Arc::new(model);
        let nterms = task.reward_term_names().len();
        let slots = (0..num_envs)
            .map(|i| Slot {
                data: MjData::new(model.clone()),
                rng: seeded_rng(0, SeedStream::Reset, i as u64),
                steps: 0,
                limit: task.max_steps(),
                ret: 0.0,
                term_sums: vec![0.0; nterms],
            })
            .collect();
        Ok(TaskVecEnv {
            task,
            model,
            slots,
            min_len: 4,
            random_start: false,
        })
    }

    /// Truncate each env's first episode after `reset` at a random length in
    /// [1, max_steps] drawn from its reset stream, so that a batch of envs covers every
    /// phase of an episode instead of marching in lockstep (rsl_rl / Isaac Lab
    /// `init_at_random_ep_len`). Use for training, not for evaluation.
    pub fn with_random_start(mut self, on: bool) -> Self {
        self.random_start = on;
        self
    }

    /// The task.
    pub fn task(&self) -> &T {
        &self.task
    }

    /// The shared model.
    pub fn model(&self) -> &MjModel {
        &self.model
    }
}

fn reset_slot<T: Task>(task: &T, slot: &mut Slot, obs: &mut [f32]) {
    slot.data.reset();
    task.reset(&mut slot.data, &mut slot.rng);
    slot.data.forward();
    slot.steps = 0;
    slot.limit = task.max_steps();
    slot.ret = 0.0;
    slot.term_sums.iter_mut().for_each(|s| *s = 0.0);
    task.observe(&slot.data, obs);
}

fn step_slot<T: Task>(
    task: &T,
    env: usize,
    slot: &mut Slot,
    action: &[f32],
    obs: &mut [f32],
    terminal_obs: &mut [f32],
    terms: &mut [f64],
) -> SlotStep {
    // Validate before MuJoCo sees it: non-finite → 0, then clamp to the [-1, 1] contract.
    let clamped: Vec<f32> = action
        .iter()
        .map(|&a| {
            if a.is_finite() {
                a.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        })
        .collect();
    for (c, &a) in slot.data.ctrl_mut().iter_mut().zip(&clamped) {
        *c = a as f64;
    }
    for _ in 0..task.frame_skip() {
        slot.data.step();
    }
    task.reward(&slot.data, &clamped, terms);
    let reward: f64 = terms.iter().sum();
    slot.steps += 1;
    slot.ret += reward;
    for (s, t) in slot.term_sums.iter_mut().zip(terms.iter()) {
        *s += t;
    }
    let unstable = slot
        .data
        .qpos()
        .iter()
        .chain(slot.data.qvel())
        .any(|x| !x.is_finite());
    let failure = if unstable {
        Some(fastgrasp_core::DIVERGED)
    } else {
        task.failure(&slot.data)
    };
    let terminated = failure.is_some();
    let truncated = !terminated && slot.steps >= slot.limit;
    task.observe(&slot.data, terminal_obs);
    let episode = if terminated || truncated {
        let info = EpisodeInfo {
            env,
            length: slot.steps,
            ret: slot.ret,
            success: truncated,
            reason: failure.unwrap_or("time_limit").to_string(),
            term_sums: slot.term_sums.clone(),
            ..Default::default()
        };
        reset_slot(task, slot, obs);
        Some(info)
    } else {
        obs.copy_from_slice(terminal_obs);
        None
    };
    SlotStep {
        reward: reward as f32,
        terminated,
        truncated,
        episode,
    }
}

impl<T: Task> VecEnv for TaskVecEnv<T> {
    fn num_envs(&self) -> usize {
        self.slots.len()
    }
    fn obs_dim(&self) -> usize {
        self.task.obs_dim()
    }
    fn act_dim(&self) -> usize {
        self.task.act_dim()
    }
    fn dt(&self) -> f64 {
        self.model.opt().timestep * self.task.frame_skip() as f64
    }
    fn reset(&mut self, seed: u64, obs: &mut [f32], _critic_obs: &mut [f32]) {
        let d = self.task.obs_dim();
        assert_eq!(
            obs.len(),
            self.slots.len() * d,
            "obs buffer must be num_envs·obs_dim"
        );
        let (task, random_start) = (&self.task, self.random_start);
        self.slots
            .par_iter_mut()
            .zip(obs.par_chunks_mut(d))
            .enumerate()
            .with_min_len(self.min_len)
            .for_each(|(i, (slot, o))| {
                slot.rng = seeded_rng(seed, SeedStream::Reset, i as u64);
                reset_slot(task, slot, o);
                if random_start {
                    slot.limit = slot.rng.random_range(1..=task.max_steps());
                }
            });
    }
    fn step(&mut self, actions: &[f32], out: &mut StepOut) {
        let (n, d, a) = (self.slots.len(), self.task.obs_dim(), self.task.act_dim());
        assert_eq!(actions.len(), n * a, "actions must be num_envs·act_dim");
        out.obs.resize(n * d, 0.0);
        out.terminal_obs.resize(n * d, 0.0);
        let task = &self.task;
        let nterms = task.reward_term_names().len();
        let results: Vec<SlotStep> = self
            .slots
            .par_iter_mut()
            .zip(actions.par_chunks(a))
            .zip(out.obs.par_chunks_mut(d))
            .zip(out.terminal_obs.par_chunks_mut(d))
            .enumerate()
            .with_min_len(self.min_len)
            .map(|(i, (((slot, act), o), to))| {
                let mut terms = vec![0.0; nterms];
                step_slot(task, i, slot, act, o, to, &mut terms)
            })
            .collect();
        out.reward.resize(n, 0.0);
        out.terminated.resize(n, false);
        out.truncated.resize(n, false);
        out.episodes.clear();
        for (i, r) in results.into_iter().enumerate() {
            out.reward[i] = r.reward;
            out.terminated[i] = r.terminated;
            out.truncated[i] = r.truncated;
            if let Some(e) = r.episode {
                out.episodes.push(e);
            }
        }
    }
    fn reward_term_names(&self) -> Vec<String> {
        self.task
            .reward_term_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }
    fn save_state(&self) -> Option<Vec<u8>> {
        let mut w = Vec::new();
        w.extend_from_slice(STATE_MAGIC);
        put_u64(&mut w, self.slots.len() as u64);
        for s in &self.slots {
            for x in s
                .data
                .qpos()
                .iter()
                .chain(s.data.qvel())
                .chain(s.data.qacc_warmstart())
            {
                put_f64(&mut w, *x);
            }
            put_f64(&mut w, s.data.time());
            w.extend_from_slice(&s.rng.get_seed());
            put_u64(&mut w, s.rng.get_stream());
            w.extend_from_slice(&s.rng.get_word_pos().to_le_bytes());
            put_u64(&mut w, s.steps as u64 | (s.limit as u64) << 32);
            put_f64(&mut w, s.ret);
            for x in &s.term_sums {
                put_f64(&mut w, *x);
            }
        }
        Some(w)
    }
    fn load_state(&mut self, state: &[u8]) -> Result<()> {
        let bad = |m: &str| Error::Other(format!("{} env state: {m}", self.task.name()));
        let mut r = Reader { buf: state, pos: 0 };
        if r.take(STATE_MAGIC.len()).ok_or_else(|| bad("truncated"))? != STATE_MAGIC {
            return Err(bad("not a TaskVecEnv state"));
        }
        let n = r.u64().ok_or_else(|| bad("truncated"))? as usize;
        if n != self.slots.len() {
            return Err(bad(&format!(
                "state has {n} envs, this batch {}",
                self.slots.len()
            )));
        }
        let mut decoded = Vec::with_capacity(n);
        let (nq, nv) = (self.model.ffi().nq as usize, self.model.ffi().nv as usize);
        let nterms = self.task.reward_term_names().len();
        for _ in 0..n {
            let vals: Option<Vec<f64>> = (0..nq + 2 * nv + 1).map(|_| r.f64()).collect();
            let vals = vals.ok_or_else(|| bad("truncated"))?;
            let seed: [u8; 32] = r
                .take(32)
                .ok_or_else(|| bad("truncated"))?
                .try_into()
                .unwrap();
            let stream = r.u64().ok_or_else(|| bad("truncated"))?;
            let word: [u8; 16] = r
                .take(16)
                .ok_or_else(|| bad("truncated"))?
                .try_into()
                .unwrap();
            let steps = r.u64().ok_or_else(|| bad("truncated"))?;
            let ret = r.f64().ok_or_else(|| bad("truncated"))?;
            let sums: Option<Vec<f64>> = (0..nterms).map(|_| r.f64()).collect();
            let sums = sums.ok_or_else(|| bad("truncated"))?;
            if vals.iter().chain(&sums).any(|x| !x.is_finite()) {
                return Err(bad("non-finite values"));
            }
            decoded.push((
                vals,
                seed,
                stream,
                u128::from_le_bytes(word),
                steps,
                ret,
                sums,
            ));
        }
        if r.pos != state.len() {
            return Err(bad("trailing bytes"));
        }
        for (slot, (vals, seed, stream, word, steps, ret, sums)) in
            self.slots.iter_mut().zip(decoded)
        {
            slot.data.reset();
            slot.data.qpos_mut().copy_from_slice(&vals[..nq]);
            slot.data.qvel_mut().copy_from_slice(&vals[nq..nq + nv]);
            slot.data
                .qacc_warmstart_mut()
                .copy_from_slice(&vals[nq + nv..nq + 2 * nv]);
            slot.data.set_time(vals[nq + 2 * nv]);
            slot.data.forward();
            let mut rng = ChaCha8Rng::from_seed(seed);
            rng.set_stream(stream);
            rng.set_word_pos(word);
            slot.rng = rng;
            slot.steps = steps as u32;
            slot.limit = (steps >> 32) as u32;
            slot.ret = ret;
            slot.term_sums = sums;
        }
        Ok(())
    }
}

const STATE_MAGIC: &[u8; 8] = b"FGTASK02";

fn put_u64(w: &mut Vec<u8>, x: u64) {
    w.extend_from_slice(&x.to_le_bytes());
}
fn put_f64(w: &mut Vec<u8>, x: f64) {
    w.extend_from_slice(&x.to_le_bytes());
}

/// Little-endian cursor over a state buffer.
struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, k: usize) -> Option<&'a [u8]> {
        let s = self.buf.get(self.pos..self.pos + k)?;
        self.pos += k;
        Some(s)
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
}
