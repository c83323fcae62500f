//! Watchdog: when the newest sensor sample is older than its deadline, the channel sends its
//! `safe` command (base: zero velocity; arm/hand: hold the last position) until data is fresh.

use crate::command::CommandSink;

/// What a channel does when the watchdog trips.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SafeAction<const N: usize> {
    /// Send this command (e.g. zero base velocity).
    Command([f64; N]),
    /// Keep sending the last command that went out before the trip (hold position).
    Hold,
}

pub struct Watchdog<S, const N: usize> {
    inner: S,
    /// Max sensor age (s).
    pub deadline: f64,
    pub safe: SafeAction<N>,
    last_sensor: Option<f64>,
    last_out: Option<[f64; N]>,
    /// Number of transitions into the tripped state.
    pub trips: u64,
    tripped: bool,
}

impl<S: CommandSink<N>, const N: usize> Watchdog<S, N> {
    /// The wrapped sink.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }
    /// The wrapped sink (read only).
    pub fn inner(&self) -> &S {
        &self.inner
    }

    pub fn new(inner: S, deadline: f64, safe: SafeAction<N>) -> Self {
        Watchdog {
            inner,
            deadline,
            safe,
            last_sensor: None,
            last_out: None,
            trips: 0,
            tripped: false,
        }
    }
    /// Start with `cmd` as the last command sent, so a trip before the first send holds it
    /// (arm at home, hand open) instead of passing the first command.
    pub fn holding(mut self, cmd: [f64; N]) -> Self {
        self.last_out = Some(cmd);
        self
    }
    /// Set the command a trip holds until the next send (episode start).
    pub fn set_hold(&mut self, cmd: [f64; N]) {
        self.last_out = Some(cmd);
    }
    /// Report that a sensor sample stamped `t` (s) arrived.
    pub fn feed(&mut self, t: f64) {
        self.last_sensor = Some(self.last_sensor.map_or(t, |s| s.max(t)));
    }
    /// Newest sensor time fed (s).
    pub fn last_sensor(&self) -> Option<f64> {
        self.last_sensor
    }
    pub fn is_tripped(&self) -> bool {
        self.tripped
    }
}

impl<S: CommandSink<N>, const N: usize> CommandSink<N> for Watchdog<S, N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let stale = self.last_sensor.is_none_or(|s| t - s > self.deadline);
        if stale && !self.tripped {
            self.trips += 1;
        }
        self.tripped = stale;
        let out = if stale {
            match self.safe {
                SafeAction::Command(c) => c,
                SafeAction::Hold => self.last_out.unwrap_or(cmd),
            }
        } else {
            cmd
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
    fn base_stops_within_one_period_when_sensors_go_silent() {
        let period = 1.0 / 15.0;
        let mut w = Watchdog::new(
            DummySink::<2>::default(),
            period,
            SafeAction::Command([0.0, 0.0]),
        );
        for k in 0..5 {
            let t = k as f64 * period;
            w.feed(t);
            assert_eq!(w.send(t, [1.3, 0.2]), [1.3, 0.2]);
        }
        // Sensors stop at t = 4 periods; the first command more than one period later is zero.
        let t = 5.0 * period + 1e-3;
        assert_eq!(w.send(t, [1.3, 0.2]), [0.0, 0.0]);
        assert_eq!(w.trips, 1);
        w.feed(t);
        assert_eq!(w.send(t + 0.01, [0.5, 0.0]), [0.5, 0.0]);
    }

    #[test]
    fn arm_holds_its_last_target_when_tripped() {
        let mut w = Watchdog::new(DummySink::<1>::default(), 0.1, SafeAction::Hold);
        w.feed(0.0);
        assert_eq!(w.send(0.05, [0.7]), [0.7]);
        assert_eq!(w.send(0.5, [1.5]), [0.7]);
    }
}
