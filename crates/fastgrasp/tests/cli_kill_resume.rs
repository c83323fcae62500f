//! Kill and resume (issue 25): `fastgrasp synth` killed with SIGKILL while it runs (after its
//! first shard is on disk, before the manifest), then started again with the same command,
//! finishes with exactly the shard files of an uninterrupted run (byte-identical) and says how
//! many objects it took from the existing shards; `fastgrasp eval` killed after its first
//! checkpoint resumes to the same trial records; `fastgrasp ppo train` killed after a
//! checkpoint and resumed ends with the uninterrupted run's weights and runner state and logs
//! the same losses after the kill (which the restored Adam moments drive), bit for bit; `fastgrasp train` (whose env keeps no episode state in its
//! checkpoints) resumes to the preset's iteration count, says in its JSON that it resumed
//! inexactly, and keeps the iterations before the kill exactly as the uninterrupted run logged
//! them.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A small synthesis: the 4 primitives, 6 proposals each, short optimisation and tests.
const TINY: &str = "[optimizer]\niterations = 100\n\n[validation]\nsettle_s = 0.1\nhold_s = 0.3\n\n[dataset]\nmax_rounds = 1\ncloud_points = 64\n";

fn synth(cfg: &Path, out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fastgrasp"));
    c.args([
        "synth",
        "--objects",
        "primitives",
        "--grasps-per-object",
        "6",
    ])
    .arg("--config")
    .arg(cfg)
    .arg("--out")
    .arg(out)
    .args(["--threads", "1", "--json"])
    .current_dir(root());
    c
}

/// SIGKILL `child` as soon as `ready()` holds (polled every 5 ms); fails when the child ends
/// first or nothing is ready within `limit`.
/// Run the resumed command to the end (it must succeed) and parse its last stdout line.
fn resumed_json(mut cmd: Command) -> serde_json::Value {
    let out = cmd.stderr(Stdio::null()).output().unwrap();
    assert!(out.status.success(), "resumed run failed: {:?}", out.status);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().unwrap_or("");
    serde_json::from_str(last).unwrap_or_else(|e| panic!("last line not JSON ({e}): {last:?}"))
}

/// Run `cmd` to its end with its output discarded, and check that it succeeded.
fn run_uninterrupted(mut cmd: Command) {
    let st = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success(), "uninterrupted run failed: {st:?}");
}

/// Start `cmd` with its output discarded (to be killed by [`kill_when`]).
fn spawn_quiet(mut cmd: Command) -> Child {
    cmd.stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

fn kill_when(child: &mut Child, limit: Duration, ready: impl Fn() -> bool) {
    let t0 = Instant::now();
    while !ready() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(
            t0.elapsed() < limit,
            "nothing to resume from after {limit:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    let _ = child.wait();
}

fn shards(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir.join("shards"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "npz"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn synth_killed_mid_run_resumes_to_the_same_shards() {
    let d = tempfile::tempdir().unwrap();
    let cfg = d.path().join("tiny.toml");
    std::fs::write(&cfg, TINY).unwrap();
    // The reference: one uninterrupted run.
    let whole = d.path().join("whole");
    run_uninterrupted(synth(&cfg, &whole));
    let reference = shards(&whole);
    assert_eq!(reference.len(), 4, "one shard per primitive");

    // Killed as soon as its first shard exists.
    let cut = d.path().join("cut");
    let mut child = spawn_quiet(synth(&cfg, &cut));
    kill_when(&mut child, Duration::from_secs(120), || {
        std::fs::read_dir(cut.join("shards"))
            .map(|r| {
                r.filter_map(|e| e.ok())
                    .filter(|e| e.path().extension().is_some_and(|x| x == "npz"))
                    .count()
            })
            .unwrap_or(0)
            >= 1
    });
    let left = shards(&cut).len();
    println!("killed with {left} of 4 shards written");
    assert!(
        left < 4 && !cut.join("manifest.json").exists(),
        "the kill came too late to test a resume: {left} shards, manifest {}",
        cut.join("manifest.json").exists()
    );

    // The same command again.
    let v = resumed_json(synth(&cfg, &cut));
    assert_eq!(v["objects_resumed"].as_u64(), Some(left as u64), "{v}");
    assert_eq!(v["objects_computed"].as_u64(), Some(4 - left as u64), "{v}");
    let resumed = shards(&cut);
    assert_eq!(
        resumed.iter().map(|s| &s.0).collect::<Vec<_>>(),
        reference.iter().map(|s| &s.0).collect::<Vec<_>>()
    );
    for (a, b) in resumed.iter().zip(&reference) {
        assert!(a.1 == b.1, "{} differs from the uninterrupted run's", a.0);
    }

    // `--ids` runs only the named object, and its shard is the whole run's shard of it (same
    // name, same bytes), so a run over a few objects can fill in a run over all of them.
    let (name, bytes) = &reference[2];
    let id = name
        .trim_end_matches(".npz")
        .split_once('_')
        .map(|(_, id)| id.to_string())
        .unwrap_or_default();
    let some = d.path().join("some");
    let mut cmd = synth(&cfg, &some);
    cmd.args(["--ids", &id]);
    let v = resumed_json(cmd);
    assert_eq!(v["objects_computed"].as_u64(), Some(1), "{v}");
    let only = shards(&some);
    assert_eq!(only.len(), 1, "one shard for --ids {id}");
    assert_eq!(
        &only[0].0, name,
        "--ids {id} names its shard as the whole run does"
    );
    assert!(
        &only[0].1 == bytes,
        "--ids {id}: {name} differs from the whole run's"
    );
}

fn eval(out: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fastgrasp"));
    c.args([
        "eval",
        "--controller",
        "burgess",
        "--objects",
        "primitives",
        "--trials-per-object",
        "24",
        "--seed",
        "0",
        "--threads",
        "1",
        "--json",
    ])
    .arg("--out")
    .arg(out)
    .current_dir(root());
    c
}

/// The shard file's trial records (sorted by trial id) as JSON values.
fn trials(dir: &Path) -> Vec<serde_json::Value> {
    let p = dir.join("shard-0000-of-0001.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
    let mut t: Vec<serde_json::Value> = v["trials"].as_array().cloned().unwrap_or_default();
    t.sort_by_key(|r| r["trial"].as_u64());
    t
}

#[test]
fn eval_killed_after_a_checkpoint_resumes_to_the_same_trials() {
    let d = tempfile::tempdir().unwrap();
    let whole = d.path().join("whole");
    let out = eval(&whole).stderr(Stdio::null()).output().unwrap();
    assert!(
        out.status.success(),
        "uninterrupted run failed: {:?}",
        out.status
    );
    let reference = trials(&whole);
    assert_eq!(reference.len(), 96, "4 primitives × 24 trials");

    // Killed as soon as its first checkpoint (32 trials) is on disk.
    let cut = d.path().join("cut");
    let mut child = spawn_quiet(eval(&cut));
    let shard = cut.join("shard-0000-of-0001.json");
    kill_when(&mut child, Duration::from_secs(300), || shard.exists());
    let done = trials(&cut).len();
    println!("killed with {done} of 96 trials checkpointed");
    assert!(done < 96, "the kill came too late to test a resume");

    let v = resumed_json(eval(&cut));
    assert_eq!(v["resumed_trials"].as_u64(), Some(done as u64), "{v}");
    assert_eq!(
        trials(&cut),
        reference,
        "resumed trials differ from the uninterrupted run's"
    );
}

/// The iterations of the run's committed checkpoints: complete (`state.json` written) and
/// no newer than the one `checkpoints/latest` names. The pointer is written after the folder
/// is renamed into place, so a kill between the two resumes from the previous checkpoint;
/// counting the folder alone would expect the newer one.
fn checkpoint_iterations(run: &Path) -> Vec<usize> {
    let latest: Option<usize> = std::fs::read_to_string(run.join("checkpoints/latest"))
        .ok()
        .and_then(|s| s.trim().strip_prefix("iter_")?.parse().ok());
    let Some(latest) = latest else {
        return Vec::new();
    };
    let mut v: Vec<usize> = std::fs::read_dir(run.join("checkpoints"))
        .map(|r| {
            r.filter_map(|e| e.ok())
                .filter_map(|e| {
                    let n = e.file_name().to_string_lossy().to_string();
                    let it: usize = n.strip_prefix("iter_")?.parse().ok()?;
                    (it <= latest && e.path().join("state.json").exists()).then_some(it)
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// metrics.csv as (header, rows) with the wall-clock columns (time, throughput) left out:
/// everything else is a function of the seed.
fn deterministic_metrics(run: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| !(h.starts_with("time") || h.contains("SPS")))
        .map(|(i, _)| i)
        .collect();
    std::iter::once(header.join(","))
        .chain(lines.map(str::to_string))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            keep.iter().map(|&i| f[i].to_string()).collect()
        })
        .collect()
}

/// A 12-iteration pendulum PPO run with a small network, a checkpoint every iteration.
const PPO_SMALL: &str = "[runner]\nnum_envs = 8\nnum_steps_per_env = 64\nsave_interval = 1\n\
    [algorithm]\nnum_mini_batches = 2\nnum_learning_epochs = 4\n\
    [policy]\nactor_hidden_dims = [64, 64]\ncritic_hidden_dims = [64, 64]\n";
const PPO_ITERATIONS: usize = 12;

fn ppo_train(cfg: &Path, out: &Path, iterations: usize, resume: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fastgrasp"));
    c.args(["ppo", "train", "--task", "pendulum", "--seed", "5"])
        .arg("--config")
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .args(["--iterations", &iterations.to_string()])
        .args([
            "--eval-episodes",
            "0",
            "--threads",
            "1",
            "--no-progress",
            "--json",
        ]);
    if resume {
        c.arg("--resume").arg(out);
    }
    c.current_dir(root());
    c
}

#[test]
fn ppo_train_killed_after_a_checkpoint_resumes_to_the_same_weights() {
    let d = tempfile::tempdir().unwrap();
    let cfg = d.path().join("small.toml");
    std::fs::write(&cfg, PPO_SMALL).unwrap();
    let whole = d.path().join("whole");
    run_uninterrupted(ppo_train(&cfg, &whole, PPO_ITERATIONS, false));

    // Killed once its second checkpoint is on disk (the first may be written before the
    // process is polled; a later one leaves iterations to resume).
    let cut = d.path().join("cut");
    let mut child = spawn_quiet(ppo_train(&cfg, &cut, PPO_ITERATIONS, false));
    kill_when(&mut child, Duration::from_secs(120), || {
        checkpoint_iterations(&cut).len() >= 2
    });
    let last = *checkpoint_iterations(&cut).last().unwrap();
    println!("killed after checkpoint {last} of {PPO_ITERATIONS}");
    assert!(
        last < PPO_ITERATIONS,
        "the kill came too late to test a resume"
    );

    let v = resumed_json(ppo_train(&cfg, &cut, PPO_ITERATIONS - last, true));
    assert_eq!(v["resumed_inexactly"], false, "{v}");
    assert_eq!(v["iterations"].as_u64(), Some(PPO_ITERATIONS as u64), "{v}");
    // The final weights, bit for bit (compared as values: `model.bpk` also holds burn's
    // ParamIds, random per process). The Adam moments restored at the kill show in every
    // loss logged after it, compared below; the rest of the runner's state (RNG, normaliser,
    // learning rate, observations) is state.json, equal but for the wall clock.
    let fin = format!("checkpoints/iter_{PPO_ITERATIONS:06}");
    let w = |run: &Path| {
        fastgrasp_rl::Policy::load(&run.join(&fin))
            .unwrap()
            .weights()
    };
    let (a, b) = (w(&whole), w(&cut));
    let bits = |v: &[Vec<f32>]| -> Vec<Vec<u32>> {
        v.iter()
            .map(|x| x.iter().map(|f| f.to_bits()).collect())
            .collect()
    };
    for (name, x, y) in [
        ("actor", &a.actor, &b.actor),
        ("critic", &a.critic, &b.critic),
    ] {
        assert_eq!(x.dims, y.dims);
        assert!(
            bits(&x.w) == bits(&y.w) && bits(&x.b) == bits(&y.b),
            "{fin}: the {name}'s weights differ from the uninterrupted run's"
        );
    }
    assert_eq!(
        bits(std::slice::from_ref(&a.log_std_param)),
        bits(std::slice::from_ref(&b.log_std_param))
    );
    let state = |run: &Path| {
        let mut v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(run.join(&fin).join("state.json")).unwrap(),
        )
        .unwrap();
        v.as_object_mut().unwrap().remove("elapsed_s");
        v
    };
    assert!(
        state(&whole) == state(&cut),
        "{fin}/state.json (RNG, normaliser, learning rate) differs"
    );
    assert_eq!(
        deterministic_metrics(&cut),
        deterministic_metrics(&whole),
        "the resumed metrics.csv (losses, returns, KL) differs from the uninterrupted run's"
    );
}

/// `fastgrasp train` into `out`; without a preset (`None`) the command chooses (with
/// `--resume`: the run folder's own `preset.toml`).
fn fastgrasp_train(preset: Option<&Path>, out: &Path, resume: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fastgrasp"));
    c.arg("train");
    if let Some(p) = preset {
        c.arg("--config").arg(p);
    }
    c.arg("--out")
        .arg(out)
        .args(["--threads", "1", "--no-progress", "--json"]);
    if resume {
        c.arg("--resume");
    }
    c.current_dir(root());
    c
}

#[test]
fn fastgrasp_train_killed_after_a_checkpoint_resumes_and_says_it_resumed_inexactly() {
    let d = tempfile::tempdir().unwrap();
    // The smoke preset (warm start, DAgger, PPO on the primitives), run for 8 iterations.
    let preset = d.path().join("smoke8.toml");
    let smoke = root().join("configs/train/smoke.toml");
    std::fs::write(
        &preset,
        format!(
            "extends = \"{}\"\nname = \"smoke8\"\n\n[ppo.runner]\nmax_iterations = 8\n",
            smoke.display()
        ),
    )
    .unwrap();
    let whole = d.path().join("whole");
    run_uninterrupted(fastgrasp_train(Some(&preset), &whole, false));

    let cut = d.path().join("cut");
    let mut child = spawn_quiet(fastgrasp_train(Some(&preset), &cut, false));
    // Iteration 0 is the warm start's checkpoint; wait for a PPO one after it.
    kill_when(&mut child, Duration::from_secs(300), || {
        checkpoint_iterations(&cut).iter().any(|&i| i >= 2)
    });
    let last = *checkpoint_iterations(&cut).last().unwrap();
    println!("killed after checkpoint {last} of 8");
    assert!(last < 8, "the kill came too late to test a resume");

    // Resumed without --config: the run's own preset.toml (8 iterations, not the main
    // preset's) is the one that continues it.
    std::fs::remove_file(&preset).unwrap();
    let v = resumed_json(fastgrasp_train(None, &cut, true));
    assert_eq!(
        v["preset"], "smoke8",
        "resumed with the run's own preset: {v}"
    );
    assert_eq!(
        v["resumed_inexactly"], true,
        "the env's episodes are not in the checkpoint, and the JSON must say so: {v}"
    );
    assert!(
        checkpoint_iterations(&cut).contains(&8),
        "the resumed run reaches the preset's 8 iterations"
    );
    fastgrasp_rl::Policy::load(&cut).expect("the resumed run's policy loads");
    let (a, b) = (deterministic_metrics(&cut), deterministic_metrics(&whole));
    assert_eq!(
        a.len(),
        b.len(),
        "one metrics row per iteration, none twice"
    );
    assert_eq!(
        a[..=last],
        b[..=last],
        "the iterations before the kill are kept as the uninterrupted run logged them"
    );
}
