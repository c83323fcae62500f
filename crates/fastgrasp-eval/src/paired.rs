//! Paired comparison of two evaluation runs on the same trials (same objects, trials per
//! object and seed, so trial `i` is the same object and draw in both): the trials only one run
//! succeeds on, and McNemar's exact test on them (the two-sided binomial sign test of the
//! discordant pairs), overall and per difficulty.
//!
//! Two S.R.s with overlapping 95 % intervals can still differ reliably when most trials agree:
//! the pairs carry that information and the pooled intervals do not.

use std::path::PathBuf;

use fastgrasp_core::{Difficulty, Error};
use serde::Serialize;

use crate::harness::load_run;
use crate::shard_file::RunHeader;
use crate::trial::TrialRecord;

/// One group's paired counts (all trials, or one difficulty).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedCounts {
    /// Trials compared.
    pub trials: u64,
    /// Successes of run A / run B.
    pub a_successes: u64,
    pub b_successes: u64,
    /// Trials only A / only B succeeds on (the discordant pairs).
    pub a_only: u64,
    pub b_only: u64,
    /// Two-sided exact sign test of `b_only` against `a_only` (McNemar's exact test): the
    /// probability, were both runs equally good, of a split at least this uneven; 1 when no
    /// pair is discordant.
    pub p_value: f64,
}

impl PairedCounts {
    /// Counts over `pairs` of (A succeeded, B succeeded).
    pub fn of(pairs: impl IntoIterator<Item = (bool, bool)>) -> Self {
        let mut c = PairedCounts {
            trials: 0,
            a_successes: 0,
            b_successes: 0,
            a_only: 0,
            b_only: 0,
            p_value: 1.0,
        };
        for (a, b) in pairs {
            c.trials += 1;
            c.a_successes += a as u64;
            c.b_successes += b as u64;
            c.a_only += (a && !b) as u64;
            c.b_only += (b && !a) as u64;
        }
        c.p_value = sign_test(c.b_only, c.a_only);
        c
    }

    /// B's S.R. minus A's (fraction of the trials).
    pub fn delta(&self) -> f64 {
        if self.trials == 0 {
            return 0.0;
        }
        (self.b_successes as f64 - self.a_successes as f64) / self.trials as f64
    }
}

/// Two-sided exact binomial sign test of `k` against `m` discordant pairs (p = 1/2):
/// min(1, 2 · P(X ≤ min(k, m))), X ~ Bin(k + m, 1/2); 1 when `k + m = 0`. Summed in log space,
/// so thousands of pairs neither overflow nor underflow.
pub fn sign_test(k: u64, m: u64) -> f64 {
    let n = k + m;
    if n == 0 {
        return 1.0;
    }
    let lo = k.min(m);
    let ln_half_n = n as f64 * 0.5f64.ln();
    // ln C(n, i), i = 0..=lo, built up term by term.
    let mut ln_c = 0.0f64;
    let mut terms = Vec::with_capacity(lo as usize + 1);
    for i in 0..=lo {
        if i > 0 {
            ln_c += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        terms.push(ln_c + ln_half_n);
    }
    let max = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tail = max.exp() * terms.iter().map(|t| (t - max).exp()).sum::<f64>();
    (2.0 * tail).min(1.0)
}

/// A paired comparison of run B against run A.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairedComparison {
    /// Run A's and B's controller names (from their headers).
    pub a_controller: String,
    pub b_controller: String,
    /// Whether the two runs' env configurations are equal (a comparison of env settings has
    /// them differ on purpose; the trials still pair by object, seed and trial id).
    pub same_env: bool,
    pub all: PairedCounts,
    pub easy: PairedCounts,
    pub hard: PairedCounts,
}

/// Pair two runs' trial records. The runs must cover the same objects (ids, in order), trials
/// per object and seed, else the error says which differs.
pub fn compare(
    a: (&RunHeader, &[TrialRecord]),
    b: (&RunHeader, &[TrialRecord]),
) -> fastgrasp_core::Result<PairedComparison> {
    let (ha, ta) = a;
    let (hb, tb) = b;
    let ids = |h: &RunHeader| h.objects.iter().map(|o| o.id.clone()).collect::<Vec<_>>();
    let differ = |what: &str, x: String, y: String| {
        Err(Error::config(
            "compare",
            format!(
                "the runs differ in {what} ({x} against {y}); pair runs of the same objects, \
                 trials per object and seed"
            ),
        ))
    };
    if ids(ha) != ids(hb) {
        return differ(
            "their objects",
            format!("{} objects ({})", ha.objects.len(), ha.objects_source),
            format!("{} objects ({})", hb.objects.len(), hb.objects_source),
        );
    }
    if ha.trials_per_object != hb.trials_per_object {
        return differ(
            "trials per object",
            ha.trials_per_object.to_string(),
            hb.trials_per_object.to_string(),
        );
    }
    if ha.seed != hb.seed {
        return differ("seed", ha.seed.to_string(), hb.seed.to_string());
    }
    if ta.len() != tb.len() || ta.iter().zip(tb).any(|(x, y)| x.trial != y.trial) {
        return differ(
            "their trial ids",
            format!("{} trials", ta.len()),
            format!("{} trials", tb.len()),
        );
    }
    let pairs: Vec<(Difficulty, bool, bool)> = ta
        .iter()
        .zip(tb)
        .map(|(x, y)| (ha.objects[x.object].difficulty, x.success, y.success))
        .collect();
    let group = |d: Option<Difficulty>| {
        PairedCounts::of(
            pairs
                .iter()
                .filter(|p| d.is_none_or(|d| p.0 == d))
                .map(|p| (p.1, p.2)),
        )
    };
    Ok(PairedComparison {
        a_controller: ha.controller.clone(),
        b_controller: hb.controller.clone(),
        same_env: ha.env_config == hb.env_config,
        all: group(None),
        easy: group(Some(Difficulty::Easy)),
        hard: group(Some(Difficulty::Hard)),
    })
}

/// [`compare`] of the complete runs in the folders `a` and `b` (each the shard files of one
/// run, as `fastgrasp eval merge` reads them).
pub fn compare_dirs(a: &[PathBuf], b: &[PathBuf]) -> fastgrasp_core::Result<PairedComparison> {
    let (ha, ta) = load_run(a)?;
    let (hb, tb) = load_run(b)?;
    compare((&ha, &ta), (&hb, &tb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sign_test_matches_the_binomial_tail() {
        // 10 against 0: 2 · 0.5^10 = 0.001953125.
        assert!((sign_test(10, 0) - 0.001_953_125).abs() < 1e-12);
        assert!((sign_test(0, 10) - 0.001_953_125).abs() < 1e-12);
        // 7 against 3: 2 · (1 + 10 + 45 + 120) / 1024 = 0.34375.
        assert!((sign_test(7, 3) - 0.343_75).abs() < 1e-12);
        // An even split and no discordant pair give 1.
        assert_eq!(sign_test(5, 5), 1.0);
        assert_eq!(sign_test(0, 0), 1.0);
        // Thousands of pairs: finite, in (0, 1].
        let p = sign_test(2600, 2400);
        assert!(p > 0.0 && p < 0.01 && p.is_finite(), "{p}");
        assert!(sign_test(2500, 2499) > 0.98);
    }

    #[test]
    fn counts_split_the_discordant_pairs() {
        let c = PairedCounts::of([(true, true), (true, false), (false, true), (false, true)]);
        assert_eq!(
            (c.trials, c.a_successes, c.b_successes, c.a_only, c.b_only),
            (4, 2, 3, 1, 2)
        );
        assert!((c.delta() - 0.25).abs() < 1e-12);
        assert_eq!(c.p_value, 1.0);
    }
}
