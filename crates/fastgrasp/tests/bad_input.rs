//! The bad-input suite (issue 25): every broken config, damaged checkpoint, oversized CLI
//! size, lying file header and existing output is refused with exit status 1, a message
//! naming the key or flag, `{"ok":false,...}` as the last stdout line with `--json`, and
//! never a panic or an abort. Each case runs the real binary and stops at validation, so a
//! case takes well under a second.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The workspace root (the binary's defaults such as `models/cvae-default` are relative to it).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Run the binary with `args` (plus `--json`) and check that it refused the input: exit
/// status 1 (not a panic's 101 or an abort's signal), no panic text, and a last stdout line
/// `{"ok":false,"error":...}` whose error contains every string of `names`.
fn refused(args: &[&str], names: &[&str]) -> String {
    let mut all: Vec<&str> = args.to_vec();
    all.push("--json");
    let out = Command::new(env!("CARGO_BIN_EXE_fastgrasp"))
        .args(&all)
        .current_dir(root())
        .output()
        .expect("run fastgrasp");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let what = format!("fastgrasp {}", all.join(" "));
    assert_eq!(
        out.status.code(),
        Some(1),
        "{what}: expected exit 1, got {:?}\nstderr: {stderr}",
        out.status
    );
    for s in [&stdout, &stderr] {
        assert!(
            !s.contains("panicked at") && !s.contains("memory allocation of"),
            "{what}: panicked or aborted:\n{s}"
        );
    }
    let last = stdout.lines().last().unwrap_or("");
    let v: serde_json::Value = serde_json::from_str(last)
        .unwrap_or_else(|e| panic!("{what}: last stdout line is not JSON ({e}): {last:?}"));
    assert_eq!(v["ok"], false, "{what}: {v}");
    let err = v["error"].as_str().unwrap_or_default().to_string();
    for n in names {
        assert!(
            err.contains(n),
            "{what}: the error does not name `{n}`: {err}"
        );
    }
    // One line per case (`--nocapture` lists and counts them).
    println!("refused: {what}");
    err
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

// ---------------------------------------------------------------------------------------
// Env config (`--config` of sim / eval / deploy): finiteness and documented ranges.

#[test]
fn env_config_values_out_of_range_are_refused() {
    let d = tmp();
    let cases: &[(&str, &str)] = &[
        ("[control]\nphysics_hz = 1e12\n", "physics_hz"),
        ("[control]\nphysics_hz = nan\n", "physics_hz"),
        ("[control]\nphysics_hz = 0.0\n", "physics_hz"),
        ("[control]\nsubsteps = 100000\n", "substeps"),
        ("[control]\ndecimation = 0\n", "decimation"),
        (
            "[control]\nnoslip_iterations = 100000\n",
            "noslip_iterations",
        ),
        ("[control]\nnoslip_iterations = -1\n", "noslip_iterations"),
        ("[scene]\ntable_near_edge_y = nan\n", "table_near_edge_y"),
        ("[scene]\nobject_yaw = -1.0\n", "object_yaw"),
        ("[scene]\nobject_yaw = inf\n", "object_yaw"),
        ("[episode]\nlift_height = nan\n", "lift_height"),
        ("[episode]\ndrop_margin = nan\n", "drop_margin"),
        ("[episode]\ntime_limit_s = 1e9\n", "time_limit_s"),
        (
            "[robot]\narm_home = [nan, 0.0, 0.0, 0.0, 0.0]\n",
            "arm_home",
        ),
        ("[rewards.params]\nalpha_rot = nan\n", "alpha_rot"),
        ("[rewards.params]\nalpha_pos = nan\n", "alpha_pos"),
        (
            "[rewards.params]\nreach_speed_cap = -1.0\n",
            "reach_speed_cap",
        ),
        ("[rewards.params]\nhand_gate = nan\n", "hand_gate"),
    ];
    for (i, (toml, key)) in cases.iter().enumerate() {
        let p = write(d.path(), &format!("env{i}.toml"), toml);
        refused(
            &[
                "sim",
                "rollout",
                "--config",
                &p,
                "--envs",
                "1",
                "--episodes",
                "1",
            ],
            &[key, &p],
        );
    }
}

// ---------------------------------------------------------------------------------------
// CLI sizes: refused before any env, buffer or image is allocated.

#[test]
fn oversized_sim_sizes_are_refused_before_allocation() {
    refused(
        &["sim", "rollout", "--envs", "100000000"],
        &["--envs", "4096"],
    );
    refused(&["sim", "rollout", "--envs", "0"], &["--envs"]);
    refused(&["sim", "rollout", "--episodes", "0"], &["--episodes"]);
    refused(&["sim", "rollout", "--threads", "100000"], &["--threads"]);
    refused(&["sim", "bench", "--envs", "100000000"], &["--envs"]);
    refused(&["sim", "bench", "--seconds", "inf"], &["--seconds"]);
    let d = tmp();
    let out = d.path().join("s.png");
    refused(
        &[
            "sim",
            "snapshot",
            "--size",
            "100000",
            "--out",
            out.to_str().unwrap(),
        ],
        &["--size", "4096"],
    );
    refused(
        &[
            "sim",
            "snapshot",
            "--size",
            "0",
            "--out",
            out.to_str().unwrap(),
        ],
        &["--size"],
    );
}

#[test]
fn oversized_cvae_sample_counts_are_refused() {
    let d = tmp();
    let pts = write(d.path(), "unused.npy", "");
    let out = d.path().join("c.npz");
    let o = out.to_str().unwrap();
    refused(
        &[
            "cvae",
            "sample",
            "--points",
            &pts,
            "-n",
            "100000000",
            "--out",
            o,
        ],
        &["-n", "100000"],
    );
    refused(
        &["cvae", "sample", "--points", &pts, "-n", "0", "--out", o],
        &["-n"],
    );
}

#[test]
fn unknown_or_unbuilt_devices_are_refused_before_anything_is_read() {
    let d = tmp();
    let pts = write(d.path(), "unused.npy", "");
    let o = d.path().join("c.npz");
    let o = o.to_str().unwrap();
    for dev in ["tpu", "cuda:x", "gpu0"] {
        refused(
            &[
                "cvae", "sample", "--points", &pts, "--out", o, "--device", dev,
            ],
            &["--device", dev],
        );
    }
    // A device this binary was not built with names the feature that builds it.
    #[cfg(not(feature = "cuda"))]
    refused(
        &[
            "cvae", "sample", "--points", &pts, "--out", o, "--device", "cuda",
        ],
        &["--device cuda", "--features cuda"],
    );
    refused(
        &[
            "cvae",
            "train",
            "--out",
            d.path().join("run").to_str().unwrap(),
            "--device",
            "tpu",
        ],
        &["--device tpu"],
    );
    refused(&["cvae", "eval", "--device", "tpu"], &["--device tpu"]);
    assert!(!d.path().join("c.npz").exists() && !d.path().join("run").exists());
}

// ---------------------------------------------------------------------------------------
// PPO configs: every key finite and in range before any env is built.

#[test]
fn ppo_config_values_out_of_range_are_refused() {
    let d = tmp();
    let cases: &[(&str, &str)] = &[
        ("[runner]\nnum_envs = 1000000000\n", "num_envs"),
        ("[runner]\nnum_envs = 0\n", "num_envs"),
        (
            "[runner]\nnum_steps_per_env = 1000000\n",
            "num_steps_per_env",
        ),
        ("[runner]\nobs_clip = nan\n", "obs_clip"),
        ("[runner]\nobs_clip = -1.0\n", "obs_clip"),
        ("[algorithm]\nlearning_rate = inf\n", "learning_rate"),
        ("[algorithm]\nlearning_rate = nan\n", "learning_rate"),
        ("[algorithm]\nentropy_coef = inf\n", "entropy_coef"),
        ("[algorithm]\nmax_grad_norm = nan\n", "max_grad_norm"),
        ("[algorithm]\nvalue_loss_coef = nan\n", "value_loss_coef"),
        ("[algorithm]\ndesired_kl = inf\n", "desired_kl"),
        ("[algorithm]\nmax_lr = inf\n", "min_lr"),
        ("[algorithm]\nadam_eps = nan\n", "adam_eps"),
        ("[policy]\ninit_noise_std = inf\n", "init_noise_std"),
    ];
    for (i, (toml, key)) in cases.iter().enumerate() {
        let p = write(d.path(), &format!("ppo{i}.toml"), toml);
        let out = d.path().join(format!("run{i}"));
        refused(
            &[
                "ppo",
                "train",
                "--task",
                "pendulum",
                "--config",
                &p,
                "--out",
                out.to_str().unwrap(),
                "--no-progress",
            ],
            &[key, &p],
        );
        assert!(!out.exists(), "nothing is written for a refused config");
    }
}

// ---------------------------------------------------------------------------------------
// Damaged checkpoints: refused by every loader (ppo train --resume, ppo eval, deploy, eval).

/// A one-iteration pendulum run (small network), made once per test process.
fn ppo_run() -> &'static Path {
    static RUN: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, p) = RUN.get_or_init(|| {
        let d = tmp();
        let cfg = write(
            d.path(),
            "small.toml",
            "[runner]\nnum_envs = 4\nnum_steps_per_env = 8\nsave_interval = 1\n\
             [algorithm]\nnum_mini_batches = 2\nnum_learning_epochs = 1\n\
             [policy]\nactor_hidden_dims = [8]\ncritic_hidden_dims = [8]\n",
        );
        let out = d.path().join("run");
        let st = Command::new(env!("CARGO_BIN_EXE_fastgrasp"))
            .args([
                "ppo",
                "train",
                "--task",
                "pendulum",
                "--config",
                &cfg,
                "--iterations",
                "1",
                "--eval-episodes",
                "0",
                "--no-progress",
                "--out",
                out.to_str().unwrap(),
                "--json",
            ])
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        (d, out)
    });
    p
}

/// A copy of the run's latest checkpoint with `edit` applied to its state.json.
/// An edit of a checkpoint's JSON.
type Edit = dyn Fn(&mut serde_json::Value);

fn damaged(edit: impl Fn(&mut serde_json::Value)) -> (tempfile::TempDir, String) {
    let src = ppo_run().join("checkpoints/iter_000001");
    let d = tmp();
    let dst = d.path().join("ck");
    std::fs::create_dir_all(&dst).unwrap();
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dst.join(e.file_name())).unwrap();
    }
    let sp = dst.join("state.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&sp).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&sp, serde_json::to_vec(&v).unwrap()).unwrap();
    let s = dst.to_str().unwrap().to_string();
    (d, s)
}

#[test]
fn a_negative_normaliser_clip_is_refused_by_every_loader() {
    let (d, ck) = damaged(|v| v["obs_norm"]["clip"] = serde_json::json!(-1.0));
    refused(
        &[
            "ppo",
            "eval",
            "--task",
            "pendulum",
            "--checkpoint",
            &ck,
            "--episodes",
            "2",
        ],
        &["clip", "state.json"],
    );
    let out = d.path().join("resumed");
    refused(
        &[
            "ppo",
            "train",
            "--task",
            "pendulum",
            "--resume",
            &ck,
            "--out",
            out.to_str().unwrap(),
            "--iterations",
            "1",
            "--no-progress",
        ],
        &["clip"],
    );
    refused(
        &["deploy", "--ckpt", &ck, "--episodes", "1"],
        &["clip", "--ckpt"],
    );
    refused(
        &[
            "eval",
            "--ckpt",
            &ck,
            "--preset",
            "configs/fastgrasp.toml",
            "--trials-per-object",
            "1",
        ],
        &["clip"],
    );
}

#[test]
fn damaged_normaliser_statistics_are_refused() {
    let cases: Vec<(Box<Edit>, &str)> = vec![
        (
            Box::new(|v| {
                v["obs_norm"]["var"].as_array_mut().unwrap().pop();
            }),
            "var",
        ),
        (
            Box::new(|v| {
                v["obs_norm"]["mean"]
                    .as_array_mut()
                    .unwrap()
                    .push(0.0.into());
            }),
            "mean",
        ),
        (
            Box::new(|v| v["obs_norm"]["var"][0] = serde_json::json!(-1.0)),
            "var[0]",
        ),
        (
            Box::new(|v| v["obs_norm"]["eps"] = serde_json::json!(0.0)),
            "eps",
        ),
        (
            Box::new(|v| v["learning_rate"] = serde_json::json!(-1.0)),
            "learning_rate",
        ),
        (
            Box::new(|v| v["config"]["algorithm"]["entropy_coef"] = serde_json::json!(-1.0)),
            "entropy_coef",
        ),
    ];
    for (edit, key) in cases {
        let (_d, ck) = damaged(edit);
        refused(
            &[
                "ppo",
                "eval",
                "--task",
                "pendulum",
                "--checkpoint",
                &ck,
                "--episodes",
                "2",
            ],
            &[key],
        );
    }
}

// ---------------------------------------------------------------------------------------
// Existing outputs: one rule, refuse without --force.

#[test]
fn ppo_train_refuses_an_existing_run_folder_without_resume() {
    let run = ppo_run();
    let before = std::fs::read(run.join("metrics.csv")).unwrap();
    refused(
        &[
            "ppo",
            "train",
            "--task",
            "pendulum",
            "--out",
            run.to_str().unwrap(),
            "--iterations",
            "1",
            "--no-progress",
        ],
        &["--out", "--force", "--resume"],
    );
    assert_eq!(std::fs::read(run.join("metrics.csv")).unwrap(), before);
}

#[test]
fn cvae_train_refuses_a_model_folder_and_an_empty_resume() {
    let d = tmp();
    let model = d.path().join("model");
    std::fs::create_dir_all(&model).unwrap();
    std::fs::write(model.join("summary.md"), "shipped\n").unwrap();
    refused(
        &[
            "cvae",
            "train",
            "--out",
            model.to_str().unwrap(),
            "--epochs",
            "1",
        ],
        &["--out", "--force"],
    );
    assert_eq!(
        std::fs::read_to_string(model.join("summary.md")).unwrap(),
        "shipped\n"
    );
    let empty = d.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    refused(
        &[
            "cvae",
            "train",
            "--out",
            empty.to_str().unwrap(),
            "--resume",
            "--epochs",
            "1",
        ],
        &["--resume", "checkpoints"],
    );
}

#[test]
fn object_commands_refuse_existing_outputs() {
    let d = tmp();
    let set = d.path().join("set");
    std::fs::create_dir_all(&set).unwrap();
    std::fs::write(set.join("manifest.json"), "{}").unwrap();
    let s = set.to_str().unwrap();
    refused(
        &[
            "objects",
            "import",
            "--dir",
            d.path().to_str().unwrap(),
            "--out",
            s,
        ],
        &["--out", "--force"],
    );
    refused(&["objects", "generate", "--out", s], &["--out", "--force"]);
    let f = write(d.path(), "cloud.npy", "keep");
    refused(
        &[
            "objects",
            "pointcloud",
            "--object",
            "box_000",
            "--mode",
            "full",
            "--out",
            &f,
        ],
        &["--out", "--force"],
    );
    let png = write(d.path(), "cloud.png", "keep");
    let fresh = d.path().join("fresh.npy");
    refused(
        &[
            "objects",
            "pointcloud",
            "--object",
            "box_000",
            "--mode",
            "full",
            "--out",
            fresh.to_str().unwrap(),
            "--png",
            &png,
        ],
        &["--png", "--force"],
    );
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "keep");
    assert_eq!(std::fs::read_to_string(&png).unwrap(), "keep");
    refused(
        &["cvae", "sample", "--points", &f, "--out", &png],
        &["--out", "--force"],
    );
}

// ---------------------------------------------------------------------------------------
// Point clouds: camera views and sizes.

#[test]
fn bad_point_cloud_views_and_sizes_are_refused() {
    let d = tmp();
    let out = d.path().join("pc.npy");
    let o = out.to_str().unwrap();
    let base = ["objects", "pointcloud", "--object", "box_000", "--out", o];
    let cases: &[(&[&str], &str)] = &[
        (&["--mode", "partial", "--distance", "0"], "--distance"),
        (&["--mode", "partial", "--distance", "nan"], "--distance"),
        (&["--mode", "partial", "--elevation", "nan"], "--elevation"),
        (&["--mode", "partial", "--elevation", "90"], "--elevation"),
        (&["--mode", "partial", "--azimuth", "inf"], "--azimuth"),
        (
            &[
                "--mode", "partial", "--width", "100000", "--height", "100000",
            ],
            "width",
        ),
        (&["--mode", "full", "--points", "20000000"], "--points"),
        (&["--mode", "partial", "--points", "20000000"], "--points"),
        (&["--mode", "full", "--points", "0"], "--points"),
    ];
    for (extra, key) in cases {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        refused(&args, &[key]);
        assert!(!out.exists());
    }
    refused(
        &[
            "objects",
            "import",
            "--dir",
            ".",
            "--out",
            o,
            "--density",
            "nan",
        ],
        &["--density"],
    );
    refused(
        &[
            "objects",
            "import",
            "--dir",
            ".",
            "--out",
            o,
            "--max-hulls",
            "0",
        ],
        &["--max-hulls"],
    );
    refused(
        &[
            "objects",
            "import",
            "--dir",
            ".",
            "--out",
            o,
            "--resolution",
            "4096",
        ],
        &["--resolution"],
    );
    let bad_manifest = write(d.path(), "objects.toml", "[objects.x]\nmass_kg = -2.0\n");
    refused(
        &[
            "objects",
            "import",
            "--dir",
            ".",
            "--out",
            o,
            "--manifest",
            &bad_manifest,
        ],
        &["objects.toml", "objects.x.mass_kg"],
    );
    refused(
        &["objects", "import", "--dir", ".", "--out", o, "--scale=-1"],
        &["--scale"],
    );
}

// ---------------------------------------------------------------------------------------
// .npy / .npz headers that claim more data than the file holds.

fn npy_bytes(shape: &str, descr: &str, data: usize) -> Vec<u8> {
    let mut text = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + text.len() + 1) % 64 != 0 {
        text.push(' ');
    }
    text.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend((text.len() as u16).to_le_bytes());
    b.extend(text.as_bytes());
    b.extend(vec![0u8; data]);
    b
}

/// An uncompressed zip (as `np.savez` writes) of `entries`.
fn zip_stored(entries: &[(&str, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut cd = Vec::new();
    for (name, data) in entries {
        let off = out.len() as u32;
        let crc = 0u32; // the guard never reads it
        let local = |sig: &[u8]| {
            let mut h = sig.to_vec();
            h.extend([20u8, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
            h.extend(crc.to_le_bytes());
            h.extend((data.len() as u32).to_le_bytes());
            h.extend((data.len() as u32).to_le_bytes());
            h.extend((name.len() as u16).to_le_bytes());
            h.extend(0u16.to_le_bytes());
            h
        };
        out.extend(local(&[0x50, 0x4b, 0x03, 0x04]));
        out.extend(name.as_bytes());
        out.extend(data);
        let mut c = vec![0x50, 0x4b, 0x01, 0x02, 20, 0];
        c.extend(&local(&[])[..]);
        c.extend([0u8; 10]); // comment len, disk, internal attrs (2 each), external attrs (4)
        c.extend(off.to_le_bytes());
        c.extend(name.as_bytes());
        cd.extend(c);
    }
    let cd_off = out.len() as u32;
    out.extend(&cd);
    out.extend([0x50, 0x4b, 0x05, 0x06, 0, 0, 0, 0]);
    out.extend((entries.len() as u16).to_le_bytes());
    out.extend((entries.len() as u16).to_le_bytes());
    out.extend((cd.len() as u32).to_le_bytes());
    out.extend(cd_off.to_le_bytes());
    out.extend(0u16.to_le_bytes());
    out
}

#[test]
fn npy_and_npz_headers_claiming_huge_arrays_are_refused_before_allocation() {
    let d = tmp();
    let huge = d.path().join("huge.npy");
    std::fs::write(&huge, npy_bytes("(100000000000, 3)", "<f8", 48)).unwrap();
    let h = huge.to_str().unwrap();
    let ok = d.path().join("ok.npy");
    std::fs::write(&ok, npy_bytes("(2, 3)", "<f8", 48)).unwrap();
    let cands = d.path().join("c.npz");
    std::fs::write(
        &cands,
        zip_stored(&[
            ("pos.npy", npy_bytes("(100000000000, 3)", "<f8", 48)),
            ("rot.npy", npy_bytes("(2, 3)", "<f8", 48)),
            ("qpos.npy", npy_bytes("(2, 16)", "<f8", 256)),
        ]),
    )
    .unwrap();
    let out = d.path().join("o.npz");
    refused(
        &[
            "cvae",
            "sample",
            "--points",
            h,
            "--out",
            out.to_str().unwrap(),
        ],
        &["--points", "100000000000", "huge.npy"],
    );
    refused(
        &[
            "select",
            "--points",
            h,
            "--candidates",
            cands.to_str().unwrap(),
        ],
        &["huge.npy", "100000000000"],
    );
    refused(
        &[
            "select",
            "--points",
            ok.to_str().unwrap(),
            "--candidates",
            cands.to_str().unwrap(),
        ],
        &["c.npz", "pos.npy", "100000000000"],
    );
    let f32_huge = d.path().join("huge32.npy");
    std::fs::write(&f32_huge, npy_bytes("(100000000000, 3)", "<f4", 24)).unwrap();
    refused(
        &[
            "select",
            "--points",
            f32_huge.to_str().unwrap(),
            "--candidates",
            cands.to_str().unwrap(),
        ],
        &["huge32.npy"],
    );
}

// ---------------------------------------------------------------------------------------
// Controller parameters, eval overrides, training presets.

#[test]
fn burgess_parameters_and_eval_overrides_are_validated() {
    let d = tmp();
    for (toml, key) in [
        ("k_pos = nan\n", "k_pos"),
        ("max_ee_speed = -1.0\n", "max_ee_speed"),
        ("w_joint = inf\n", "w_joint"),
        (
            "preshape = [nan, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n",
            "preshape",
        ),
    ] {
        let p = write(d.path(), "b.toml", toml);
        refused(
            &[
                "eval",
                "--controller",
                "burgess",
                "--burgess-config",
                &p,
                "--trials-per-object",
                "1",
            ],
            &[key, "--burgess-config"],
        );
    }
    // Reach-follower parameters: a bad value names its key; a file given to another
    // controller is refused rather than silently ignored.
    for (toml, key) in [
        ("slow_fraction = 1.5\n", "slow_fraction"),
        ("lift_s = nan\n", "lift_s"),
        ("no_such_key = 1.0\n", "no_such_key"),
    ] {
        let p = write(d.path(), "f.toml", toml);
        refused(
            &[
                "eval",
                "--controller",
                "reach-follower",
                "--follower-config",
                &p,
                "--trials-per-object",
                "1",
            ],
            &[key, "--follower-config"],
        );
    }
    let p = write(d.path(), "f.toml", "slow_fraction = 0.03\n");
    refused(
        &[
            "eval",
            "--controller",
            "burgess",
            "--follower-config",
            &p,
            "--trials-per-object",
            "1",
        ],
        &["--follower-config", "reach-follower"],
    );
    refused(
        &[
            "eval",
            "--max-forward-speed",
            "nan",
            "--trials-per-object",
            "1",
        ],
        &["max_forward_speed"],
    );
    refused(
        &[
            "ppo",
            "eval",
            "--task",
            "pendulum",
            "--checkpoint",
            ".",
            "--episodes",
            "0",
        ],
        &["--episodes"],
    );
}

/// A file that was read but holds an invalid value is reported as invalid (file and key
/// named), not as unreadable.
#[test]
fn invalid_env_config_values_are_not_reported_as_unreadable_files() {
    let d = tmp();
    let p = write(d.path(), "env.toml", "[episode]\nlift_height = nan\n");
    let err = refused(
        &[
            "eval",
            "--controller",
            "zero",
            "--config",
            &p,
            "--trials-per-object",
            "1",
        ],
        &["--config", "env.toml", "episode.lift_height", "finite"],
    );
    assert!(!err.contains("cannot read"), "{err}");
    let missing = d.path().join("missing.toml");
    refused(
        &[
            "eval",
            "--controller",
            "zero",
            "--config",
            missing.to_str().unwrap(),
            "--trials-per-object",
            "1",
        ],
        &["--config", "missing.toml"],
    );
}

/// A policy's observation length must be the env config's: the shipped policy (58 entries)
/// under an env config with the reach plan observation (71) is refused before any trial.
#[test]
fn a_policy_under_an_env_config_of_another_observation_length_is_refused() {
    let d = tmp();
    let p = write(d.path(), "env.toml", "[observation]\nreach_plan = true\n");
    refused(
        &[
            "eval",
            "--ckpt",
            "models/policy-legacy",
            "--config",
            &p,
            "--objects",
            "test",
            "--trials-per-object",
            "1",
        ],
        &["58 observation entries", "71", "observation.reach_plan"],
    );
}

#[test]
fn eval_guidance_misuse_is_refused() {
    let base = [
        "eval",
        "--controller",
        "reach-follower",
        "--objects",
        "test",
        "--trials-per-object",
        "1",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> { [&base[..], extra].concat() };
    refused(
        &with(&["--guidance", "oracle"]),
        &["--guidance", "pipeline:PRESET.toml"],
    );
    refused(
        &with(&["--guidance", "pipeline:configs/train/no-such-preset.toml"]),
        &["--guidance pipeline:configs/train/no-such-preset.toml"],
    );
    // The preset's reach filter is for the link-4-horizontal robot, the run's is the legacy one.
    refused(
        &with(&[
            "--guidance",
            "pipeline:configs/train/ours-follower.toml",
            "--config",
            "configs/env-legacy-robot.toml",
        ]),
        &["[env.robot]", "--config"],
    );
}

#[test]
fn training_presets_with_bad_values_are_refused() {
    let d = tmp();
    let base = root().join("configs/fastgrasp.toml");
    for (extra, key) in [
        ("[warm_start.burgess]\nk_pos = nan\n", "k_pos"),
        (
            "[warm_start.reach_follower]\nslow_fraction = nan\n",
            "warm_start.reach_follower.slow_fraction",
        ),
        (
            "[warm_start.reach_follower.reach]\nstarts = 0\n",
            "warm_start.reach_follower.reach.starts",
        ),
        ("[ppo.runner]\nnum_envs = 1000000000\n", "num_envs"),
        ("[ppo.algorithm]\nlearning_rate = inf\n", "learning_rate"),
        ("[env.episode]\nlift_height = nan\n", "lift_height"),
    ] {
        let p = write(
            d.path(),
            "preset.toml",
            &format!("extends = {:?}\n{extra}", base.to_str().unwrap()),
        );
        let out = d.path().join("run");
        refused(
            &[
                "train",
                "--config",
                &p,
                "--out",
                out.to_str().unwrap(),
                "--no-progress",
            ],
            &[key],
        );
        assert!(!out.exists());
    }
}

// ---------------------------------------------------------------------------------------
// Synthesis config (`synth --config`): every range check names its key and the file, and the
// output folder is not created.

#[test]
fn synth_ids_the_source_does_not_hold_are_refused() {
    let d = tmp();
    let out = d.path().join("out");
    refused(
        &[
            "synth",
            "--objects",
            "primitives",
            "--ids",
            "no_such_object",
            "--out",
            out.to_str().unwrap(),
        ],
        &["no_such_object", "primitives", "prim_cube5"],
    );
    refused(
        &[
            "synth",
            "--objects",
            "primitives",
            "--ids",
            "prim_cube5,,prim_can7",
            "--out",
            out.to_str().unwrap(),
        ],
        &["--ids", "empty id"],
    );
    assert!(!out.exists(), "refused synth created {}", out.display());
}

#[test]
fn synth_config_values_out_of_range_are_refused() {
    let d = tmp();
    let cases: &[(&str, &str)] = &[
        ("[optimizer]\nfd_eps = nan\n", "optimizer.fd_eps"),
        (
            "[optimizer]\niterations = 1000000\n",
            "optimizer.iterations",
        ),
        ("[optimizer]\ndecay = 1.5\n", "optimizer.decay"),
        (
            "[optimizer]\nrmsprop_beta = 1.0\n",
            "optimizer.rmsprop_beta",
        ),
        ("[optimizer]\nfd_reuse = 3\n", "fd_reuse"),
        ("[optimizer]\nfd_cache = true\n", "fd_cache"),
        ("[surface]\nsamples = 10\n", "surface.samples"),
        ("[surface]\nclearance_m = 0.5\n", "surface.clearance_m"),
        ("[surface]\ncell_m = 0.0001\n", "surface.cell_m"),
        ("[energy]\npen = -1.0\n", "energy.pen"),
        (
            "[init]\napproach_axis = [0.0, 0.0, 0.0]\n",
            "init.approach_axis",
        ),
        ("[close]\nstep_m = 1.0\n", "close.step_m"),
        ("[resolve]\ntarget_m = nan\n", "resolve.target_m"),
        ("[diversity]\npos_m = -0.1\n", "diversity.pos_m"),
        (
            "[dataset]\ngrasps_per_object = 0\n",
            "dataset.grasps_per_object",
        ),
    ];
    for (i, (toml, key)) in cases.iter().enumerate() {
        let p = write(d.path(), &format!("synth{i}.toml"), toml);
        let out = d.path().join(format!("out{i}"));
        refused(
            &[
                "synth",
                "--objects",
                "train",
                "--limit",
                "1",
                "--config",
                &p,
                "--out",
                out.to_str().unwrap(),
            ],
            &[key, &p],
        );
        assert!(
            !out.exists(),
            "{key}: the refused run created {}",
            out.display()
        );
    }
}

/// `cvae eval`'s reach, refinement and picture flags: misuse is refused before any work, with
/// the flag named.
#[test]
fn cvae_eval_flag_misuse_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let pics = d.path().join("pics");
    let pics = pics.to_str().unwrap();
    for (args, names) in [
        (
            vec!["cvae", "eval", "--refine-reach-aware", "true"],
            vec!["--refine-reach-aware", "--refine"],
        ),
        (
            vec![
                "cvae",
                "eval",
                "--refine",
                "--refine-reach-aware",
                "true",
                "--no-reach",
            ],
            vec!["--no-reach"],
        ),
        (
            vec!["cvae", "eval", "--pictures", pics, "--no-reach"],
            vec!["--pictures", "--no-reach"],
        ),
        (
            vec!["cvae", "eval", "--pictures", pics, "--picture-size", "0"],
            vec!["--picture-size"],
        ),
        (
            vec!["cvae", "eval", "--preset", "configs/no-such-preset.toml"],
            vec!["--preset", "no-such-preset"],
        ),
    ] {
        refused(&args, &names);
    }
    assert!(!d.path().join("pics").exists(), "nothing written");
}

// ---------------------------------------------------------------------------------------
// The small tools and the demo: wrong counts, NaN/inf, empty clouds, unknown names, flags
// that leave nothing to run; the demo refuses before it generates or writes anything.

#[test]
fn hand_quality_reach_tables_and_demo_inputs_are_refused() {
    let d = tmp();
    let zeros15 = vec!["0"; 15].join(",");
    refused(
        &["hand", "fk", "--qpos", "1,2,3"],
        &["--qpos", "16", "got 3"],
    );
    refused(
        &["hand", "fk", "--qpos", &format!("nan,{zeros15}")],
        &["--qpos entry 0", "finite"],
    );
    refused(
        &["grasp", "reach", "--pos", "nan,0.7,0.8", "--rot", "0,0,0"],
        &["--pos entry 0", "finite"],
    );
    refused(
        &["grasp", "reach", "--pos", "0.1,0.7", "--rot", "0,0,0"],
        &["--pos", "3", "got 2"],
    );
    refused(
        &["grasp", "reach", "--pos", "0.1,0.7,0.8", "--rot", "0,inf,0"],
        &["--rot entry 1", "finite"],
    );
    let q = |name: &str, text: &str| write(d.path(), name, text);
    let hand = r#""thumb": [0,0,0], "fingers": [[0,0,0],[0,0,0],[0,0,0]], "palm_center": [0,0,0]"#;
    let empty = q(
        "empty.json",
        &format!(r#"{{"points": [], {hand}, "palm_normal": [0,0,1]}}"#),
    );
    refused(&["quality", "--input", &empty], &["points", "empty"]);
    let zero_normal = q(
        "zero.json",
        &format!(r#"{{"points": [[0,0,0.1],[0.1,0,0]], {hand}, "palm_normal": [0,0,0]}}"#),
    );
    refused(
        &["quality", "--input", &zero_normal],
        &["palm_normal", "non-zero"],
    );
    let cut = q("cut.json", r#"{"points": [[0,0,"#);
    refused(&["quality", "--input", &cut], &["cut.json", "quality JSON"]);
    refused(
        &["tables", "table9"],
        &["table9", "train, table1 or table2"],
    );
    refused(
        &["tables", "train", "--only", "wo-r-nothing"],
        &["wo-r-nothing", "wo-gdc-gwc"],
    );
    refused(
        &["tables", "table2", "--only", "wo-gdc"],
        &["--only", "tables train"],
    );
    let both = q(
        "both.toml",
        "[[table2.rows]]\nlabel = \"w/o GDC\"\nckpt = \"a\"\npreset = \"b.toml\"\n",
    );
    refused(
        &["tables", "train", "--config", &both],
        &["both.toml", "both `ckpt` and `preset`"],
    );
    let bad_tables = q("tables.toml", "bogus = 1\n");
    refused(
        &[
            "tables",
            "table1",
            "--config",
            &bad_tables,
            "--out",
            d.path().join("t").to_str().unwrap(),
        ],
        &["tables.toml", "bogus"],
    );
    let out = d.path().join("demo");
    let o = out.to_str().unwrap();
    refused(
        &["demo", "--out", o, "--trials-per-object", "0"],
        &["--trials-per-object 0"],
    );
    refused(
        &["demo", "--out", o, "--easy", "0", "--hard", "0"],
        &["--easy 0 --hard 0"],
    );
    let missing = d.path().join("no-policy");
    refused(
        &["demo", "--out", o, "--policy", missing.to_str().unwrap()],
        &["--policy", "no-policy", "--baseline"],
    );
    assert!(!out.exists(), "a refused demo wrote {o}");
}

/// A deploy loop at a rate other than the controller's 15 Hz (its env's physics_hz /
/// decimation) is refused before the loop starts, naming the key and the rate to set.
#[test]
fn a_deploy_loop_rate_other_than_the_controllers_is_refused() {
    let d = tmp();
    let p = write(d.path(), "deploy.toml", "[loop]\nrate_hz = 30.0\n");
    refused(
        &["deploy", "--config", &p, "--scripted", "--episodes", "1"],
        &["loop.rate_hz", "15"],
    );
}
