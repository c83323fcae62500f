//! The command-sink trait every robot channel implements (base velocity (v_f, v_y), 5 arm
//! joint targets, 16 hand joint targets), and a recording dummy for tests.

/// A channel that accepts fixed-size commands at time `t` (s).
pub trait CommandSink<const N: usize> {
    /// Send `cmd` at time `t`; returns what was actually sent.
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N];
}

/// Records everything it receives (tests, dry runs).
#[derive(Debug, Clone, Default)]
pub struct DummySink<const N: usize> {
    pub sent: Vec<(f64, [f64; N])>,
}

impl<const N: usize> CommandSink<N> for DummySink<N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        self.sent.push((t, cmd));
        cmd
    }
}
