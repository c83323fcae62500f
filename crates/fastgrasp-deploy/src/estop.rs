//! E-stop: once engaged (by the safety officer or a fault), the channel sends its stop command
//! until released.

use crate::command::CommandSink;

pub struct EStop<S, const N: usize> {
    inner: S,
    pub stop: [f64; N],
    engaged: bool,
}

impl<S: CommandSink<N>, const N: usize> EStop<S, N> {
    /// The wrapped sink.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }

    pub fn new(inner: S, stop: [f64; N]) -> Self {
        EStop {
            inner,
            stop,
            engaged: false,
        }
    }
    pub fn engage(&mut self) {
        self.engaged = true;
    }
    pub fn release(&mut self) {
        self.engaged = false;
    }
}

impl<S: CommandSink<N>, const N: usize> CommandSink<N> for EStop<S, N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let out = if self.engaged { self.stop } else { cmd };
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
}
