//! The simulator as the robot on ROS 2 (the bridge node): publishes joint states, base velocity,
//! odometry, tactile bits, the tracked object, the object cloud and the episode signal on the
//! configured topics at the loop rate, and steps the physics one policy period per tick with the
//! newest commands received. Physics starts with the first command (so discovery time does
//! not eat into the episode).

use fastgrasp_core::HAND_DOF;
use ros2_client::{Node, Publisher, Subscription};

use super::msgs;
use super::node::{loopback_node, topic};
use crate::clock::{Clock, WallClock};
use crate::config::DeployConfig;
use crate::error::{DeployError, Result};
use crate::sim::SimRobot;

/// Options of a bridge run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BridgeOptions {
    /// Episodes to simulate before exiting.
    pub episodes: u32,
    /// Stop publishing every sensor stream this long after the first command (s): the
    /// watchdog test. `None`: publish throughout.
    pub silence_after_s: Option<f64>,
    /// Exit after this long in any case (s, wall clock).
    pub max_s: f64,
}

/// What the bridge did.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct BridgeReport {
    pub episodes: u32,
    pub successes: u32,
    pub steps: u64,
    pub commands_received: u64,
    /// Commands rejected (wrong length or non-finite).
    pub commands_rejected: u64,
    /// Base commands received after the sensors went silent, and the first zero one's delay
    /// after the last sensor publication (s).
    pub first_zero_base_after_silence_s: Option<f64>,
}

struct Pubs {
    joints: Publisher<msgs::JointState>,
    base_velocity: Publisher<msgs::Twist>,
    odometry: Publisher<msgs::Pose2D>,
    tactile: Publisher<msgs::Tactile>,
    object: Publisher<msgs::ObjectEstimate>,
    cloud: Publisher<msgs::PointCloud2>,
    episode: Publisher<msgs::EpisodeStatus>,
}

fn publisher<M: serde::Serialize>(
    n: &mut Node,
    name: &str,
    pkg: &str,
    ty: &str,
) -> Result<Publisher<M>> {
    let t = topic(n, name, pkg, ty)?;
    n.create_publisher(&t, None)
        .map_err(|e| DeployError::ros2(format!("publisher {name}"), format!("{e:?}")))
}

fn subscription<M: 'static>(
    n: &mut Node,
    name: &str,
    pkg: &str,
    ty: &str,
) -> Result<Subscription<M>> {
    let t = topic(n, name, pkg, ty)?;
    n.create_subscription(&t, None)
        .map_err(|e| DeployError::ros2(format!("subscription {name}"), format!("{e:?}")))
}

/// Run the bridge until `opts.episodes` episodes ended (and their status was published for
/// `cfg.sim.end_pause_s`) or `opts.max_s` passed.
pub fn run_bridge(cfg: &DeployConfig, opts: BridgeOptions) -> Result<BridgeReport> {
    let sim = SimRobot::new(cfg)?;
    let topics = &cfg.topics;
    let mut node = loopback_node(topics.domain_id, "sim_bridge")?;
    let n = &mut node;
    let pubs = Pubs {
        joints: publisher(n, &topics.joint_states, "sensor_msgs", "JointState")?,
        base_velocity: publisher(n, &topics.base_velocity, "geometry_msgs", "Twist")?,
        odometry: publisher(n, &topics.odometry, "geometry_msgs", "Pose2D")?,
        tactile: publisher(n, &topics.tactile, "fastgrasp_msgs", "Tactile")?,
        object: publisher(n, &topics.object, "fastgrasp_msgs", "ObjectEstimate")?,
        cloud: publisher(n, &topics.cloud, "sensor_msgs", "PointCloud2")?,
        episode: publisher(n, &topics.episode, "fastgrasp_msgs", "EpisodeStatus")?,
    };
    let base_sub: Subscription<msgs::Twist> =
        subscription(n, &topics.base_cmd, "geometry_msgs", "Twist")?;
    let arm_sub: Subscription<msgs::JointState> =
        subscription(n, &topics.arm_cmd, "sensor_msgs", "JointState")?;
    let hand_sub: Subscription<msgs::JointState> =
        subscription(n, &topics.hand_cmd, "sensor_msgs", "JointState")?;

    let mut clock = WallClock::default();
    let period = cfg.control.period();
    let mut next = clock.now();
    let mut report = BridgeReport::default();
    let mut started_at: Option<f64> = None;
    let mut last_publish = 0.0;
    let mut cloud: Option<(u64, msgs::PointCloud2)> = None;
    let mut counted_done: Option<u64> = None;
    let mut finished_at: Option<f64> = None;
    let mut tick: u64 = 0;
    loop {
        clock.wait_until(next);
        let now = clock.now();
        if now > opts.max_s {
            break;
        }
        // Commands: keep the newest valid one of each channel.
        {
            let mut core = sim.core();
            while let Ok(Some((m, _))) = base_sub.take() {
                report.commands_received += 1;
                let v = [m.linear.x, m.angular.z];
                if v.iter().all(|x| x.is_finite()) {
                    core.set_base(v);
                    let silent = started_at
                        .zip(opts.silence_after_s)
                        .is_some_and(|(s0, d)| now - s0 > d);
                    if silent && v == [0.0, 0.0] && report.first_zero_base_after_silence_s.is_none()
                    {
                        report.first_zero_base_after_silence_s = Some(now - last_publish);
                    }
                } else {
                    report.commands_rejected += 1;
                }
                started_at.get_or_insert(now);
            }
            while let Ok(Some((m, _))) = arm_sub.take() {
                report.commands_received += 1;
                match <[f64; 5]>::try_from(m.position.as_slice()) {
                    Ok(v) if v.iter().all(|x| x.is_finite()) => core.set_arm(v),
                    _ => report.commands_rejected += 1,
                }
            }
            while let Ok(Some((m, _))) = hand_sub.take() {
                report.commands_received += 1;
                match <[f64; HAND_DOF]>::try_from(m.position.as_slice()) {
                    Ok(v) if v.iter().all(|x| x.is_finite()) => core.set_hand(v),
                    _ => report.commands_rejected += 1,
                }
            }
        }
        // Physics: one policy period per tick once the loop is talking to us; no new episode
        // after the last one.
        {
            let mut core = sim.core();
            let last_done = report.episodes >= opts.episodes;
            if started_at.is_some() && !last_done {
                core.advance()?;
                report.steps += 1;
            }
            let st = core.status().clone();
            if st.done && counted_done != Some(st.id) {
                counted_done = Some(st.id);
                report.episodes += 1;
                report.successes += st.success as u32;
                if report.episodes >= opts.episodes {
                    finished_at = Some(now);
                }
            }
            if cloud.as_ref().is_none_or(|(id, _)| *id != st.id) && !st.done {
                let pts = core.capture_cloud()?;
                let h = msgs::Header {
                    stamp: msgs::Time::from_secs(now),
                    frame_id: "odom".into(),
                };
                cloud = Some((st.id, msgs::PointCloud2::from_points(h, &pts)));
            }
        }
        if finished_at.is_some_and(|t| now - t > cfg.sim.end_pause_s) {
            break;
        }
        // Sensors.
        let silent = started_at
            .zip(opts.silence_after_s)
            .is_some_and(|(s0, d)| now - s0 > d);
        if !silent {
            let core = sim.core();
            let m = *core.measurements();
            let st = core.status().clone();
            drop(core);
            let header = |frame: &str| msgs::Header {
                stamp: msgs::Time::from_secs(now),
                frame_id: frame.into(),
            };
            let mut position = m.q_arm.to_vec();
            position.extend_from_slice(&m.q_hand);
            // Publish failures (window full) are dropped: fresh data follows next tick.
            let _ = pubs.joints.publish(msgs::JointState {
                header: header("base"),
                position,
                ..Default::default()
            });
            let _ = pubs.base_velocity.publish(msgs::Twist {
                linear: msgs::Vector3 {
                    x: m.v_f,
                    ..Default::default()
                },
                angular: msgs::Vector3 {
                    z: m.v_y,
                    ..Default::default()
                },
            });
            let _ = pubs.odometry.publish(msgs::Pose2D {
                x: m.base_pose[0],
                y: m.base_pose[1],
                theta: m.base_pose[2],
            });
            let _ = pubs.tactile.publish(msgs::Tactile {
                header: header("hand"),
                contact: m.contacts,
            });
            let _ = pubs.object.publish(msgs::ObjectEstimate {
                header: header("wrist_cam"),
                position: msgs::Point {
                    x: m.obj_cam[0],
                    y: m.obj_cam[1],
                    z: m.obj_cam[2],
                },
                palm_distance: m.obj_palm_dist,
            });
            let _ = pubs.episode.publish(msgs::EpisodeStatus {
                id: st.id,
                done: st.done,
                success: st.success,
                reason: st.reason.clone(),
            });
            if tick.is_multiple_of(3)
                && let Some((_, c)) = cloud.as_ref()
            {
                let _ = pubs.cloud.publish(c.clone());
            }
            last_publish = now;
        }
        tick += 1;
        next += period;
        if clock.now() > next + period {
            next = clock.now();
        }
    }
    Ok(report)
}
