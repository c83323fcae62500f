//! The robot over ROS 2: publishers for the three command channels (Twist, JointState ×2) and
//! subscriptions for every sensor stream, drained without blocking at each read; a sample's
//! stamp is its arrival time on the loop's wall clock (no clock sync with the robot needed).

use ros2_client::{Node, Publisher, Subscription};
use serde::de::DeserializeOwned;

use super::msgs;
use super::node::{loopback_node, topic};
use crate::clock::{Clock, WallClock};
use crate::command::CommandSink;
use crate::config::TopicsConfig;
use crate::error::{DeployError, Result};
use crate::sensors::*;
use crate::stack::RobotSinks;

/// A subscription and its newest sample with the arrival time (s).
struct Latest<M: 'static> {
    sub: Subscription<M>,
    last: Option<(f64, M)>,
}

impl<M: 'static + DeserializeOwned> Latest<M> {
    fn drain(&mut self, now: f64) -> Option<&(f64, M)> {
        while let Ok(Some((m, _))) = self.sub.take() {
            self.last = Some((now, m));
        }
        self.last.as_ref()
    }
}

fn subscribe<M: 'static>(node: &mut Node, name: &str, pkg: &str, ty: &str) -> Result<Latest<M>> {
    let t = topic(node, name, pkg, ty)?;
    let sub = node
        .create_subscription::<M>(&t, None)
        .map_err(|e| DeployError::ros2(format!("subscribe {name}"), format!("{e:?}")))?;
    Ok(Latest { sub, last: None })
}

/// The deploy side of the ROS 2 transport.
pub struct Ros2Robot {
    node: Node,
    clock: WallClock,
    base: Publisher<msgs::Twist>,
    arm: Publisher<msgs::JointState>,
    hand: Publisher<msgs::JointState>,
    joints: Latest<msgs::JointState>,
    base_velocity: Latest<msgs::Twist>,
    odometry: Latest<msgs::Pose2D>,
    tactile: Latest<msgs::Tactile>,
    object: Latest<msgs::ObjectEstimate>,
    cloud: Latest<msgs::PointCloud2>,
    episode: Latest<msgs::EpisodeStatus>,
    estop: Latest<msgs::Bool>,
    /// Arrival time of the first status of the current episode id.
    episode_seen: Option<(u64, f64)>,
}

impl Ros2Robot {
    /// Join DDS domain `topics.domain_id` on loopback and open every topic of `topics`.
    pub fn connect(topics: &TopicsConfig) -> Result<Self> {
        let mut node = loopback_node(topics.domain_id, "deploy")?;
        let n = &mut node;
        let base_t = topic(n, &topics.base_cmd, "geometry_msgs", "Twist")?;
        let arm_t = topic(n, &topics.arm_cmd, "sensor_msgs", "JointState")?;
        let hand_t = topic(n, &topics.hand_cmd, "sensor_msgs", "JointState")?;
        let publish_err = |e| DeployError::ros2("publisher", format!("{e:?}"));
        let base = n.create_publisher(&base_t, None).map_err(publish_err)?;
        let arm = n.create_publisher(&arm_t, None).map_err(publish_err)?;
        let hand = n.create_publisher(&hand_t, None).map_err(publish_err)?;
        Ok(Ros2Robot {
            joints: subscribe(n, &topics.joint_states, "sensor_msgs", "JointState")?,
            base_velocity: subscribe(n, &topics.base_velocity, "geometry_msgs", "Twist")?,
            odometry: subscribe(n, &topics.odometry, "geometry_msgs", "Pose2D")?,
            tactile: subscribe(n, &topics.tactile, "fastgrasp_msgs", "Tactile")?,
            object: subscribe(n, &topics.object, "fastgrasp_msgs", "ObjectEstimate")?,
            cloud: subscribe(n, &topics.cloud, "sensor_msgs", "PointCloud2")?,
            episode: subscribe(n, &topics.episode, "fastgrasp_msgs", "EpisodeStatus")?,
            estop: subscribe(n, &topics.estop, "std_msgs", "Bool")?,
            base,
            arm,
            hand,
            clock: WallClock::default(),
            episode_seen: None,
            node,
        })
    }

    /// Command sinks (publishers) and sensors (this robot) for the loop.
    pub fn io(self) -> crate::RobotIo {
        let Ros2Robot {
            node,
            clock,
            base,
            arm,
            hand,
            joints,
            base_velocity,
            odometry,
            tactile,
            object,
            cloud,
            episode,
            estop,
            episode_seen,
        } = self;
        let sensors = Ros2Sensors {
            _node: node,
            clock,
            joints,
            base_velocity,
            odometry,
            tactile,
            object,
            cloud,
            episode,
            estop,
            episode_seen,
        };
        crate::RobotIo {
            sinks: RobotSinks {
                base: Box::new(BasePub(base)),
                arm: Box::new(JointPub(arm, "arm")),
                hand: Box::new(JointPub(hand, "hand")),
            },
            sensors: Box::new(sensors),
        }
    }
}

/// Base command publisher: geometry_msgs/Twist, linear.x = v_f, angular.z = v_y.
struct BasePub(Publisher<msgs::Twist>);

impl CommandSink<2> for BasePub {
    fn send(&mut self, _t: f64, cmd: [f64; 2]) -> [f64; 2] {
        let m = msgs::Twist {
            linear: msgs::Vector3 {
                x: cmd[0],
                ..Default::default()
            },
            angular: msgs::Vector3 {
                z: cmd[1],
                ..Default::default()
            },
        };
        // A failed publish (send window full) is dropped: the next tick sends again.
        let _ = self.0.publish(m);
        cmd
    }
}

/// Joint position command publisher: sensor_msgs/JointState with `position` only.
struct JointPub(Publisher<msgs::JointState>, &'static str);

impl<const N: usize> CommandSink<N> for JointPub {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let m = msgs::JointState {
            header: msgs::Header {
                stamp: msgs::Time::from_secs(t),
                frame_id: self.1.into(),
            },
            position: cmd.to_vec(),
            ..Default::default()
        };
        let _ = self.0.publish(m);
        cmd
    }
}

/// The sensor side (keeps the node alive).
struct Ros2Sensors {
    _node: Node,
    clock: WallClock,
    joints: Latest<msgs::JointState>,
    base_velocity: Latest<msgs::Twist>,
    odometry: Latest<msgs::Pose2D>,
    tactile: Latest<msgs::Tactile>,
    object: Latest<msgs::ObjectEstimate>,
    cloud: Latest<msgs::PointCloud2>,
    episode: Latest<msgs::EpisodeStatus>,
    estop: Latest<msgs::Bool>,
    episode_seen: Option<(u64, f64)>,
}

impl JointStateSource for Ros2Sensors {
    fn joint_positions(&mut self) -> Option<Stamped<JointPositions>> {
        let now = self.clock.now();
        let (t, m) = self.joints.drain(now)?;
        if m.position.len() != 21 {
            return None; // not a FastGrasp joint state (5 arm + 16 hand)
        }
        let mut j = JointPositions::default();
        j.arm.copy_from_slice(&m.position[..5]);
        j.hand.copy_from_slice(&m.position[5..21]);
        Some(Stamped { t: *t, value: j })
    }
}
impl BaseVelocitySource for Ros2Sensors {
    fn base_velocity(&mut self) -> Option<Stamped<[f64; 2]>> {
        let now = self.clock.now();
        let (t, m) = self.base_velocity.drain(now)?;
        Some(Stamped {
            t: *t,
            value: [m.linear.x, m.angular.z],
        })
    }
}
impl TactileSource for Ros2Sensors {
    fn tactile(&mut self) -> Option<Stamped<[bool; 9]>> {
        let now = self.clock.now();
        let (t, m) = self.tactile.drain(now)?;
        Some(Stamped {
            t: *t,
            value: m.contact,
        })
    }
}
impl ObjectSource for Ros2Sensors {
    fn object(&mut self) -> Option<Stamped<ObjectEstimate>> {
        let now = self.clock.now();
        let (t, m) = self.object.drain(now)?;
        Some(Stamped {
            t: *t,
            value: ObjectEstimate {
                in_camera: [m.position.x, m.position.y, m.position.z],
                palm_distance: m.palm_distance,
            },
        })
    }
}
impl OdometrySource for Ros2Sensors {
    fn base_pose(&mut self) -> Option<Stamped<[f64; 3]>> {
        let now = self.clock.now();
        let (t, m) = self.odometry.drain(now)?;
        Some(Stamped {
            t: *t,
            value: [m.x, m.y, m.theta],
        })
    }
}
impl DepthCloudSource for Ros2Sensors {
    /// The newest cloud that arrived after the current episode's first status.
    fn capture_cloud(&mut self) -> Result<Vec<[f64; 3]>> {
        let now = self.clock.now();
        let since = self.episode_seen.map_or(f64::INFINITY, |(_, t)| t);
        match self.cloud.drain(now) {
            Some((t, m)) if *t >= since => m.to_points(),
            _ => Err(DeployError::Sensor {
                stream: "wrist camera".into(),
                msg: "no point cloud received on the cloud topic since the episode started".into(),
            }),
        }
    }
}
impl EpisodeSource for Ros2Sensors {
    fn episode(&mut self) -> Option<EpisodeStatus> {
        let now = self.clock.now();
        let (_, m) = self.episode.drain(now)?;
        let m = m.clone();
        if self.episode_seen.is_none_or(|(id, _)| id != m.id) {
            self.episode_seen = Some((m.id, now));
        }
        Some(EpisodeStatus {
            id: m.id,
            done: m.done,
            success: m.success,
            reason: m.reason,
        })
    }
}
impl EStopSource for Ros2Sensors {
    fn estop(&mut self) -> bool {
        let now = self.clock.now();
        self.estop.drain(now).is_some_and(|(_, m)| m.data)
    }
}
impl Clock for Ros2Sensors {
    fn now(&self) -> f64 {
        self.clock.now()
    }
    fn wait_until(&mut self, t: f64) {
        self.clock.wait_until(t)
    }
}
