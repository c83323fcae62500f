//! `fastgrasp deploy` with the shipped modifiers policy (`models/policy-default`): the loop
//! runs the policy correcting its reach follower on the robot's measured state (the JSON names
//! the demonstrator and the note that it squeezes against the perceived cloud), and
//! `--demonstrator-only` runs the follower alone on the same episodes.

use std::process::Command;

fn run(args: &[&str]) -> (bool, serde_json::Value, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fastgrasp"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .args(args)
        .output()
        .expect("run fastgrasp");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().unwrap_or("{}").to_string();
    (
        out.status.success(),
        serde_json::from_str(&last).expect("last line is JSON"),
        String::from_utf8_lossy(&out.stderr).to_string(),
    )
}

#[test]
fn the_modifiers_policy_deploys_with_its_follower_on_the_robot_state() {
    let args = [
        "deploy",
        "--ckpt",
        "models/policy-default",
        "--episodes",
        "2",
        "--json",
    ];
    let (ok, v, err) = run(&args);
    assert!(ok, "{v} {err}");
    assert_eq!(v["demonstrator"], "reach-follower", "{v}");
    assert!(
        v["controller"]
            .as_str()
            .unwrap()
            .ends_with("+reach-follower"),
        "{v}"
    );
    assert!(v["notes"][0].as_str().unwrap().contains("cloud"), "{v}");
    assert!(
        v["notes"][1].as_str().unwrap().contains("not refined"),
        "{v}"
    );
    // The guidance is reach-filtered on the robot (no object pose: the table top), from the
    // camera's partial view, unrefined.
    let g = v["guidance"].as_str().unwrap();
    assert!(
        g.contains("+reach") && g.contains("partial") && !g.contains("refine"),
        "{v}"
    );
    let results = v["results"].as_array().unwrap();
    assert_eq!(results.len(), 2);
    for r in results {
        // The table top under the cloud: the sim's tables are 0.55–0.70 m.
        let z = r["table_top_m"].as_f64().unwrap();
        assert!((0.55..0.71).contains(&z), "{r}");
        assert!(r["ticks"].as_u64().unwrap() > 10, "{r}");
    }
    let (ok, alone, err) = run(&[&args[..], &["--demonstrator-only"]].concat());
    assert!(ok, "{alone} {err}");
    assert!(
        alone["controller"]
            .as_str()
            .unwrap()
            .contains("modifiers off"),
        "{alone}"
    );
    // Same episodes: the same guidance for each.
    for (a, b) in results.iter().zip(alone["results"].as_array().unwrap()) {
        assert_eq!(a["guidance"], b["guidance"]);
    }
    let (ok, v, _) = run(&["deploy", "--scripted", "--demonstrator-only", "--json"]);
    assert!(
        !ok && v["error"].as_str().unwrap().contains("--ckpt"),
        "{v}"
    );
}
