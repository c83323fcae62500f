//! Kill and resume (issue 25): `fastgrasp synth` killed with SIGKILL while it runs (after its
//! first shard is on disk, before the manifest), then started again with the same command,
//! finishes with exactly the shard files of an uninterrupted run (byte-identical) and says how
//! many objects it took from the existing shards; `fastgrasp eval` killed after its first
//! checkpoint resumes to the same trial records.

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
    let st = synth(&cfg, &whole)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success(), "uninterrupted run failed: {st:?}");
    let reference = shards(&whole);
    assert_eq!(reference.len(), 4, "one shard per primitive");

    // Killed as soon as its first shard exists.
    let cut = d.path().join("cut");
    let mut child = synth(&cfg, &cut)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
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
    let mut child = eval(&cut)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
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
