//! The command-sink trait every robot channel implements (base velocity (v_f, v_y), 5 arm
//! joint targets, 16 hand joint targets), and a recording dummy for tests.

/// Base velocity command size: v_f (m/s), v_y (yaw rate, rad/s).
pub const BASE_DIM: usize = 2;
/// Arm joint position command size: j1 j2 j3 j5 j6 (rad; joint 4 is locked).
pub const ARM_DIM: usize = 5;
/// Hand joint position command size: the 16 LEAP joints (rad).
pub const HAND_DIM: usize = fastgrasp_core::HAND_DOF;

/// A channel that accepts fixed-size commands at time `t` (s).
pub trait CommandSink<const N: usize> {
    /// Send `cmd` at time `t`; returns what was actually sent.
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N];
}

impl<const N: usize> CommandSink<N> for Box<dyn CommandSink<N>> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        (**self).send(t, cmd)
    }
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

/// Keeps only the last command it received (a bounded terminus for long runs and benches).
#[derive(Debug, Clone, Copy)]
pub struct LatchSink<const N: usize> {
    /// The last (t, command), if any.
    pub last: Option<(f64, [f64; N])>,
}

impl<const N: usize> Default for LatchSink<N> {
    fn default() -> Self {
        LatchSink { last: None }
    }
}

impl<const N: usize> CommandSink<N> for LatchSink<N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        self.last = Some((t, cmd));
        cmd
    }
}
