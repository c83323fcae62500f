#!/usr/bin/env python3
"""Side-by-side speed comparison: FastGrasp's Rust PPO (`fastgrasp ppo train`) against rsl_rl.

What it measures
    For each task in {pendulum, cartpole-swingup} and each thread count in {1, 2}, it trains
    from scratch `--repeats` times on each side, interleaved (Rust, Python, Rust, Python, ...),
    every run in a fresh process:
      * Rust:   `$FASTGRASP_BIN ppo train --task T --seed S --threads N --iterations K
                 --eval-episodes 0 --out TMP --json --no-progress` (its last stdout line is JSON).
      * Python: rsl_rl's `OnPolicyRunner` + `PPO` (unchanged arithmetic) on a Python `VecEnv`
                that re-implements the Rust task (same MJCF from assets/tasks/, 48 `MjData`,
                same observation, action clamp, reward terms, failure / time-out, reset noise,
                substeps and random first-episode lengths) with the hyper-parameters the Rust
                run actually used (the `config.toml` it writes: configs/ppo/<task>.toml plus
                the defaults of crates/fastgrasp-rl/src/config.rs). `torch.set_num_threads(N)`
                (and OMP/MKL_NUM_THREADS=N); the env itself steps in one Python thread.
    Reported per (task, threads), as medians over the repeats:
      * steps/s end to end  = env_steps / wall time of the training call,
      * rollout steps/s     = env_steps / collection time (acting, env stepping, GAE),
      * update steps/s      = env_steps / time in the PPO update (rsl_rl `alg.update()`),
      * final mean training return (last 100 episodes) of both sides, as a sanity check that
        both learn the same way, and ratios Rust / Python (> 1: Rust is faster).
    A Markdown table goes to stdout, the same as CSV/JSON (plus every single run) into --out;
    the last stdout line is one JSON object keyed "<task>_t<threads>".

How to run
    scripts/compare-rsl-rl.sh [--tasks pendulum,cartpole-swingup] [--threads 1,2]
                              [--iterations K] [--repeats 3] [--out runs/compare-rsl-rl]
    (the wrapper makes the pinned venv and builds the binary), or directly with a Python that has
    torch==2.15.0 rsl-rl-lib==6.1.0 mujoco==3.17.0:
    FASTGRASP_BIN=target/release/fastgrasp python scripts/compare_rsl_rl.py --repeats 1

The `--worker` mode is internal: one Python training run, printing one JSON line.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections import deque
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
TASK_NAMES = ["pendulum", "cartpole-swingup"]
# Enough iterations for a steady figure, minutes in total (pendulum 80 = its preset budget).
DEFAULT_ITERATIONS = {"pendulum": 80, "cartpole-swingup": 60}

# crates/fastgrasp-rl/src/config.rs defaults (used only when no Rust config.toml is at hand, and
# to check the one the Rust run wrote against configs/ppo/<task>.toml).
RUST_DEFAULTS = {
    "runner": {
        "num_envs": 48, "num_steps_per_env": 24, "max_iterations": 1500, "save_interval": 50,
        "empirical_normalization": True, "obs_clip": 0.0, "seed": 1, "stats_window": 100,
        "progress": True, "plot_interval": 50,
    },
    "algorithm": {
        "clip_param": 0.2, "gamma": 0.99, "lam": 0.95, "value_loss_coef": 1.0,
        "use_clipped_value_loss": True, "entropy_coef": 0.005, "learning_rate": 1e-3,
        "schedule": "adaptive", "desired_kl": 0.01, "min_lr": 1e-5, "max_lr": 1e-2,
        "num_learning_epochs": 5, "num_mini_batches": 4, "max_grad_norm": 1.0,
        "normalize_advantage": True, "adam_eps": 1e-8, "critic_warmup_iterations": 0,
        "bc_coef": 0.0, "bc_coef_decay": 1.0,
    },
    "policy": {
        "actor_hidden_dims": [512, 256, 128], "critic_hidden_dims": [512, 256, 128],
        "activation": "elu", "init_noise_std": 1.0, "log_std_scale": 1.0, "residual": [],
    },
}


def load_toml(path: Path) -> dict:
    try:
        import tomllib  # Python >= 3.11
    except ModuleNotFoundError:  # pragma: no cover
        import tomli as tomllib  # type: ignore
    with open(path, "rb") as f:
        return tomllib.load(f)


def preset_config(task: str) -> dict:
    """configs/ppo/<task>.toml over the config.rs defaults (what the CLI embeds)."""
    cfg = {k: dict(v) for k, v in RUST_DEFAULTS.items()}
    for section, values in load_toml(REPO / "configs" / "ppo" / f"{task}.toml").items():
        cfg[section].update(values)
    return cfg


# --------------------------------------------------------------------------------------------
# Python side: the tasks (mirrors of crates/fastgrasp-tasks/src/{pendulum,cartpole_swingup}.rs,
# default parameters) and the rsl_rl run.
# --------------------------------------------------------------------------------------------


class PendulumSpec:
    """crates/fastgrasp-tasks/src/pendulum.rs with `PendulumParams::default()`."""

    name = "pendulum"
    xml = "assets/tasks/pendulum.xml"
    obs_dim, act_dim, frame_skip, max_steps = 4, 1, 2, 200
    init_noise, max_angle, max_cart, action_weight = 0.05, 0.2, 0.95, 0.01

    def reset(self, d, rng):
        n = self.init_noise
        d.qpos[:] = rng.uniform(-n, n, d.qpos.shape)
        d.qvel[:] = rng.uniform(-n, n, d.qvel.shape)

    def observe(self, np, q, v):  # [x, θ, ẋ, θ̇], f64 → f32
        return np.stack([q[:, 0], q[:, 1], v[:, 0], v[:, 1]], axis=1).astype(np.float32)

    def reward(self, np, q, v, a):  # alive + action; `a` is the clamped f32 action
        alive = np.ones(q.shape[0])
        action = -self.action_weight * a[:, 0].astype(np.float64) ** 2
        return alive + action

    def failure(self, np, q, v):  # "fell" or "off_rail"
        return (np.abs(q[:, 1]) > self.max_angle) | (np.abs(q[:, 0]) > self.max_cart)


class CartpoleSwingupSpec:
    """crates/fastgrasp-tasks/src/cartpole_swingup.rs with `CartpoleSwingupParams::default()`."""

    name = "cartpole-swingup"
    xml = "assets/tasks/cartpole_swingup.xml"
    obs_dim, act_dim, frame_skip, max_steps = 5, 1, 2, 500
    init_noise, centered_weight, ang_vel_weight, action_weight = 0.05, 0.05, 0.005, 0.01

    def reset(self, d, rng):
        n = self.init_noise
        d.qpos[0] = rng.uniform(-n, n)
        d.qpos[1] = math.pi + rng.uniform(-n, n)
        d.qvel[:] = rng.uniform(-n, n, d.qvel.shape)

    def observe(self, np, q, v):  # [x, cos θ, sin θ, ẋ, θ̇]; cos/sin in f64, then f32
        return np.stack(
            [q[:, 0], np.cos(q[:, 1]), np.sin(q[:, 1]), v[:, 0], v[:, 1]], axis=1
        ).astype(np.float32)

    def reward(self, np, q, v, a):  # upright + centered + ang_vel + action, summed in that order
        upright = 0.5 * (1.0 + np.cos(q[:, 1]))
        centered = -self.centered_weight * q[:, 0] * q[:, 0]
        ang_vel = -self.ang_vel_weight * v[:, 1] * v[:, 1]
        action = -self.action_weight * a[:, 0].astype(np.float64) ** 2
        return upright + centered + ang_vel + action

    def failure(self, np, q, v):  # time-out only
        return np.zeros(q.shape[0], dtype=bool)


SPECS = {"pendulum": PendulumSpec, "cartpole-swingup": CartpoleSwingupSpec}


def python_worker(task: str, threads: int, iterations: int, seed: int, config_path: Path) -> dict:
    """One rsl_rl training run in this process; returns the figures (Rust's JSON keys)."""
    import numpy as np
    import torch

    torch.set_num_threads(threads)
    import mujoco
    import rsl_rl
    from importlib.metadata import version
    from rsl_rl.algorithms import PPO
    from rsl_rl.env import VecEnv
    from rsl_rl.runners import OnPolicyRunner
    from tensordict import TensorDict

    cfg = load_toml(config_path)
    r, alg, pol = cfg["runner"], cfg["algorithm"], cfg["policy"]
    spec = SPECS[task]()
    num_envs = int(r["num_envs"])
    torch.manual_seed(seed)

    class MujocoTaskVecEnv(VecEnv):
        """`fastgrasp_tasks::TaskVecEnv` in Python: one MjModel, one MjData per env, stepped in
        env order. Time-outs use `episode_length_buf` (which rsl_rl's `init_at_random_ep_len`
        randomises: first episodes last U{1..max_steps} steps, as `with_random_start`)."""

        def __init__(self):
            self.model = mujoco.MjModel.from_xml_path(str(REPO / spec.xml))
            assert self.model.nu == spec.act_dim
            self.num_envs, self.num_actions = num_envs, spec.act_dim
            self.max_episode_length = spec.max_steps
            self.episode_length_buf = torch.zeros(num_envs, dtype=torch.long)
            self.device, self.cfg = "cpu", {}
            self.datas = [mujoco.MjData(self.model) for _ in range(num_envs)]
            self.rngs = [np.random.default_rng([seed, i]) for i in range(num_envs)]
            self.qpos = np.zeros((num_envs, self.model.nq))
            self.qvel = np.zeros((num_envs, self.model.nv))
            self.ep_ret = np.zeros(num_envs)
            window = int(r["stats_window"])
            self.returns, self.lengths = deque(maxlen=window), deque(maxlen=window)
            self.ep_steps = np.zeros(num_envs, dtype=np.int64)
            self.episodes = self.diverged = 0
            self.env_s = 0.0
            for i in range(num_envs):
                self._reset(i)
            self.obs = TensorDict(
                {"policy": torch.from_numpy(spec.observe(np, self.qpos, self.qvel))},
                batch_size=[num_envs],
            )

        def _reset(self, i):
            d = self.datas[i]
            mujoco.mj_resetData(self.model, d)
            spec.reset(d, self.rngs[i])
            mujoco.mj_forward(self.model, d)
            self.qpos[i], self.qvel[i] = d.qpos, d.qvel
            self.ep_ret[i], self.ep_steps[i] = 0.0, 0

        def get_observations(self):
            return self.obs

        def step(self, actions):
            t0 = time.perf_counter()
            a = actions.detach().cpu().numpy().astype(np.float32).reshape(num_envs, -1)
            a = np.where(np.isfinite(a), np.clip(a, -1.0, 1.0), 0.0).astype(np.float32)
            a64 = a.astype(np.float64)
            m, q, v = self.model, self.qpos, self.qvel
            for i, d in enumerate(self.datas):
                d.ctrl[:] = a64[i]
                mujoco.mj_step(m, d, nstep=spec.frame_skip)
                q[i], v[i] = d.qpos, d.qvel
            reward = spec.reward(np, q, v, a)
            self.ep_ret += reward
            self.ep_steps += 1
            unstable = ~(np.isfinite(q).all(axis=1) & np.isfinite(v).all(axis=1))
            terminated = unstable | spec.failure(np, q, v)
            buf = self.episode_length_buf.numpy()
            buf += 1
            truncated = ~terminated & (buf >= self.max_episode_length)
            done = terminated | truncated
            for i in np.flatnonzero(done):
                self.returns.append(float(self.ep_ret[i]))
                self.lengths.append(int(self.ep_steps[i]))
                self.episodes += 1
                self.diverged += int(unstable[i])
                self._reset(i)
                buf[i] = 0
            obs = spec.observe(np, q, v)  # q, v of reset envs already hold their new state
            self.obs = TensorDict({"policy": torch.from_numpy(obs)}, batch_size=[num_envs])
            extras = {"time_outs": torch.from_numpy(truncated)}
            out = (
                self.obs,
                torch.from_numpy(reward.astype(np.float32)),
                torch.from_numpy(done.astype(np.int64)),
                extras,
            )
            self.env_s += time.perf_counter() - t0
            return out

    class BoundedLrPPO(PPO):
        """rsl_rl's PPO with the adaptive schedule's bounds taken from the config: rsl_rl 6.1
        hard-codes [1e-5, 1e-2]; the setter clamps into [min_lr, max_lr], which is exactly
        FastGrasp's `adapt_learning_rate`. Nothing else is changed."""

        def __init__(self, *a, min_lr: float = 1e-5, max_lr: float = 1e-2, **kw):
            self._min_lr, self._max_lr = min_lr, max_lr
            super().__init__(*a, **kw)

        @property
        def learning_rate(self) -> float:
            return self._lr

        @learning_rate.setter
        def learning_rate(self, lr: float) -> None:
            self._lr = min(max(lr, self._min_lr), self._max_lr)

    env = MujocoTaskVecEnv()
    max_grad_norm = float(alg["max_grad_norm"])
    train_cfg = {
        "num_steps_per_env": int(r["num_steps_per_env"]),
        "save_interval": 10**9,  # log_dir=None: rsl_rl writes no checkpoints or logs
        "check_for_nan": True,
        "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
        "algorithm": {
            "class_name": BoundedLrPPO,
            "num_learning_epochs": int(alg["num_learning_epochs"]),
            "num_mini_batches": int(alg["num_mini_batches"]),
            "clip_param": float(alg["clip_param"]),
            "gamma": float(alg["gamma"]),
            "lam": float(alg["lam"]),
            "value_loss_coef": float(alg["value_loss_coef"]),
            "entropy_coef": float(alg["entropy_coef"]),
            "learning_rate": float(alg["learning_rate"]),
            "max_grad_norm": max_grad_norm if max_grad_norm > 0 else float("inf"),
            "optimizer": "adam",
            "use_clipped_value_loss": bool(alg["use_clipped_value_loss"]),
            "schedule": str(alg["schedule"]),
            "desired_kl": float(alg["desired_kl"]),
            "normalize_advantage_per_mini_batch": False,  # whole-rollout, as FastGrasp
            "min_lr": float(alg["min_lr"]),
            "max_lr": float(alg["max_lr"]),
        },
        "actor": {
            "class_name": "MLPModel",
            "hidden_dims": list(pol["actor_hidden_dims"]),
            "activation": str(pol["activation"]),
            "obs_normalization": bool(r["empirical_normalization"]),
            # state-independent std learned as log σ, as FastGrasp's `log_std`
            "distribution_cfg": {
                "class_name": "GaussianDistribution",
                "init_std": float(pol["init_noise_std"]),
                "std_type": "log",
            },
        },
        "critic": {
            "class_name": "MLPModel",
            "hidden_dims": list(pol["critic_hidden_dims"]),
            "activation": str(pol["activation"]),
            "obs_normalization": bool(r["empirical_normalization"]),
        },
    }
    runner = OnPolicyRunner(env, train_cfg, log_dir=None, device="cpu")

    # Timing: rsl_rl measures collect_time and learn_time (compute_returns + update) per
    # iteration and hands them to its logger; alg.update() is timed on its own, so that the
    # split matches FastGrasp's (rollout = acting + env + GAE, update = the PPO epochs).
    times = {"collect": 0.0, "learn": 0.0, "update": 0.0}
    log_orig, update_orig = runner.logger.log, runner.alg.update

    def log_timed(*a, **kw):
        times["collect"] += kw["collect_time"]
        times["learn"] += kw["learn_time"]
        return log_orig(*a, **kw)

    def update_timed():
        t = time.perf_counter()
        out = update_orig()
        times["update"] += time.perf_counter() - t
        return out

    runner.logger.log, runner.alg.update = log_timed, update_timed
    curve = []  # (iteration, mean return of the last episodes, learning rate, action std)

    def record(runner, it, loss_dict, stats_dict):
        ret = statistics.fmean(env.returns) if env.returns else None
        curve.append([it + 1, ret, stats_dict["Optimizer/learning_rate"], stats_dict["Model/mean_policy_std"]])

    runner.iteration_callbacks.append(record)
    t0 = time.perf_counter()
    runner.learn(iterations, init_at_random_ep_len=True)
    wall = time.perf_counter() - t0
    steps = iterations * num_envs * int(r["num_steps_per_env"])
    rollout_s = times["collect"] + times["learn"] - times["update"]
    actor = runner.alg.actor
    log_std = actor.distribution.log_std_param.detach()
    return {
        "ok": True,
        "side": "python",
        "task": task,
        "seed": seed,
        "threads": threads,
        "torch_threads": torch.get_num_threads(),
        "iterations": iterations,
        "env_steps": steps,
        "final_mean_return": statistics.fmean(env.returns) if env.returns else None,
        "final_mean_length": statistics.fmean(env.lengths) if env.lengths else None,
        "episodes": env.episodes,
        "diverged_episodes": env.diverged,
        "wall_s": wall,
        "rollout_s": rollout_s,
        "env_s": env.env_s,
        "update_s": times["update"],
        "steps_per_s": steps / wall,
        "rollout_steps_per_s": steps / rollout_s,
        "update_steps_per_s": steps / times["update"],
        "learning_rate": runner.alg.learning_rate,
        "action_std": float(log_std.exp().mean()),
        "curve": curve,
        "versions": {
            "python": platform.python_version(),
            "torch": torch.__version__,
            "rsl_rl": version("rsl-rl-lib"),
            "mujoco": mujoco.__version__,
            "numpy": np.__version__,
        },
        "rsl_rl_path": str(Path(rsl_rl.__file__).parent),
    }


# --------------------------------------------------------------------------------------------
# Orchestration
# --------------------------------------------------------------------------------------------

# FastGrasp behaviour that rsl_rl 6.1 has no switch for: the value it must have here.
RSL_RL_FIXED = {
    ("runner", "obs_clip"): 0.0,
    ("algorithm", "normalize_advantage"): True,
    ("algorithm", "adam_eps"): 1e-8,
    ("algorithm", "critic_warmup_iterations"): 0,
    ("algorithm", "bc_coef"): 0.0,
    ("policy", "log_std_scale"): 1.0,
}


def check_config(task: str, cfg: dict) -> list[str]:
    """Differences between the Rust run's config and the preset, and settings rsl_rl lacks."""
    notes = []
    preset = preset_config(task)
    for section, values in preset.items():
        for k, v in values.items():
            if k in ("progress", "max_iterations"):
                continue
            got = cfg.get(section, {}).get(k, [] if k == "residual" else None)
            if got != v:
                notes.append(f"{task}: Rust ran {section}.{k} = {got!r}, configs/ppo says {v!r}")
    for (section, k), want in RSL_RL_FIXED.items():
        got = cfg.get(section, {}).get(k)
        if got != want:
            notes.append(f"{task}: {section}.{k} = {got!r} has no rsl_rl equivalent (rsl_rl: {want!r})")
    if cfg.get("policy", {}).get("residual"):
        notes.append(f"{task}: policy.residual heads have no rsl_rl equivalent")
    return notes


def rust_curve(metrics: Path) -> list:
    """(iteration, mean return, learning rate, action std) per iteration from metrics.csv."""
    def num(x):
        try:
            v = float(x)
        except (TypeError, ValueError):
            return None
        return v if math.isfinite(v) else None

    with open(metrics, newline="") as f:
        return [[int(float(row["iteration"])), num(row.get("charts/episodic_return")),
                 num(row.get("charts/learning_rate")), num(row.get("charts/action_std"))]
                for row in csv.DictReader(f)]


def run_rust(bin_path: str, task: str, threads: int, iterations: int, seed: int, timeout: float, keep_cfg: Path):
    env = dict(os.environ)
    lib = str(REPO / ".mujoco" / "lib")
    env["LD_LIBRARY_PATH"] = lib + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    with tempfile.TemporaryDirectory(prefix="fg-compare-") as tmp:
        cmd = [
            bin_path, "ppo", "train", "--task", task, "--seed", str(seed), "--threads", str(threads),
            "--iterations", str(iterations), "--eval-episodes", "0", "--out", tmp, "--json", "--no-progress",
        ]
        p = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout)
        if p.returncode != 0:
            raise RuntimeError(f"Rust run failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr[-4000:]}")
        res = json.loads(p.stdout.strip().splitlines()[-1])
        res["curve"] = rust_curve(Path(tmp) / "metrics.csv")
        keep_cfg.parent.mkdir(parents=True, exist_ok=True)
        keep_cfg.write_bytes((Path(tmp) / "config.toml").read_bytes())
    res["side"] = "rust"
    return res


def run_python(python: str, task: str, threads: int, iterations: int, seed: int, timeout: float, cfg_path: Path):
    env = dict(os.environ)
    for k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        env[k] = str(threads)
    cmd = [
        python, str(Path(__file__).resolve()), "--worker", "--task", task, "--threads", str(threads),
        "--iterations", str(iterations), "--seed", str(seed), "--config", str(cfg_path),
    ]
    p = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"Python run failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr[-4000:]}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def med(runs: list[dict], key) -> float | None:
    vals = [key(r) for r in runs]
    vals = [v for v in vals if v is not None and math.isfinite(v)]
    return statistics.median(vals) if vals else None


def ratio(a, b):
    return a / b if a is not None and b else None


def summarise(task: str, threads: int, rust: list[dict], py: list[dict]) -> dict:
    def sps(field):
        return lambda r: r["env_steps"] / r[field] if r.get(field) else None

    s = {"task": task, "threads": threads, "repeats": len(rust), "iterations": rust[0]["iterations"],
         "env_steps": rust[0]["env_steps"]}
    for side, runs in (("rust", rust), ("python", py)):
        s[f"{side}_steps_per_s"] = med(runs, sps("wall_s"))
        s[f"{side}_rollout_steps_per_s"] = med(runs, sps("rollout_s"))
        s[f"{side}_update_steps_per_s"] = med(runs, sps("update_s"))
        s[f"{side}_env_steps_per_s"] = med(runs, sps("env_s"))
        s[f"{side}_wall_s"] = med(runs, lambda r: r["wall_s"])
        s[f"{side}_final_mean_return"] = med(runs, lambda r: r["final_mean_return"])
    s["ratio"] = ratio(s["rust_steps_per_s"], s["python_steps_per_s"])
    s["rollout_ratio"] = ratio(s["rust_rollout_steps_per_s"], s["python_rollout_steps_per_s"])
    s["update_ratio"] = ratio(s["rust_update_steps_per_s"], s["python_update_steps_per_s"])
    s["env_ratio"] = ratio(s["rust_env_steps_per_s"], s["python_env_steps_per_s"])
    # Time the Rust call spends outside rollout and update (checkpoints, metrics.csv, plot).
    s["rust_other_s"] = med(rust, lambda r: r["wall_s"] - r["rollout_s"] - r["update_s"])
    return s


def fmt(x, digits=0):
    if x is None:
        return "-"
    return f"{x:,.{digits}f}".replace(",", " ")


def markdown(rows: list[dict]) -> str:
    head = ("| task | threads | Rust steps/s | Python steps/s | ratio | Rust rollout steps/s | "
            "Python rollout steps/s | ratio | Rust update steps/s | Python update steps/s | ratio | "
            "Rust return | Python return |")
    lines = [head, "|" + "---|" * 13]
    for s in rows:
        lines.append(
            f"| {s['task']} | {s['threads']} | {fmt(s['rust_steps_per_s'])} | {fmt(s['python_steps_per_s'])} | "
            f"{fmt(s['ratio'], 2)} | {fmt(s['rust_rollout_steps_per_s'])} | {fmt(s['python_rollout_steps_per_s'])} | "
            f"{fmt(s['rollout_ratio'], 2)} | {fmt(s['rust_update_steps_per_s'])} | "
            f"{fmt(s['python_update_steps_per_s'])} | {fmt(s['update_ratio'], 2)} | "
            f"{fmt(s['rust_final_mean_return'], 1)} | {fmt(s['python_final_mean_return'], 1)} |"
        )
    return "\n".join(lines)


def git_rev() -> str | None:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True,
                             text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO,
                               capture_output=True, text=True).stdout.strip()
        return rev + ("-dirty" if dirty else "")
    except Exception:
        return None


def csv_list(s: str, kind=str) -> list:
    return [kind(x) for x in s.split(",") if x.strip()]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tasks", default=",".join(TASK_NAMES), help="comma-separated (default: both)")
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts (default 1,2)")
    ap.add_argument("--iterations", type=int, default=None,
                    help="PPO iterations per run, both tasks (default: pendulum 80, cartpole-swingup 60)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per side and setting (default 3)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=REPO / "runs" / "compare-rsl-rl")
    ap.add_argument("--bin", default=os.environ.get("FASTGRASP_BIN", str(REPO / "target" / "release" / "fastgrasp")),
                    help="fastgrasp binary (default: $FASTGRASP_BIN or target/release/fastgrasp)")
    ap.add_argument("--python", default=sys.executable, help="interpreter for the rsl_rl runs")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds per single run")
    # internal: one Python run
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--task", help=argparse.SUPPRESS)
    ap.add_argument("--config", type=Path, help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.worker:
        threads = int(args.threads)
        res = python_worker(args.task, threads, args.iterations, args.seed, args.config)
        print(json.dumps(res))
        return 0

    tasks = csv_list(args.tasks)
    threads = csv_list(args.threads, int)
    for t in tasks:
        if t not in SPECS:
            ap.error(f"unknown task {t!r}; known: {', '.join(TASK_NAMES)}")
    if args.repeats < 1 or any(n < 1 for n in threads):
        ap.error("--repeats and --threads must be >= 1")
    if not os.access(args.bin, os.X_OK):
        ap.error(f"fastgrasp binary {args.bin} not found (build it or set FASTGRASP_BIN)")
    out: Path = args.out if args.out.is_absolute() else Path.cwd() / args.out
    out.mkdir(parents=True, exist_ok=True)

    total = len(tasks) * len(threads) * args.repeats * 2
    done = 0
    runs, rows, notes = [], [], []
    started = time.time()
    for task in tasks:
        iters = args.iterations or DEFAULT_ITERATIONS[task]
        cfg_path = out / "configs" / f"{task}.toml"  # the config the Rust run wrote
        for n in threads:
            rust, py = [], []
            for rep in range(args.repeats):
                for side in ("rust", "python"):
                    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
                    if side == "rust":
                        res = run_rust(args.bin, task, n, iters, args.seed, args.timeout, cfg_path)
                        if rep == 0 and n == threads[0]:
                            notes += check_config(task, load_toml(cfg_path))
                        rust.append(res)
                    else:
                        res = run_python(args.python, task, n, iters, args.seed, args.timeout, cfg_path)
                        py.append(res)
                    res["repeat"] = rep
                    res["loadavg_1min_before"] = load  # the host's noise: other work running
                    runs.append(res)
                    done += 1
                    ret = res.get("final_mean_return")
                    print(f"[{done}/{total}] {side:6s} {task} threads={n} repeat={rep}: "
                          f"{res['steps_per_s']:.0f} steps/s (rollout {res['rollout_s']:.2f} s, "
                          f"update {res['update_s']:.2f} s, wall {res['wall_s']:.2f} s), "
                          f"return {'-' if ret is None else f'{ret:.1f}'}; load before {'-' if load is None else f'{load:.1f}'}",
                          file=sys.stderr, flush=True)
            rows.append(summarise(task, n, rust, py))

    table = markdown(rows)
    for note in notes:
        print(f"note: {note}", file=sys.stderr)
    print(table)

    summary_keys = list(rows[0].keys())
    with open(out / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=summary_keys)
        w.writeheader()
        w.writerows(rows)
    run_keys = ["side", "task", "threads", "repeat", "iterations", "env_steps", "steps_per_s", "wall_s",
                "rollout_s", "env_s", "update_s", "final_mean_return", "final_mean_length", "episodes",
                "diverged_episodes", "learning_rate", "loadavg_1min_before"]
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=run_keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(runs)
    (out / "table.md").write_text(table + "\n")
    figures = {f"{s['task'].replace('-', '_')}_t{s['threads']}": s for s in rows}
    py_versions = next((r.get("versions") for r in runs if r["side"] == "python"), None)
    meta = {
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "duration_s": time.time() - started,
        "git": git_rev(),
        "fastgrasp_bin": args.bin,
        "python": args.python,
        "versions": py_versions,
        "host": {"machine": platform.machine(), "cpus": os.cpu_count(),
                 "loadavg_end": os.getloadavg() if hasattr(os, "getloadavg") else None},
        "args": {"tasks": tasks, "threads": threads, "iterations": args.iterations,
                 "repeats": args.repeats, "seed": args.seed},
        "notes": notes,
    }
    (out / "results.json").write_text(json.dumps({"meta": meta, "figures": figures, "runs": runs}, indent=2) + "\n")
    print(f"wrote {out}/results.csv, runs.csv, results.json, table.md", file=sys.stderr)
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
