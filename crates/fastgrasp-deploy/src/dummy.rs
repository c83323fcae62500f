//! `Dummy*` robot pieces for tests: sensors that report set values (stamped when set), a
//! manually advanced clock.

use std::cell::Cell;

use crate::clock::Clock;
use crate::sensors::*;

/// A clock that only moves when told (`wait_until` jumps to the target).
#[derive(Debug, Default)]
pub struct DummyClock {
    t: Cell<f64>,
}

impl Clock for DummyClock {
    fn now(&self) -> f64 {
        self.t.get()
    }
    fn wait_until(&mut self, t: f64) {
        if t > self.t.get() {
            self.t.set(t);
        }
    }
}

/// Sensors holding fixed values; every read returns the value with the stamp it was set at.
/// `silent = true` makes the streams report no fresh data (the stamp stays), as a sensor that
/// stopped publishing.
#[derive(Debug, Default)]
pub struct DummySensors {
    pub clock: DummyClock,
    pub joints: JointPositions,
    pub base_velocity: [f64; 2],
    pub tactile: [bool; 9],
    pub object: ObjectEstimate,
    pub base_pose: [f64; 3],
    pub cloud: Vec<[f64; 3]>,
    pub episode: EpisodeStatus,
    pub estop: bool,
    pub silent: bool,
    /// Stamp of the last fresh read (s).
    pub last_stamp: Cell<f64>,
}

impl DummySensors {
    fn stamp<T>(&self, value: T) -> Option<Stamped<T>> {
        if !self.silent {
            self.last_stamp.set(self.clock.now());
        }
        Some(Stamped {
            t: self.last_stamp.get(),
            value,
        })
    }
}

impl JointStateSource for DummySensors {
    fn joint_positions(&mut self) -> Option<Stamped<JointPositions>> {
        self.stamp(self.joints)
    }
}
impl BaseVelocitySource for DummySensors {
    fn base_velocity(&mut self) -> Option<Stamped<[f64; 2]>> {
        self.stamp(self.base_velocity)
    }
}
impl TactileSource for DummySensors {
    fn tactile(&mut self) -> Option<Stamped<[bool; 9]>> {
        self.stamp(self.tactile)
    }
}
impl ObjectSource for DummySensors {
    fn object(&mut self) -> Option<Stamped<ObjectEstimate>> {
        self.stamp(self.object)
    }
}
impl OdometrySource for DummySensors {
    fn base_pose(&mut self) -> Option<Stamped<[f64; 3]>> {
        self.stamp(self.base_pose)
    }
}
impl DepthCloudSource for DummySensors {
    fn capture_cloud(&mut self) -> crate::Result<Vec<[f64; 3]>> {
        Ok(self.cloud.clone())
    }
}
impl EpisodeSource for DummySensors {
    fn episode(&mut self) -> Option<EpisodeStatus> {
        Some(self.episode.clone())
    }
}
impl EStopSource for DummySensors {
    fn estop(&mut self) -> bool {
        self.estop
    }
}
impl Clock for DummySensors {
    fn now(&self) -> f64 {
        self.clock.now()
    }
    fn wait_until(&mut self, t: f64) {
        self.clock.wait_until(t)
    }
}
