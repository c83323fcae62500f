//! `fastgrasp eval compare A B`: two runs of the same trials paired — the discordant trials and
//! McNemar's exact test in the last JSON line; runs of different trials are refused.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// Run fastgrasp; (exit ok, stderr, last stdout line as JSON or null).
fn run(args: &[&str]) -> (bool, String, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_fastgrasp"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run fastgrasp");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().unwrap_or("null");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        serde_json::from_str(last).unwrap_or(serde_json::Value::Null),
    )
}

/// `eval` of `controller` (`--controller NAME` or `--ckpt DIR`) on the primitives, `trials`
/// per object, into `out`; its JSON.
fn eval(controller: [&str; 2], trials: u32, out: &Path) -> serde_json::Value {
    let (ok, err, v) = run(&[
        "eval",
        controller[0],
        controller[1],
        "--objects",
        "primitives",
        "--trials-per-object",
        &trials.to_string(),
        "--seed",
        "0",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "eval {controller:?} failed: {err}");
    v
}

fn successes(v: &serde_json::Value) -> u64 {
    v["reasons"]["success"].as_u64().unwrap_or(0)
}

#[test]
fn two_runs_of_the_same_trials_pair_and_others_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let (a, b, c) = (d.path().join("a"), d.path().join("b"), d.path().join("c"));
    let va = eval(["--ckpt", "models/policy-default"], 3, &a);
    let vb = eval(["--controller", "zero"], 3, &b);
    let (sa, sb) = (successes(&va), successes(&vb));
    let n = va["ran_trials"].as_u64().unwrap();
    assert!(sa > 0, "the shipped policy grasps some primitive: {va}");
    assert_eq!(sb, 0, "a robot that does not move grasps nothing: {vb}");

    let (ok, err, v) = run(&[
        "eval",
        "compare",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok, "{err}");
    assert_eq!(v["trials"].as_u64(), Some(n), "{v}");
    assert_eq!(v["a_successes"].as_u64(), Some(sa), "{v}");
    assert_eq!(v["b_successes"].as_u64(), Some(0), "{v}");
    // Every success of A is a trial only A succeeds on: p = 2 · 0.5^sa.
    assert_eq!(v["a_only"].as_u64(), Some(sa), "{v}");
    assert_eq!(v["b_only"].as_u64(), Some(0), "{v}");
    let p = v["p_value"].as_f64().unwrap();
    assert!(
        (p - (2.0 * 0.5f64.powi(sa as i32)).min(1.0)).abs() < 1e-12,
        "{v}"
    );
    let (e, h) = (&v["easy"], &v["hard"]);
    assert_eq!(
        e["trials"].as_u64().unwrap() + h["trials"].as_u64().unwrap(),
        n,
        "easy and hard split the trials: {v}"
    );
    // The policy runs in the env it was trained in, the zero controller in the default one.
    assert_eq!(v["same_env"], false, "{v}");

    // A run against itself: no discordant trial, p = 1.
    let (ok, _, v) = run(&[
        "eval",
        "compare",
        a.to_str().unwrap(),
        a.to_str().unwrap(),
        "--json",
    ]);
    assert!(ok);
    assert_eq!(
        (v["a_only"].as_u64(), v["b_only"].as_u64()),
        (Some(0), Some(0))
    );
    assert_eq!(v["p_value"].as_f64(), Some(1.0));
    assert_eq!(v["same_env"], true, "{v}");

    // Another number of trials per object does not pair: refused, naming why.
    eval(["--controller", "zero"], 1, &c);
    let (ok, err, _) = run(&[
        "eval",
        "compare",
        a.to_str().unwrap(),
        c.to_str().unwrap(),
        "--json",
    ]);
    assert!(!ok, "runs of different trials were compared");
    assert!(err.contains("trials per object"), "{err}");
}
