//! Action mapping A_t = (v_base 2, arm 5, hand 16) ∈ [-1, 1]²³ → commands (paper §IV-D
//! Action), and the rate limits of paper §III Robot Setup applied at every MuJoCo step.

use crate::config::RobotConfig;
use fastgrasp_core::HAND_DOF;
use fastgrasp_sim::RobotLayout;

/// Action size: base (v_f, v_y) 2 + arm 5 + hand 16.
pub const ACT_DIM: usize = 23;
/// Where each block sits in the action vector.
pub const BASE_ACTIONS: std::ops::Range<usize> = 0..2;
pub const ARM_ACTIONS: std::ops::Range<usize> = 2..7;
pub const HAND_ACTIONS: std::ops::Range<usize> = 7..ACT_DIM;
const _: () = assert!(HAND_ACTIONS.end - HAND_ACTIONS.start == HAND_DOF);

/// Desired commands decoded from one policy action.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Commands {
    /// Forward velocity (m/s) and yaw rate (rad/s).
    pub v_f: f64,
    pub v_y: f64,
    /// Arm joint targets (rad), joints j1 j2 j3 j5 j6.
    pub arm: [f64; 5],
    /// Hand joint targets (rad), LEAP order.
    pub hand: [f64; HAND_DOF],
}

/// Map a clipped action to desired commands (paper §IV-D Action): v_f = max(a₀,0)·v_max
/// (or a₀·v_max with reverse allowed), v_y = a₁·ω_max, arm = home + a·half_range clipped to the
/// joint range, hand = lo + (a+1)/2·(hi − lo) over the LEAP joint range.
pub fn decode_action(a: &[f32], cfg: &RobotConfig, layout: &RobotLayout) -> Commands {
    debug_assert_eq!(a.len(), ACT_DIM);
    let c = |x: f32| (x as f64).clamp(-1.0, 1.0);
    let v_f = if cfg.allow_reverse {
        c(a[0])
    } else {
        c(a[0]).max(0.0)
    } * cfg.max_forward_speed;
    let v_y = c(a[1]) * cfg.max_yaw_rate;
    let mut arm = [0.0; 5];
    for i in 0..5 {
        let r = layout.arm_range[i];
        arm[i] = (cfg.arm_home[i] + c(a[ARM_ACTIONS.start + i]) * cfg.arm_action_half_range[i])
            .clamp(r[0], r[1]);
    }
    let mut hand = [0.0; HAND_DOF];
    for i in 0..HAND_DOF {
        let r = layout.hand_range[i];
        hand[i] = r[0] + 0.5 * (c(a[HAND_ACTIONS.start + i]) + 1.0) * (r[1] - r[0]);
    }
    Commands {
        v_f,
        v_y,
        arm,
        hand,
    }
}

/// The action that [`decode_action`] maps to `c` (its inverse inside the limits), for
/// scripted controllers: a₀ = v_f / v_max (≥ 0 unless reverse is allowed), a₁ = v_y / ω_max,
/// arm (q − home) / half_range, hand 2 (q − lo) / (hi − lo) − 1, each clipped to [−1, 1].
pub fn encode_action(c: &Commands, cfg: &RobotConfig, layout: &RobotLayout) -> [f32; ACT_DIM] {
    let mut a = [0f32; ACT_DIM];
    let v = (c.v_f / cfg.max_forward_speed).clamp(-1.0, 1.0);
    a[0] = if cfg.allow_reverse { v } else { v.max(0.0) } as f32;
    a[1] = (c.v_y / cfg.max_yaw_rate).clamp(-1.0, 1.0) as f32;
    for i in 0..5 {
        a[ARM_ACTIONS.start + i] =
            ((c.arm[i] - cfg.arm_home[i]) / cfg.arm_action_half_range[i]).clamp(-1.0, 1.0) as f32;
    }
    for i in 0..HAND_DOF {
        let [lo, hi] = layout.hand_range[i];
        a[HAND_ACTIONS.start + i] =
            (2.0 * (c.hand[i] - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0) as f32;
    }
    a
}

/// Which absolute-target action blocks get a residual pass-through of their measured joint
/// positions in the policy (`[pipeline] residual_actions`; docs/decisions.md "Residual
/// action heads"). The env's action meaning is unchanged: the policy's network outputs the
/// difference from "hold the measured joints", and the pass-through adds the rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ResidualActions {
    /// The plain actor (the paper's network).
    #[default]
    None,
    /// The five arm joint targets.
    Arm,
    /// The arm and the sixteen hand joint targets.
    ArmHand,
    /// The five arm joint targets pass through g's planned *grasp* joints (the reach-plan
    /// block of the observation, `observation.reach_plan = true` required): the network
    /// outputs the difference from "go to g's whole-body reach solution", so a clone of the
    /// reach follower copies an observed configuration instead of re-deriving an IK solution
    /// (docs/train.md "Limits"). Where g is not reachable the plan block is zeros and the
    /// network sees its reachable flag at 0.
    ArmPlan,
    /// Every action entry passes through the demonstrator's action, which the observation
    /// carries (`observation.demonstrator` required): `action[i] += obs[offset + i]`, offset
    /// = [`crate::config::ObservationConfig::demonstrator_offset`], gain 1 (the block holds
    /// actions already in action units); no maps without the block. The network
    /// outputs a correction of the scripted demonstrator, and an untrained policy (its
    /// residual outputs start at 0) acts as the demonstrator does (docs/decisions.md
    /// "residual on the demonstrator").
    Demonstrator,
}

/// One pass-through: `action[action] += gain · obs[obs] + bias` (raw observation units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResidualMap {
    pub obs: usize,
    pub action: usize,
    pub gain: f64,
    pub bias: f64,
}

/// The pass-throughs that invert [`decode_action`] at the measured joints: with
/// `a = gain · q + bias` the decoded target is q itself (arm: `(q − home) / half_range`; hand:
/// `2 (q − lo) / (hi − lo) − 1`), read from the joint blocks of the observation
/// (`observation::idx::Q_ARM`, `Q_HAND`).
pub fn residual_maps(
    mode: ResidualActions,
    cfg: &RobotConfig,
    obs: &crate::config::ObservationConfig,
    layout: &RobotLayout,
) -> Vec<ResidualMap> {
    use crate::observation::idx;
    let mut out = Vec::new();
    if mode == ResidualActions::Demonstrator && obs.demonstrator.is_some() {
        let off = obs.demonstrator_offset();
        out.extend((0..ACT_DIM).map(|i| ResidualMap {
            obs: off + i,
            action: i,
            gain: 1.0,
            bias: 0.0,
        }));
    }
    if matches!(mode, ResidualActions::Arm | ResidualActions::ArmHand) {
        for i in 0..5 {
            let h = cfg.arm_action_half_range[i];
            out.push(ResidualMap {
                obs: idx::Q_ARM + i,
                action: ARM_ACTIONS.start + i,
                gain: 1.0 / h,
                bias: -cfg.arm_home[i] / h,
            });
        }
    }
    if mode == ResidualActions::ArmPlan {
        for i in 0..5 {
            let h = cfg.arm_action_half_range[i];
            out.push(ResidualMap {
                obs: crate::observation::OBS_DIM + 5 + i,
                action: ARM_ACTIONS.start + i,
                gain: 1.0 / h,
                bias: -cfg.arm_home[i] / h,
            });
        }
    }
    if mode == ResidualActions::ArmHand {
        for i in 0..HAND_DOF {
            let [lo, hi] = layout.hand_range[i];
            let g = 2.0 / (hi - lo);
            out.push(ResidualMap {
                obs: idx::Q_HAND + i,
                action: HAND_ACTIONS.start + i,
                gain: g,
                bias: -1.0 - g * lo,
            });
        }
    }
    out
}

/// Move `current` toward `target` by at most `max_rate·dt` (rate limit, paper §III Robot Setup).
#[inline]
pub fn rate_limit(current: f64, target: f64, max_rate: f64, dt: f64) -> f64 {
    let step = max_rate * dt;
    current + (target - current).clamp(-step, step)
}

/// The commands actually sent to the actuators, rate limited toward the desired ones.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CommandFilter {
    pub sent: Commands,
}

impl CommandFilter {
    /// Limits per second: base forward acceleration v_max/t_max (0 → 1.3 m/s in 0.7 s), yaw
    /// acceleration ω_max/t_max, arm 100°/s and hand 90°/s joint target rates.
    pub fn advance(&mut self, desired: &Commands, cfg: &RobotConfig, dt: f64) {
        let acc = cfg.max_forward_speed / cfg.time_to_max_speed;
        let yaw_acc = cfg.max_yaw_rate / cfg.time_to_max_speed;
        let arm_rate = cfg.arm_max_deg_s.to_radians();
        let hand_rate = cfg.hand_max_deg_s.to_radians();
        let s = &mut self.sent;
        s.v_f = rate_limit(s.v_f, desired.v_f, acc, dt);
        s.v_y = rate_limit(s.v_y, desired.v_y, yaw_acc, dt);
        for i in 0..5 {
            s.arm[i] = rate_limit(s.arm[i], desired.arm[i], arm_rate, dt);
        }
        for i in 0..HAND_DOF {
            s.hand[i] = rate_limit(s.hand[i], desired.hand[i], hand_rate, dt);
        }
    }

    /// Write the sent commands into MuJoCo's `ctrl` (lateral velocity target 0: no slip).
    pub fn write_ctrl(&self, ctrl: &mut [f64], layout: &RobotLayout) {
        ctrl[layout.act_base[0]] = self.sent.v_f;
        ctrl[layout.act_base[1]] = 0.0;
        ctrl[layout.act_base[2]] = self.sent.v_y;
        for i in 0..5 {
            ctrl[layout.act_arm[i]] = self.sent.arm[i];
        }
        for i in 0..HAND_DOF {
            ctrl[layout.act_hand[i]] = self.sent.hand[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_limit_moves_at_most_rate_times_dt() {
        assert_eq!(rate_limit(0.0, 1.0, 2.0, 0.1), 0.2);
        assert_eq!(rate_limit(0.0, -1.0, 2.0, 0.1), -0.2);
        assert_eq!(rate_limit(0.0, 0.05, 2.0, 0.1), 0.05);
    }
}
