//! Limit clamping of commands to configured ranges (velocity or position limits).

use crate::command::CommandSink;

/// Decorator clamping channel i to [lo[i], hi[i]].
pub struct Clamp<S, const N: usize> {
    inner: S,
    pub lo: [f64; N],
    pub hi: [f64; N],
}

impl<S: CommandSink<N>, const N: usize> Clamp<S, N> {
    /// The wrapped sink.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }
    /// The wrapped sink (read only).
    pub fn inner(&self) -> &S {
        &self.inner
    }

    pub fn new(inner: S, lo: [f64; N], hi: [f64; N]) -> Self {
        Clamp { inner, lo, hi }
    }
}

impl<S: CommandSink<N>, const N: usize> CommandSink<N> for Clamp<S, N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let out = std::array::from_fn(|i| cmd[i].clamp(self.lo[i], self.hi[i]));
        self.inner.send(t, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::DummySink;

    #[test]
    fn base_velocity_is_clamped_to_the_paper_limits() {
        // v_f ≤ 1.3 m/s, |v_y| ≤ 1.0 rad/s.
        let mut c = Clamp::new(DummySink::<2>::default(), [0.0, -1.0], [1.3, 1.0]);
        assert_eq!(c.send(0.0, [2.0, -3.0]), [1.3, -1.0]);
        assert_eq!(c.send(0.1, [0.5, 0.2]), [0.5, 0.2]);
    }
}
