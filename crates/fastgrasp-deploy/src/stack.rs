//! The three command channels, each wrapped in the safety decorators in the documented order
//! (outermost first): NaN guard → low-pass (eq. 6) → clamp → rate limit → watchdog → e-stop →
//! robot. Built from the config and the robot model's joint ranges.

use crate::command::{ARM_DIM, BASE_DIM, CommandSink, HAND_DIM};
use crate::config::DeployConfig;
use crate::model::RobotModel;
use crate::watchdog::SafeAction;
use crate::{Clamp, EStop, LowPass, NanGuard, RateLimit, Watchdog};
use fastgrasp_core::HAND_DOF;

/// One channel's decorator stack over a robot sink.
pub type Stack<const N: usize> =
    NanGuard<LowPass<Clamp<RateLimit<Watchdog<EStop<Box<dyn CommandSink<N>>, N>, N>, N>, N>, N>, N>;

/// The robot's three command sinks (what the stacks end in).
pub struct RobotSinks {
    /// Base velocity (v_f m/s, v_y rad/s).
    pub base: Box<dyn CommandSink<BASE_DIM>>,
    /// Arm joint targets (rad).
    pub arm: Box<dyn CommandSink<ARM_DIM>>,
    /// Hand joint targets (rad).
    pub hand: Box<dyn CommandSink<HAND_DIM>>,
}

/// What the stacks let through at one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sent {
    pub base: [f64; BASE_DIM],
    pub arm: [f64; ARM_DIM],
    pub hand: [f64; HAND_DIM],
}

/// The base, arm and hand stacks.
pub struct SafetyStacks {
    pub base: Stack<BASE_DIM>,
    pub arm: Stack<ARM_DIM>,
    pub hand: Stack<HAND_DIM>,
}

fn stack<const N: usize>(
    sink: Box<dyn CommandSink<N>>,
    alpha: f64,
    lo: [f64; N],
    hi: [f64; N],
    rate: [f64; N],
    deadline: f64,
    safe: SafeAction<N>,
    initial: [f64; N],
) -> Stack<N> {
    let e = EStop::with_action(sink, safe);
    let w = Watchdog::new(e, deadline, safe).holding(initial);
    let r = RateLimit::new(w, rate);
    let c = Clamp::new(r, lo, hi);
    let l = LowPass::new(c, alpha);
    NanGuard::new(l, initial)
}

impl SafetyStacks {
    /// Stacks with the configured α (0 when the LPF is off), the velocity limits of
    /// `cfg.limits`, the model's joint ranges, acceleration/rate limits, and the watchdog
    /// deadline. Base: NaN fallback and watchdog/e-stop command = zero velocity; arm and hand:
    /// hold their last target (initially home / open).
    pub fn new(cfg: &DeployConfig, model: &RobotModel, sinks: RobotSinks) -> Self {
        let alpha = if cfg.low_pass.enabled {
            cfg.low_pass.alpha
        } else {
            0.0
        };
        let l = &cfg.limits;
        let dl = cfg.watchdog.deadline_s;
        let vmax = l.v_f[0].abs().max(l.v_f[1].abs());
        let wmax = l.v_y[0].abs().max(l.v_y[1].abs());
        let t = l.time_to_max_speed_s;
        let (arm0, hand0) = model.initial_targets();
        let (ar, hr) = (model.arm_range(), model.hand_range());
        SafetyStacks {
            base: stack(
                sinks.base,
                alpha,
                [l.v_f[0], l.v_y[0]],
                [l.v_f[1], l.v_y[1]],
                [vmax / t, wmax / t],
                dl,
                SafeAction::Command([0.0; 2]),
                [0.0; 2],
            ),
            arm: stack(
                sinks.arm,
                alpha,
                std::array::from_fn(|i| ar[i][0]),
                std::array::from_fn(|i| ar[i][1]),
                [l.arm_max_deg_s.to_radians(); ARM_DIM],
                dl,
                SafeAction::Hold,
                arm0,
            ),
            hand: stack(
                sinks.hand,
                alpha,
                std::array::from_fn(|i| hr[i][0]),
                std::array::from_fn(|i| hr[i][1]),
                [l.hand_max_deg_s.to_radians(); HAND_DIM],
                dl,
                SafeAction::Hold,
                hand0,
            ),
        }
    }

    fn watchdogs(&mut self) -> [&mut dyn WatchdogFeed; 3] {
        [
            self.base.inner_mut().inner_mut().inner_mut().inner_mut(),
            self.arm.inner_mut().inner_mut().inner_mut().inner_mut(),
            self.hand.inner_mut().inner_mut().inner_mut().inner_mut(),
        ]
    }

    /// Report the arrival time (s) of the oldest required sensor stream.
    pub fn feed(&mut self, t: f64) {
        for w in self.watchdogs() {
            w.feed_t(t);
        }
    }

    /// Engage or release the e-stop of every channel.
    pub fn set_estop(&mut self, engaged: bool) {
        for w in self.watchdogs() {
            w.set_estop(engaged);
        }
    }

    /// Send one tick's commands through the three stacks; returns what reached the robot.
    pub fn send(&mut self, t: f64, base: [f64; 2], arm: [f64; 5], hand: [f64; HAND_DOF]) -> Sent {
        Sent {
            base: self.base.send(t, base),
            arm: self.arm.send(t, arm),
            hand: self.hand.send(t, hand),
        }
    }

    /// Episode start at `t` (s), the robot's arm and hand measured at `arm`, `hand` and the
    /// base still: the filters and rate limits start there, so the episode's first commands
    /// move from where the robot is at the configured rates (before 2026-12-25 the first
    /// command passed unlimited: a follower's first arm target is 1.1 rad from home); NaN
    /// fallbacks and holds go back to the initial targets.
    pub fn reset(
        &mut self,
        model: &RobotModel,
        t: f64,
        arm: [f64; ARM_DIM],
        hand: [f64; HAND_DIM],
    ) {
        let (arm0, hand0) = model.initial_targets();
        self.base.inner_mut().reset_to([0.0; 2]);
        self.base
            .inner_mut()
            .inner_mut()
            .inner_mut()
            .reset_to(t, [0.0; 2]);
        self.base.set_fallback([0.0; 2]);
        self.arm.inner_mut().reset_to(arm);
        self.arm
            .inner_mut()
            .inner_mut()
            .inner_mut()
            .reset_to(t, arm);
        self.arm.set_fallback(arm0);
        self.arm
            .inner_mut()
            .inner_mut()
            .inner_mut()
            .inner_mut()
            .set_hold(arm0);
        self.hand.inner_mut().reset_to(hand);
        self.hand
            .inner_mut()
            .inner_mut()
            .inner_mut()
            .reset_to(t, hand);
        self.hand.set_fallback(hand0);
        self.hand
            .inner_mut()
            .inner_mut()
            .inner_mut()
            .inner_mut()
            .set_hold(hand0);
    }

    /// Watchdog trips of the base channel (the three channels are fed together, so they trip
    /// together; the base's count is the run's).
    pub fn base_watchdog_trips(&self) -> u64 {
        self.base.inner().inner().inner().inner().trips
    }

    /// Non-finite commands rejected, over the three channels.
    pub fn nan_rejections(&self) -> u64 {
        self.base.rejected + self.arm.rejected + self.hand.rejected
    }
}

/// Object-safe access to a channel's watchdog and e-stop (whatever its N).
trait WatchdogFeed {
    fn feed_t(&mut self, t: f64);
    fn set_estop(&mut self, engaged: bool);
}

impl<const N: usize> WatchdogFeed for Watchdog<EStop<Box<dyn CommandSink<N>>, N>, N> {
    fn feed_t(&mut self, t: f64) {
        self.feed(t);
    }
    fn set_estop(&mut self, engaged: bool) {
        if engaged {
            self.inner_mut().engage();
        } else {
            self.inner_mut().release();
        }
    }
}
