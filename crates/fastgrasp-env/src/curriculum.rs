//! The training curriculum (issue 10, docs/decisions.md "curriculum"): a difficulty
//! d ∈ [0, 1] interpolates the object's start distance and the base's speed limits from easy
//! start values (d = 0) to the paper's settings (d = 1, §III Simulation/Robot Setup), and
//! rises one level each time the training success rate over a window of episodes reaches a
//! threshold. Evaluation always runs at d = 1 (a single [`crate::FastGraspEnv`] defaults to it).

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

use crate::config::{RobotConfig, SceneConfig};

/// Curriculum parameters (`[env.curriculum]`). Disabled by default: the env then runs the
/// paper's settings only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurriculumConfig {
    /// Use the curriculum in vectorized training envs.
    pub enabled: bool,
    /// Number of levels (≥ 2); level k has difficulty d = k / (levels − 1).
    pub levels: u32,
    /// Object x range at d = 0 (m in front of the robot's start; the paper's range at d = 1
    /// is `scene.object_x`).
    pub start_object_x: [f64; 2],
    /// Fraction of `robot.max_forward_speed` and `robot.max_yaw_rate` allowed at d = 0.
    pub start_speed_scale: f64,
    /// Training success rate over `window` episodes that promotes to the next level.
    pub promote_success: f64,
    /// Episodes in the promotion window (counted from the last promotion).
    pub window: usize,
}

impl Default for CurriculumConfig {
    fn default() -> Self {
        CurriculumConfig {
            enabled: false,
            levels: 5,
            start_object_x: [0.7, 0.9],
            start_speed_scale: 0.3,
            promote_success: 0.25,
            window: 240,
        }
    }
}

impl CurriculumConfig {
    /// Ranges: levels ≥ 2, 0 < speed scale ≤ 1, start x ≥ 0.3 m (ahead of the arm's reach
    /// at the start), 0 < threshold ≤ 1, window ≥ 1.
    pub fn validate(&self) -> fastgrasp_core::Result<()> {
        use fastgrasp_core::Error;
        if self.levels < 2 {
            return Err(Error::config("curriculum.levels", "must be >= 2"));
        }
        let x = self.start_object_x;
        if !(x[0].is_finite() && x[1].is_finite() && x[0] <= x[1] && x[0] >= 0.3) {
            return Err(Error::config(
                "curriculum.start_object_x",
                format!("must be [lo, hi] with 0.3 <= lo <= hi (m), got {x:?}"),
            ));
        }
        if !(self.start_speed_scale > 0.0 && self.start_speed_scale <= 1.0) {
            return Err(Error::config(
                "curriculum.start_speed_scale",
                "must be in (0, 1]",
            ));
        }
        if !(self.promote_success > 0.0 && self.promote_success <= 1.0) {
            return Err(Error::config(
                "curriculum.promote_success",
                "must be in (0, 1]",
            ));
        }
        if self.window == 0 {
            return Err(Error::config("curriculum.window", "must be >= 1"));
        }
        Ok(())
    }

    /// Difficulty of level `k` (clamped to the last level).
    pub fn difficulty(&self, level: u32) -> f64 {
        level.min(self.levels - 1) as f64 / (self.levels - 1) as f64
    }
}

fn lerp(a: f64, b: f64, d: f64) -> f64 {
    a + (b - a) * d
}

/// The object x range (m) at difficulty `d`: start range → `scene.object_x` linearly.
pub fn object_x_at(c: &CurriculumConfig, scene: &SceneConfig, d: f64) -> [f64; 2] {
    let d = d.clamp(0.0, 1.0);
    [
        lerp(c.start_object_x[0], scene.object_x[0], d),
        lerp(c.start_object_x[1], scene.object_x[1], d),
    ]
}

/// The robot limits at difficulty `d`: max forward speed and yaw rate scaled by
/// start_speed_scale → 1 linearly (acceleration time unchanged); everything else as given.
pub fn robot_at(c: &CurriculumConfig, robot: &RobotConfig, d: f64) -> RobotConfig {
    let s = lerp(c.start_speed_scale, 1.0, d.clamp(0.0, 1.0));
    RobotConfig {
        max_forward_speed: robot.max_forward_speed * s,
        max_yaw_rate: robot.max_yaw_rate * s,
        ..robot.clone()
    }
}

/// The promotion rule: the current level and the successes since the last promotion.
#[derive(Debug, Clone, PartialEq)]
pub struct CurriculumState {
    pub level: u32,
    recent: VecDeque<bool>,
}

impl CurriculumState {
    /// Start at `level`.
    pub fn new(level: u32) -> Self {
        CurriculumState {
            level,
            recent: VecDeque::new(),
        }
    }

    /// Record one finished training episode; returns the new level when this episode
    /// completed a window whose success rate reached the threshold (the window then restarts).
    pub fn record(&mut self, c: &CurriculumConfig, success: bool) -> Option<u32> {
        if self.level + 1 >= c.levels {
            return None;
        }
        self.recent.push_back(success);
        if self.recent.len() > c.window {
            self.recent.pop_front();
        }
        if self.recent.len() == c.window {
            let rate = self.recent.iter().filter(|s| **s).count() as f64 / c.window as f64;
            if rate >= c.promote_success {
                self.level += 1;
                self.recent.clear();
                return Some(self.level);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difficulty_one_is_the_papers_setting() {
        let c = CurriculumConfig::default();
        let scene = SceneConfig::default();
        let robot = RobotConfig::default();
        assert_eq!(object_x_at(&c, &scene, 1.0), [2.0, 2.4]);
        assert_eq!(robot_at(&c, &robot, 1.0), robot);
        // d = 0: objects 0.7–0.9 m ahead, 0.3 × 1.3 = 0.39 m/s, 0.3 rad/s.
        assert_eq!(object_x_at(&c, &scene, 0.0), [0.7, 0.9]);
        let r0 = robot_at(&c, &robot, 0.0);
        assert!((r0.max_forward_speed - 0.39).abs() < 1e-12);
        assert!((r0.max_yaw_rate - 0.3).abs() < 1e-12);
        assert_eq!(c.difficulty(0), 0.0);
        assert_eq!(c.difficulty(2), 0.5);
        assert_eq!(c.difficulty(9), 1.0);
    }

    #[test]
    fn promotes_once_a_full_window_reaches_the_threshold() {
        let c = CurriculumConfig {
            window: 4,
            promote_success: 0.5,
            levels: 3,
            ..Default::default()
        };
        let mut s = CurriculumState::new(0);
        // 1 of 4 (25 %) and then a sliding window: no promotion until 2 of the last 4 succeed.
        assert_eq!(s.record(&c, true), None);
        for _ in 0..3 {
            assert_eq!(s.record(&c, false), None);
        }
        assert_eq!(s.record(&c, true), None); // window [f f f t]
        assert_eq!(s.record(&c, true), Some(1)); // [f f t t] = 50 %
        // The window restarts at the new level; the last level never promotes further.
        for _ in 0..3 {
            assert_eq!(s.record(&c, true), None);
        }
        assert_eq!(s.record(&c, true), Some(2));
        for _ in 0..10 {
            assert_eq!(s.record(&c, true), None);
        }
        assert_eq!(s.level, 2);
    }

    #[test]
    fn rejects_bad_parameters() {
        let c = CurriculumConfig {
            levels: 1,
            ..Default::default()
        };
        assert!(c.validate().is_err());
        let c = CurriculumConfig {
            start_speed_scale: 0.0,
            ..Default::default()
        };
        assert!(c.validate().is_err());
        assert!(CurriculumConfig::default().validate().is_ok());
    }
}
