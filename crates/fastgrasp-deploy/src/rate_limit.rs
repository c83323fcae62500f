//! Rate limiting: a channel moves at most `max_rate·Δt` between two sends (paper §III: arm
//! 100°/s, hand 90°/s).

use crate::command::CommandSink;

pub struct RateLimit<S, const N: usize> {
    inner: S,
    /// Max rate per channel (units/s).
    pub max_rate: [f64; N],
    last: Option<(f64, [f64; N])>,
}

impl<S: CommandSink<N>, const N: usize> RateLimit<S, N> {
    /// The wrapped sink.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }
    /// The wrapped sink (read only).
    pub fn inner(&self) -> &S {
        &self.inner
    }

    /// Forget the last command: the next one passes unlimited.
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// Start from `value` sent at `t` (s): the next command moves from it at most
    /// `max_rate·Δt` (episode start: from the robot's measured state).
    pub fn reset_to(&mut self, t: f64, value: [f64; N]) {
        self.last = Some((t, value));
    }

    pub fn new(inner: S, max_rate: [f64; N]) -> Self {
        RateLimit {
            inner,
            max_rate,
            last: None,
        }
    }
}

impl<S: CommandSink<N>, const N: usize> CommandSink<N> for RateLimit<S, N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let out = match self.last {
            None => cmd,
            Some((t0, prev)) => {
                let dt = (t - t0).max(0.0);
                std::array::from_fn(|i| {
                    let step = self.max_rate[i] * dt;
                    prev[i] + (cmd[i] - prev[i]).clamp(-step, step)
                })
            }
        };
        self.last = Some((t, out));
        self.inner.send(t, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::DummySink;

    #[test]
    fn arm_target_moves_at_most_100_deg_per_s() {
        let rate = 100f64.to_radians();
        let mut r = RateLimit::new(DummySink::<1>::default(), [rate]);
        r.send(0.0, [0.0]);
        let c = r.send(1.0 / 15.0, [1.0])[0];
        assert!(
            (c - rate / 15.0).abs() < 1e-12,
            "{c} rad after one 15 Hz period"
        );
    }
}
