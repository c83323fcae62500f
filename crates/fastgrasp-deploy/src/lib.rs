//! FastGrasp deployment runtime (paper §III Real-world Setup, §V-D): small robot I/O traits
//! ([`sensors`], [`command`]), safety decorators that wrap a command sink and implement the same
//! trait, so they stack (openrr style), tactile adaptation, the 15 Hz loop ([`runtime`]), the
//! simulator as one more robot ([`sim`]) and, with the `ros2` feature, a ROS 2 transport and a
//! simulator bridge node.
//!
//! Decorator order, outermost first (what a policy command passes through):
//! [`NanGuard`] → [`LowPass`] (eq. 6) → [`Clamp`] → [`RateLimit`] → [`Watchdog`] → [`EStop`] → robot.
//! Non-finite commands never reach the filter state; the filter smooths in-range commands; the
//! clamp bounds what the filter emits; the rate limit bounds steps; the watchdog and e-stop act
//! last so nothing can override them. Tactile adaptation acts on the decoded hand targets before
//! the stack, so its tightening is filtered and clamped like any command.

pub mod clamp;
pub mod clock;
pub mod command;
pub mod config;
pub mod controller;
pub mod dummy;
pub mod error;
pub mod estop;
pub mod lowpass;
pub mod model;
pub mod nan_guard;
pub mod rate_limit;
#[cfg(feature = "ros2")]
pub mod ros2;
pub mod runtime;
pub mod sensors;
pub mod sim;
pub mod stack;
pub mod tactile;
pub mod timing;
pub mod watchdog;

pub use clamp::Clamp;
pub use clock::{Clock, WallClock};
pub use command::{CommandSink, DummySink, LatchSink};
pub use config::DeployConfig;
pub use controller::{ControlError, Controller, FnController, ScriptedBaseline, ScriptedParams};
pub use error::{DeployError, Result};
pub use estop::EStop;
pub use lowpass::{LowPass, low_pass_step};
pub use model::RobotModel;
pub use nan_guard::NanGuard;
pub use rate_limit::RateLimit;
pub use runtime::{DeployLoop, EpisodeResult, LoopReport};
pub use sensors::Sensors;
pub use sim::SimRobot;
pub use stack::{RobotSinks, SafetyStacks};
pub use watchdog::Watchdog;

/// What the loop drives: the three command sinks and every sensor stream (with the clock).
pub struct RobotIo {
    pub sinks: RobotSinks,
    pub sensors: Box<dyn Sensors>,
}
