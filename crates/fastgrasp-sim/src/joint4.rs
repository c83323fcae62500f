//! The CR5 joint-4 lock (paper §III Robot Setup: "we fix the fourth joint to remain
//! horizontal"): which constant q4 the robot MJCF compiles into Link4's frame.
//!
//! Kinematics (FACTS §1.1): the j2, j3 and j4 axes are parallel and horizontal in every pose
//! (j1 is the only vertical axis), so "joint 4 horizontal" cannot be about the j4 *axis*. What a
//! constant q4 sets is the direction of **link 4** (the 0.116 m segment J4 → J5), which is also
//! the **j5 axis**: at q5 = 0 the palm normal lies along the j2/j3/j4 axes (horizontal for any
//! q4), and j5 turns it about link 4. With link 4 horizontal, j5 is a *pitch* of the palm normal
//! toward the table (top-down grasps reachable); with the old lock q4 = −π/2 at the home pose
//! (q2 + q3 = −1.2 rad) link 4 stood 21° from vertical and j5 was a tilted *yaw*, so the palm
//! could pitch down at most ≈ 43° (docs/robot.md "joint 4").
//!
//! Link 4's in-plane angle is q2 + q3 + q4 (+ a constant): it is horizontal, pointing away from
//! the shoulder, when q2 + q3 + q4 = −π/2 (derived from FACTS §1.3: with q2 = −π/2 and
//! q4 = −π/2 link 4 hangs straight down). The lock is computed from the home pose's q2, q3, so
//! link 4 is horizontal at home and stays so while q2 + q3 keeps its home value.

use serde::{Deserialize, Serialize};

/// The arm's default home posture (rad), joints j1, j2, j3, j5, j6 (docs/robot.md "arm
/// home"); the env's `robot.arm_home` default. j6 = π − 1.2: the link-4-horizontal lock turns
/// the hand about the palm normal by the 1.2 rad it adds to q4 (−0.371 against −π/2), and j6
/// turns it back, so the palm faces the table with the fingers 21° below the driving
/// direction, as at the old home (π, 0.4, −1.6, 0, π) with the old lock.
pub const DEFAULT_ARM_HOME: [f64; 5] = [
    std::f64::consts::PI,
    0.4,
    -1.6,
    0.0,
    std::f64::consts::PI - 1.2,
];

/// The arm action's default half-range around home (rad), j1 j2 j3 j5 j6 (the env's
/// `robot.arm_action_half_range`): j2, j3 ± 1.6 let the elbow reach a top-down pose over a
/// low object (q2 + q3 keeps its home sum there), j5 ± 1.75 pitches the palm past top-down
/// (90°), j6 ± π rolls the hand to any finger direction (docs/robot.md "action box").
pub const DEFAULT_ARM_HALF_RANGE: [f64; 5] = [1.5, 1.6, 1.6, 1.75, std::f64::consts::PI];

/// The lock used until the reach fix (sessions 1–10): q4 = −π/2 (rad). At the default home it
/// leaves link 4 (the j5 axis) 21° from vertical.
pub const Q4_LEGACY_TILTED: f64 = -std::f64::consts::FRAC_PI_2;

/// How joint 4 is locked (`[robot] joint4_lock` in the env config).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Joint4Lock {
    /// q4 = −π/2 − (q2_home + q3_home): link 4 (the j5 axis) horizontal at the home pose, so j5
    /// pitches the palm toward the table (the default; the paper's "remain horizontal").
    #[default]
    Link4Horizontal,
    /// q4 = −π/2 ([`Q4_LEGACY_TILTED`]): the lock of the policies trained before the reach
    /// fix (models/policy-legacy, models/ablations); j5 is a tilted yaw at home.
    LegacyTilted,
}

impl Joint4Lock {
    /// The locked q4 (rad) for an arm home `[j1, j2, j3, j5, j6]` (rad).
    pub fn q4(self, arm_home: &[f64; 5]) -> f64 {
        match self {
            Joint4Lock::Link4Horizontal => q4_link4_horizontal(arm_home[1], arm_home[2]),
            Joint4Lock::LegacyTilted => Q4_LEGACY_TILTED,
        }
    }
}

/// q4 (rad) that makes link 4 horizontal, pointing away from the shoulder, at joint angles
/// q2, q3 (rad): q4 = −π/2 − (q2 + q3), wrapped to (−π, π].
pub fn q4_link4_horizontal(q2: f64, q3: f64) -> f64 {
    wrap_pi(-std::f64::consts::FRAC_PI_2 - (q2 + q3))
}

/// The yaw (rad) of Link4's body frame in Link3's: the URDF origin rpy (0, 0, −π/2) followed by
/// the fixed rotation q4 about z.
pub fn link4_frame_yaw(q4: f64) -> f64 {
    q4 - std::f64::consts::FRAC_PI_2
}

fn wrap_pi(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut w = a % two_pi;
    if w <= -std::f64::consts::PI {
        w += two_pi;
    } else if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_home_lock_is_minus_0_371_rad() {
        let q4 = Joint4Lock::Link4Horizontal.q4(&DEFAULT_ARM_HOME);
        assert!((q4 - (-0.370_796)).abs() < 1e-5, "q4 = {q4} rad");
        assert_eq!(
            Joint4Lock::LegacyTilted.q4(&DEFAULT_ARM_HOME),
            -std::f64::consts::FRAC_PI_2
        );
    }

    #[test]
    fn wrap_keeps_the_lock_in_minus_pi_pi() {
        let q4 = q4_link4_horizontal(3.0, 2.0);
        let raw = -std::f64::consts::FRAC_PI_2 - 5.0;
        assert!(q4 > -std::f64::consts::PI && q4 <= std::f64::consts::PI);
        assert!((q4.cos() - raw.cos()).abs() < 1e-12 && (q4.sin() - raw.sin()).abs() < 1e-12);
    }
}
