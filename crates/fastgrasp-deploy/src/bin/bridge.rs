//! `fastgrasp-bridge`: the simulator as the robot on ROS 2 (feature `ros2`), for the deploy
//! loop to drive over DDS on loopback. Prints one JSON object (its report) as its last line.
//!
//! ```text
//! fastgrasp-bridge [--config configs/deploy.toml] [--episodes N] [--silence-after-s S] [--max-s T]
//! ```

use fastgrasp_deploy::ros2::{BridgeOptions, run_bridge};
use fastgrasp_deploy::{DeployConfig, DeployError, Result};

fn parse() -> Result<(DeployConfig, BridgeOptions)> {
    let mut cfg = DeployConfig::default();
    let mut opts = BridgeOptions {
        episodes: 0,
        silence_after_s: None,
        max_s: 120.0,
    };
    let mut args = std::env::args().skip(1);
    let num = |flag: &str, v: Option<String>| -> Result<f64> {
        let v = v.ok_or_else(|| DeployError::arg(flag, "needs a value"))?;
        v.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite() && *x >= 0.0)
            .ok_or_else(|| {
                DeployError::arg(format!("{flag} {v}"), "expected a non-negative number")
            })
    };
    while let Some(a) = args.next() {
        match a.as_str() {
            "--config" => {
                let p = args
                    .next()
                    .ok_or_else(|| DeployError::arg("--config", "needs a file"))?;
                cfg = DeployConfig::from_toml_file(std::path::Path::new(&p))?;
            }
            "--episodes" => opts.episodes = num("--episodes", args.next())?.max(1.0) as u32,
            "--silence-after-s" => {
                opts.silence_after_s = Some(num("--silence-after-s", args.next())?)
            }
            "--max-s" => opts.max_s = num("--max-s", args.next())?,
            "-h" | "--help" => {
                println!(
                    "fastgrasp-bridge [--config F] [--episodes N] [--silence-after-s S] [--max-s T]"
                );
                std::process::exit(0);
            }
            other => {
                return Err(DeployError::arg(
                    format!("`{other}`"),
                    "unknown argument (see --help)",
                ));
            }
        }
    }
    if opts.episodes == 0 {
        opts.episodes = cfg.control.episodes;
    }
    Ok((cfg, opts))
}

fn main() {
    fastgrasp_sim::mj_log::route_mujoco_log();
    let result = parse().and_then(|(cfg, opts)| run_bridge(&cfg, opts));
    match result {
        Ok(r) => println!("{}", serde_json::to_string(&r).unwrap_or_default()),
        Err(e) => {
            eprintln!("error: {e}");
            println!(
                "{}",
                serde_json::json!({"ok": false, "error": e.to_string()})
            );
            std::process::exit(1);
        }
    }
}
