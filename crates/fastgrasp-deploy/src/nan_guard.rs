//! NaN/inf rejection: a command with a non-finite entry is replaced by the last good one
//! (or by `fallback` before any), and counted.

use crate::command::CommandSink;

pub struct NanGuard<S, const N: usize> {
    inner: S,
    last_good: [f64; N],
    /// Commands rejected so far.
    pub rejected: u64,
}

impl<S: CommandSink<N>, const N: usize> NanGuard<S, N> {
    /// The wrapped sink.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }
    /// The wrapped sink (read only).
    pub fn inner(&self) -> &S {
        &self.inner
    }

    /// Replace the held command (episode start).
    pub fn set_fallback(&mut self, cmd: [f64; N]) {
        self.last_good = cmd;
    }

    /// `fallback`: what to hold before the first finite command (e.g. zero velocity).
    pub fn new(inner: S, fallback: [f64; N]) -> Self {
        NanGuard {
            inner,
            last_good: fallback,
            rejected: 0,
        }
    }
}

impl<S: CommandSink<N>, const N: usize> CommandSink<N> for NanGuard<S, N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let out = if cmd.iter().all(|v| v.is_finite()) {
            self.last_good = cmd;
            cmd
        } else {
            self.rejected += 1;
            self.last_good
        };
        self.inner.send(t, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::DummySink;

    #[test]
    fn non_finite_commands_never_pass() {
        let mut g = NanGuard::new(DummySink::<2>::default(), [0.0, 0.0]);
        assert_eq!(g.send(0.0, [f64::NAN, 1.0]), [0.0, 0.0]);
        assert_eq!(g.send(0.1, [0.5, 0.5]), [0.5, 0.5]);
        assert_eq!(g.send(0.2, [f64::INFINITY, 0.0]), [0.5, 0.5]);
        assert_eq!(g.rejected, 2);
    }
}
