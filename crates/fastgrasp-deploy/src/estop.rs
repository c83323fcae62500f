//! E-stop: once engaged (by the safety officer or a fault), the channel sends its stop command
//! until released.

use crate::command::CommandSink;
use crate::watchdog::SafeAction;

/// Decorator sending its stop action while engaged: a fixed command (base: zero velocity) or a
/// hold of the last command sent (arm, hand).
pub struct EStop<S, const N: usize> {
    inner: S,
    pub stop: SafeAction<N>,
    engaged: bool,
    last_out: Option<[f64; N]>,
}

impl<S: CommandSink<N>, const N: usize> EStop<S, N> {
    /// The wrapped sink.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }
    /// The wrapped sink (read only).
    pub fn inner(&self) -> &S {
        &self.inner
    }

    /// Engaged → send `stop`.
    pub fn new(inner: S, stop: [f64; N]) -> Self {
        Self::with_action(inner, SafeAction::Command(stop))
    }
    /// Engaged → `stop` (a command, or hold the last command sent).
    pub fn with_action(inner: S, stop: SafeAction<N>) -> Self {
        EStop {
            inner,
            stop,
            engaged: false,
            last_out: None,
        }
    }
    pub fn engage(&mut self) {
        self.engaged = true;
    }
    pub fn release(&mut self) {
        self.engaged = false;
    }
    pub fn is_engaged(&self) -> bool {
        self.engaged
    }
}

impl<S: CommandSink<N>, const N: usize> CommandSink<N> for EStop<S, N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let out = match (self.engaged, self.stop) {
            (false, _) => cmd,
            (true, SafeAction::Command(c)) => c,
            (true, SafeAction::Hold) => self.last_out.unwrap_or(cmd),
        };
        self.last_out = Some(out);
        self.inner.send(t, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::DummySink;

    #[test]
    fn engaged_estop_sends_the_stop_command() {
        let mut e = EStop::new(DummySink::<2>::default(), [0.0, 0.0]);
        assert_eq!(e.send(0.0, [1.0, 0.5]), [1.0, 0.5]);
        e.engage();
        assert_eq!(e.send(0.1, [1.0, 0.5]), [0.0, 0.0]);
        e.release();
        assert_eq!(e.send(0.2, [1.0, 0.5]), [1.0, 0.5]);
    }

    #[test]
    fn engaged_hold_estop_keeps_the_last_target() {
        let mut e = EStop::with_action(DummySink::<1>::default(), SafeAction::Hold);
        assert_eq!(e.send(0.0, [0.3]), [0.3]);
        e.engage();
        assert_eq!(e.send(0.1, [1.0]), [0.3]);
    }
}
