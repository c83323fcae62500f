//! FastGrasp deployment runtime (paper §III Real-world Setup, §V-D): small robot I/O traits
//! and safety decorators that wrap a command sink and implement the same trait, so they stack
//! (openrr style). The 15 Hz loop and the ROS 2 transport build on these.
//!
//! Decorator order, outermost first (what a policy command passes through):
//! [`NanGuard`] → [`LowPass`] (eq. 7) → [`Clamp`] → [`RateLimit`] → [`Watchdog`]/[`EStop`] → robot.
//! Non-finite commands never reach the filter state; the filter smooths in-range commands; the
//! clamp bounds what the filter emits; the rate limit bounds steps; the watchdog and e-stop act last.

pub mod clamp;
pub mod command;
pub mod estop;
pub mod lowpass;
pub mod nan_guard;
pub mod rate_limit;
pub mod watchdog;

pub use clamp::Clamp;
pub use command::{CommandSink, DummySink};
pub use estop::EStop;
pub use lowpass::{LowPass, low_pass_step};
pub use nan_guard::NanGuard;
pub use rate_limit::RateLimit;
pub use watchdog::Watchdog;
