//! `fastgrasp eval record`: without the `rerun` feature it exits non-zero with the rebuild
//! instruction; with it, the last stdout line is one JSON object with the documented keys and
//! an existing file is kept unless `--force`.

use std::process::Command;

fn run(args: &[&str]) -> (bool, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_fastgrasp"))
        .args(args)
        .output()
        .expect("run fastgrasp");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().unwrap_or("{}");
    (
        out.status.success(),
        serde_json::from_str(last).expect("last line is JSON"),
    )
}

fn record_args(out: &str) -> Vec<&str> {
    vec![
        "eval",
        "record",
        "--trial",
        "1",
        "--controller",
        "zero",
        "--objects",
        "primitives",
        "--trials-per-object",
        "1",
        "--time-limit-s",
        "0.4",
        "--cvae",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/cvae-default"),
        "--out",
        out,
        "--json",
    ]
}

#[cfg(not(feature = "rerun"))]
#[test]
fn record_without_the_feature_names_the_rebuild() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("a.rrd");
    let (ok, v) = run(&record_args(out.to_str().unwrap()));
    assert!(!ok);
    let e = v["error"].as_str().unwrap();
    assert!(
        e.contains("cargo build --release -p fastgrasp --features rerun"),
        "{e}"
    );
    assert!(!out.exists());
}

#[cfg(feature = "rerun")]
#[test]
fn record_writes_an_rrd_and_reports_it() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("a.rrd");
    let args = record_args(out.to_str().unwrap());
    let (ok, v) = run(&args);
    assert!(ok, "{v}");
    for k in [
        "out",
        "trial",
        "object",
        "steps",
        "success",
        "reason",
        "candidates",
        "bytes",
        "entities",
    ] {
        assert!(v.get(k).is_some(), "no `{k}` in {v}");
    }
    assert_eq!(v["trial"], 1);
    assert_eq!(v["candidates"], 150);
    assert_eq!(v["reason"], "time_limit");
    let bytes = std::fs::metadata(&out).unwrap().len();
    assert_eq!(v["bytes"], bytes);
    assert_eq!(&std::fs::read(&out).unwrap()[..4], b"RRF2");
    // Kept unless forced.
    let (ok, v) = run(&args);
    assert!(!ok);
    assert!(v["error"].as_str().unwrap().contains("--force"), "{v}");
    let mut forced = args.clone();
    forced.push("--force");
    assert!(run(&forced).0);
    // A trial outside the run.
    let mut bad = args.clone();
    bad[3] = "99";
    bad.push("--force");
    let (ok, v) = run(&bad);
    assert!(!ok);
    assert!(v["error"].as_str().unwrap().contains("--trial 99"), "{v}");
}
