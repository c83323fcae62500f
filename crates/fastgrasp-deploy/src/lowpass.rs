//! The first-order low-pass filter of paper §V-D eq. (6) on every base, arm and hand command.

use crate::command::CommandSink;

/// One step of eq. (6), paper §V-D: c_f[t] = α·c_f[t−1] + (1−α)·c_raw[t].
pub fn low_pass_step(prev: f64, raw: f64, alpha: f64) -> f64 {
    alpha * prev + (1.0 - alpha) * raw
}

/// Decorator applying eq. (6) per channel; the first command passes through unchanged
/// (the filter starts at the first command, not at zero).
pub struct LowPass<S, const N: usize> {
    inner: S,
    /// Smoothing coefficient α (paper: 0.3).
    pub alpha: f64,
    state: Option<[f64; N]>,
}

impl<S: CommandSink<N>, const N: usize> LowPass<S, N> {
    /// The wrapped sink.
    pub fn inner_mut(&mut self) -> &mut S {
        &mut self.inner
    }

    pub fn new(inner: S, alpha: f64) -> Self {
        LowPass {
            inner,
            alpha: alpha.clamp(0.0, 1.0),
            state: None,
        }
    }
    pub fn inner(&self) -> &S {
        &self.inner
    }
    /// Forget the filter state: the next command passes unfiltered.
    pub fn reset(&mut self) {
        self.state = None;
    }

    /// Start the filter at `value` (episode start: the robot's measured state).
    pub fn reset_to(&mut self, value: [f64; N]) {
        self.state = Some(value);
    }
}

impl<S: CommandSink<N>, const N: usize> CommandSink<N> for LowPass<S, N> {
    fn send(&mut self, t: f64, cmd: [f64; N]) -> [f64; N] {
        let out = match self.state {
            None => cmd,
            Some(prev) => std::array::from_fn(|i| low_pass_step(prev[i], cmd[i], self.alpha)),
        };
        self.state = Some(out);
        self.inner.send(t, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::DummySink;

    #[test]
    fn step_response_follows_eq_6() {
        // From 0 to a unit step with α = 0.3: c[k] = 1 − 0.3^k.
        let mut f = LowPass::new(DummySink::<1>::default(), 0.3);
        f.send(0.0, [0.0]);
        for k in 1..=6 {
            let c = f.send(k as f64 / 15.0, [1.0])[0];
            assert!((c - (1.0 - 0.3f64.powi(k))).abs() < 1e-12, "step {k}: {c}");
        }
    }
}
