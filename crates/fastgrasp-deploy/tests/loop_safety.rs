//! The loop's safety on dummy robot pieces (no simulator): a controller emitting NaN never
//! reaches the robot (the NaN guard holds the last good command, counted), the loop ends an
//! episode the robot never closes at `loop.episode_timeout_s`, and every base command respects
//! the 1.3 m/s / 1.0 rad/s clamp.

use fastgrasp_deploy::dummy::DummySensors;
use fastgrasp_deploy::sensors::EpisodeStatus;
use fastgrasp_deploy::*;
use fastgrasp_env::{EnvConfig, HeuristicGuidance};

#[test]
fn nan_actions_are_rejected_and_commands_stay_in_limits() {
    let mut cfg = DeployConfig::default();
    cfg.control.episode_timeout_s = 2.0;
    let model = RobotModel::from_env_config(&EnvConfig::default()).unwrap();
    let sensors = DummySensors {
        cloud: vec![[2.2, 0.6, 0.7], [2.25, 0.62, 0.75]],
        episode: EpisodeStatus {
            id: 1,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut k = 0u32;
    let mut ctl = (
        "nan-every-3rd".to_string(),
        move |_: &[f32], a: &mut [f32]| {
            k += 1;
            a.fill(if k.is_multiple_of(3) { f32::NAN } else { 1.0 });
            Ok(())
        },
    );
    let io = RobotIo {
        sinks: RobotSinks {
            base: Box::new(DummySink::<2>::default()),
            arm: Box::new(DummySink::<5>::default()),
            hand: Box::new(DummySink::<16>::default()),
        },
        sensors: Box::new(sensors),
    };
    let r = DeployLoop {
        cfg: &cfg,
        model: &model,
        controller: &mut ctl,
        guidance: &mut HeuristicGuidance,
        record: true,
    }
    .run(io)
    .unwrap();
    assert_eq!(r.results[0].reason, "loop_timeout");
    assert!(r.nan_rejections > 0);
    for (_, s) in &r.sent_log {
        assert!(
            s.base
                .iter()
                .chain(&s.arm)
                .chain(&s.hand)
                .all(|v| v.is_finite())
        );
        assert!(
            (0.0..=1.3).contains(&s.base[0]) && s.base[1].abs() <= 1.0,
            "{:?}",
            s.base
        );
    }
    assert_eq!(r.watchdog_trips, 0);
}
