//! The `sim` CLI contract scripts rely on: the last stdout line is one JSON object with the
//! documented keys; bad input exits non-zero with a message.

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

#[test]
fn rollout_reports_every_episode_with_terms() {
    let (ok, v) = run(&[
        "sim",
        "rollout",
        "--envs",
        "2",
        "--episodes",
        "3",
        "--policy",
        "random",
        "--seed",
        "1",
        "--json",
    ]);
    assert!(ok);
    let eps = v["episodes"].as_array().unwrap();
    assert_eq!(eps.len(), 3);
    for e in eps {
        for k in ["length", "reason", "success", "hod_cm", "reward_terms"] {
            assert!(e.get(k).is_some(), "episode lacks `{k}`: {e}");
        }
        assert_eq!(
            e["reward_terms"].as_object().unwrap().len(),
            10,
            "the ten reward terms"
        );
    }
}

#[test]
fn bench_reports_the_ratio_against_raw_mj_step() {
    let (ok, v) = run(&[
        "sim",
        "bench",
        "--envs",
        "4",
        "--threads",
        "1",
        "--seconds",
        "0.5",
        "--json",
    ]);
    assert!(ok);
    let (e, r, q) = (
        v["policy_steps_per_s"].as_f64().unwrap(),
        v["raw_policy_steps_per_s"].as_f64().unwrap(),
        v["ratio"].as_f64().unwrap(),
    );
    assert!(e > 0.0 && r > 0.0 && (q - e / r).abs() < 1e-9);
}

#[test]
fn a_bad_config_exits_non_zero_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "[robot]\nmax_forward_speed = -2.0\n").unwrap();
    let (ok, v) = run(&["sim", "rollout", "--config", p.to_str().unwrap(), "--json"]);
    assert!(!ok);
    assert!(
        v["error"].as_str().unwrap().contains("max_forward_speed"),
        "{v}"
    );
}

#[test]
fn grasp_reach_answers_a_top_down_pose_and_refuses_bad_input() {
    // Palm frame = world axes (its −z, the grasp normal, points down; fingers along +x), the
    // grasp centre (0.01, −0.0225, −0.035) in the palm frame 4 cm over a 0.625 m table at
    // (2.2, 0.62): a top-down grasp the link-4-horizontal arm reaches.
    let (ok, v) = run(&[
        "grasp",
        "reach",
        "--pos",
        "2.19,0.6425,0.7",
        "--rot",
        "0,0,0",
        "--table-top",
        "0.625",
        "--json",
    ]);
    assert!(ok, "{v}");
    for k in ["verdict", "reachable", "pregrasp", "grasp", "q4_rad"] {
        assert!(v.get(k).is_some(), "reach JSON lacks `{k}`: {v}");
    }
    assert_eq!(v["reachable"], true, "{v}");
    let (ok, v) = run(&[
        "grasp",
        "reach",
        "--pos",
        "2.2,nan,0.7",
        "--rot",
        "0,0,0",
        "--json",
    ]);
    assert!(!ok);
    assert_eq!(v["ok"], false);
    assert!(v["error"].as_str().unwrap().contains("--pos"), "{v}");
}
