//! `fastgrasp ppo train --threads`: the pool size is honoured and reported, the results do not
//! depend on it (same losses and returns, bit for bit), and an absurd count is refused.

use std::process::Command;

/// Runs `ppo train` on a two-iteration pendulum with a small network; returns the JSON line.
fn train(dir: &std::path::Path, threads: &str) -> (bool, String, serde_json::Value) {
    let cfg = dir.join("small.toml");
    std::fs::write(
        &cfg,
        "[runner]\nnum_envs = 8\nnum_steps_per_env = 16\nsave_interval = 100\n\
         [algorithm]\nnum_mini_batches = 2\nnum_learning_epochs = 2\n\
         [policy]\nactor_hidden_dims = [32, 32]\ncritic_hidden_dims = [32, 32]\n",
    )
    .unwrap();
    let out = dir.join(format!("run-t{threads}"));
    let o = Command::new(env!("CARGO_BIN_EXE_fastgrasp"))
        .args([
            "ppo",
            "train",
            "--task",
            "pendulum",
            "--config",
            cfg.to_str().unwrap(),
            "--iterations",
            "2",
            "--eval-episodes",
            "4",
            "--threads",
            threads,
            "--no-progress",
            "--out",
            out.to_str().unwrap(),
            "--json",
        ])
        .output()
        .expect("run fastgrasp");
    let stdout = String::from_utf8_lossy(&o.stdout);
    let last = stdout.lines().last().unwrap_or("{}").to_string();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        serde_json::from_str(&last).unwrap_or(serde_json::Value::Null),
    )
}

#[test]
fn ppo_train_threads_are_honoured_and_do_not_change_results() {
    let d = tempfile::tempdir().unwrap();
    let (ok1, e1, v1) = train(d.path(), "1");
    let (ok2, e2, v2) = train(d.path(), "2");
    assert!(ok1, "--threads 1 failed: {e1}");
    assert!(ok2, "--threads 2 failed: {e2}");
    assert_eq!(v1["threads"], 1, "the pool in force is reported");
    assert_eq!(v2["threads"], 2);
    for k in [
        "approx_kl",
        "explained_variance",
        "learning_rate",
        "eval_mean_return",
        "env_steps",
    ] {
        assert!(!v1[k].is_null(), "`{k}` reported");
        assert_eq!(v1[k], v2[k], "`{k}` is independent of the thread count");
    }
}

#[test]
fn ppo_train_refuses_an_absurd_thread_count() {
    let d = tempfile::tempdir().unwrap();
    let (ok, err, _) = train(d.path(), "5000");
    assert!(!ok, "--threads 5000 must be refused");
    assert!(err.contains("--threads"), "the error names the flag: {err}");
    assert!(
        !d.path().join("run-t5000").exists(),
        "nothing is written for a refused command"
    );
}
