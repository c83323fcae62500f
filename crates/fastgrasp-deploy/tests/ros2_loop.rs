//! Sim in the loop over ROS 2 (feature `ros2`): the simulator bridge (`fastgrasp-bridge`, a
//! second process) and the deploy loop (this process) talk over DDS on loopback only.
//! (a) A whole episode runs at 15 Hz in real time with the scripted baseline in the loop and
//!     zero watchdog trips.
//! (b) The bridge stops publishing 2 s in: the first tick after the watchdog deadline (0.1 s)
//!     sends zero base velocity — within one period (1/15 s) of the deadline — and the bridge
//!     receives that zero command within two of its periods of that send (it looks once per
//!     period, and a command sent in the instant of a look is seen a look later).
#![cfg(feature = "ros2")]

use std::process::{Child, Command, Stdio};

use fastgrasp_deploy::ros2::Ros2Robot;
use fastgrasp_deploy::*;
use fastgrasp_env::HeuristicGuidance;

/// The two tests are real-time loops (two processes each, 15 Hz): run side by side on a
/// 2-core machine they starve each other's DDS threads — in 2 of 4 parallel runs one sensor
/// sample or command arrived a whole period late (a watchdog trip in the healthy run, or the
/// bridge seeing the stop 0.266 s after its last publication) — so they take turns.
static REAL_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn real_time_slot() -> std::sync::MutexGuard<'static, ()> {
    REAL_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

struct Bridge(Child);
impl Drop for Bridge {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn config(domain: u16, episode_timeout_s: f64) -> (DeployConfig, tempfile::TempPath) {
    let mut cfg = DeployConfig::default();
    cfg.topics.domain_id = domain;
    cfg.control.episode_timeout_s = episode_timeout_s;
    let mut f = tempfile::NamedTempFile::new().unwrap();
    std::io::Write::write_all(&mut f, toml::to_string(&cfg).unwrap().as_bytes()).unwrap();
    (cfg, f.into_temp_path())
}

fn spawn_bridge(cfg_path: &std::path::Path, extra: &[&str]) -> Bridge {
    let child = Command::new(env!("CARGO_BIN_EXE_fastgrasp-bridge"))
        .arg("--config")
        .arg(cfg_path)
        .args(["--episodes", "1", "--max-s", "60"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start fastgrasp-bridge");
    Bridge(child)
}

fn bridge_report(b: Bridge) -> serde_json::Value {
    let mut b = b;
    let mut out = String::new();
    let mut child = std::mem::replace(
        &mut b.0,
        Command::new("true").spawn().expect("placeholder process"),
    );
    let status = child.wait().unwrap();
    std::io::Read::read_to_string(&mut child.stdout.take().unwrap(), &mut out).unwrap();
    assert!(status.success(), "bridge failed: {out}");
    serde_json::from_str(out.lines().last().unwrap_or("{}")).unwrap()
}

fn run_loop(cfg: &DeployConfig) -> LoopReport {
    let model = RobotModel::from_env_config(&cfg.env_config().unwrap()).unwrap();
    let mut ctl = ScriptedBaseline::new(&model, Default::default());
    let io = Ros2Robot::connect(&cfg.topics).unwrap().io();
    DeployLoop {
        cfg,
        model: &model,
        controller: &mut ctl,
        guidance: &mut HeuristicGuidance,
        record: true,
    }
    .run(io)
    .unwrap()
}

#[test]
fn whole_episode_over_dds_at_15_hz_without_watchdog_trips() {
    let _slot = real_time_slot();
    let (cfg, path) = config(41, 20.0);
    let bridge = spawn_bridge(&path, &[]);
    let r = run_loop(&cfg);
    let b = bridge_report(bridge);
    eprintln!(
        "loop: {} ticks, step p50 {:.3} ms p99 {:.3} ms, jitter p50 {:.3} ms p99 {:.3} ms max {:.3} ms, {} deadline misses; bridge {b}",
        r.ticks,
        r.p50_step_ms,
        r.p99_step_ms,
        r.jitter_p50_ms,
        r.jitter_p99_ms,
        r.jitter_max_ms,
        r.deadline_misses
    );
    assert_eq!(r.episodes, 1);
    assert_ne!(r.results[0].reason, "loop_timeout", "{:?}", r.results);
    assert_eq!(r.watchdog_trips, 0, "watchdog tripped during a healthy run");
    assert!(
        r.results[0].cloud_points > 0,
        "the guidance saw the bridge's cloud"
    );
    // 8 s episode at 15 Hz ≈ 120 ticks (a few more: discovery, the end signal).
    assert!(r.ticks >= 100, "{} ticks", r.ticks);
    assert_eq!(b["episodes"], 1);
    assert!(b["steps"].as_u64().unwrap() >= 100, "{b}");
    // Real time: ticks start on schedule.
    assert!(r.jitter_p99_ms < 20.0, "jitter p99 {} ms", r.jitter_p99_ms);
}

#[test]
fn silent_bridge_stops_the_base_within_one_period() {
    let _slot = real_time_slot();
    let (cfg, path) = config(42, 4.0);
    let bridge = spawn_bridge(&path, &["--silence-after-s", "2"]);
    let r = run_loop(&cfg);
    let b = bridge_report(bridge);
    let period = cfg.control.period();
    let deadline = cfg.watchdog.deadline_s;
    assert!(r.watchdog_trips >= 1, "no trip: {r:?}");
    let last_fresh = r
        .stamp_log
        .iter()
        .map(|&(_, s)| s)
        .filter(|s| s.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    // The base was moving before the silence.
    assert!(r.sent_log.iter().any(|(_, s)| s.base[0] > 0.05));
    // First tick past the deadline: zero base, and every tick after it.
    let k = r
        .sent_log
        .iter()
        .position(|(t, _)| *t > last_fresh + deadline)
        .expect("ticks after the deadline");
    let (t_stop, _) = r.sent_log[k];
    for (t, s) in &r.sent_log[k..] {
        assert_eq!(
            s.base,
            [0.0, 0.0],
            "base command at t = {t:.3} s after the silence"
        );
    }
    let delay = t_stop - (last_fresh + deadline);
    eprintln!(
        "last sensor sample at {last_fresh:.3} s, zero base sent {delay:.4} s after the deadline; bridge saw it {:?} s after its last publication",
        b["first_zero_base_after_silence_s"]
    );
    assert!(
        delay <= period + 0.005,
        "stopped {delay} s after the deadline"
    );
    let seen = b["first_zero_base_after_silence_s"]
        .as_f64()
        .expect("the bridge received a zero base command");
    // The bridge's view: the loop's send time plus up to two bridge periods. It looks once per
    // period, and a command published in the same instant as one of its looks is only handed
    // over by the DDS reader a look later: measured 0.2667 s = 0.1 + 0.0333 + 2 × 1/15 s in
    // 1 of 4 serial runs, 0.2 s in the others.
    assert!(
        seen <= deadline + delay + 2.0 * period + 0.02,
        "bridge saw zero base after {seen} s"
    );
}
