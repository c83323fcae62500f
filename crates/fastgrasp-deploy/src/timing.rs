//! Loop timing: per-tick compute time (sensor read → observation → policy → filters → publish),
//! start jitter against the 15 Hz schedule, deadline misses; percentiles for the report.

/// Accumulated timing of a run.
#[derive(Debug, Clone, Default)]
pub struct LoopTiming {
    /// Compute time of each control tick (s, wall clock), an episode's start included.
    pub step_s: Vec<f64>,
    /// The control part of each tick alone (s): measurements → observation → policy →
    /// filters → clamp → publish, without the once-per-episode cloud capture and guidance.
    pub control_s: Vec<f64>,
    /// Cloud capture + guidance computation of each episode start (s).
    pub guidance_s: Vec<f64>,
    /// |actual tick start − scheduled start| of each tick (s, loop clock).
    pub jitter_s: Vec<f64>,
    /// Ticks whose compute time exceeded the period, or that started more than a period late.
    pub deadline_misses: u64,
}

/// The `q`-quantile (0..=1) of `v` by nearest rank (0 when empty).
pub fn percentile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let k = ((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1;
    s[k]
}

impl LoopTiming {
    /// Record one tick: its compute time and start lateness (s); `period` (s).
    pub fn record(&mut self, step_s: f64, jitter_s: f64, period: f64) {
        self.step_s.push(step_s);
        self.jitter_s.push(jitter_s.abs());
        if step_s > period || jitter_s > period {
            self.deadline_misses += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.5), 50.0);
        assert_eq!(percentile(&v, 0.99), 99.0);
        assert_eq!(percentile(&v, 1.0), 100.0);
        assert_eq!(percentile(&[], 0.5), 0.0);
    }

    #[test]
    fn overruns_count_as_deadline_misses() {
        let mut t = LoopTiming::default();
        t.record(0.001, 0.0, 1.0 / 15.0);
        t.record(0.08, 0.0, 1.0 / 15.0);
        t.record(0.001, 0.07, 1.0 / 15.0);
        assert_eq!(t.deadline_misses, 2);
    }
}
