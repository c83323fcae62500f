//! The record of a finished PPO iteration: its [`IterationLog`], the reward-curve history
//! point, and its `metrics.csv` row (the columns `Runner::csv_columns` names, in order).

use super::{IterationLog, Runner, mean};
use crate::checkpoint::HistoryPoint;
use crate::ppo::UpdateStats;
use fastgrasp_core::Result;

/// Seconds a PPO iteration spent collecting (env + inference), in the env alone, and in the
/// update.
pub(super) struct PhaseTimes {
    pub rollout_s: f64,
    pub env_s: f64,
    pub update_s: f64,
}

impl Runner {
    /// Count the iteration, then log it: the recent episode statistics into an
    /// [`IterationLog`], a history point, and a CSV row.
    pub(super) fn log_iteration(
        &mut self,
        times: PhaseTimes,
        stats: UpdateStats,
    ) -> Result<IterationLog> {
        let PhaseTimes {
            rollout_s,
            env_s,
            update_s,
        } = times;
        self.state.iteration += 1;
        let total = rollout_s + update_s;
        self.state.elapsed_s += total;
        let (mean_return, mean_length) = self.recent_means();
        let success_rate = mean(&self.state.ep_success);
        let terms = self.recent_term_means();
        let log = IterationLog {
            iteration: self.state.iteration,
            env_steps: self.state.env_steps,
            sps: (self.env.num_envs() * self.cfg.runner.num_steps_per_env) as f64 / total.max(1e-9),
            rollout_s,
            env_s,
            update_s,
            mean_return,
            mean_length,
            success_rate,
            terms: terms.clone(),
            stats,
        };
        self.state.history.push(HistoryPoint {
            iteration: log.iteration,
            env_steps: log.env_steps,
            mean_return,
            terms: if mean_return.is_some() {
                terms
            } else {
                Vec::new()
            },
            success_rate,
        });
        self.append_csv_row(&log)?;
        Ok(log)
    }

    /// Mean per-episode sum of each reward term over the recent episodes (NaN without any).
    fn recent_term_means(&self) -> Vec<f64> {
        let nt = self.state.term_names.len();
        if self.state.ep_terms.is_empty() {
            vec![f64::NAN; nt]
        } else {
            (0..nt)
                .map(|k| {
                    self.state
                        .ep_terms
                        .iter()
                        .map(|t| t.get(k).copied().unwrap_or(0.0))
                        .sum::<f64>()
                        / self.state.ep_terms.len() as f64
                })
                .collect()
        }
    }

    /// `metrics.csv`'s header: CleanRL's keys, the update statistics, the BC terms (when
    /// `bc_coef > 0`), `reward/<term>`, and the curriculum (when the env has one).
    pub(super) fn csv_columns(&self) -> Vec<String> {
        let mut c: Vec<String> = [
            "iteration",
            "env_steps",
            "time_s",
            "charts/SPS",
            "time/rollout_s",
            "time/env_s",
            "time/update_s",
            "charts/episodic_return",
            "charts/episodic_length",
            "charts/success_rate",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        c.extend(
            UpdateStats::default()
                .pairs()
                .iter()
                .map(|(k, _)| k.to_string()),
        );
        if self.cfg.algorithm.bc_coef > 0.0 {
            c.extend(["losses/bc_loss", "losses/bc_mse", "charts/bc_weight"].map(String::from));
        }
        c.extend(self.state.term_names.iter().map(|t| format!("reward/{t}")));
        if self.env.curriculum().is_some() {
            c.push("charts/curriculum".into());
        }
        c
    }

    /// Append `log`'s row (the columns of `Runner::csv_columns`) to `metrics.csv`, reading
    /// the env's curriculum into the state on the way.
    fn append_csv_row(&mut self, log: &IterationLog) -> Result<()> {
        let mut row = vec![
            log.iteration as f64,
            log.env_steps as f64,
            self.state.elapsed_s,
            log.sps,
            log.rollout_s,
            log.env_s,
            log.update_s,
            log.mean_return.unwrap_or(f64::NAN),
            log.mean_length.unwrap_or(f64::NAN),
            log.success_rate.unwrap_or(f64::NAN),
        ];
        row.extend(log.stats.pairs().iter().map(|(_, v)| *v));
        if self.cfg.algorithm.bc_coef > 0.0 {
            row.extend([log.stats.bc_loss, log.stats.bc_mse, log.stats.bc_weight]);
        }
        row.extend(log.terms.iter().copied());
        self.state.curriculum = self.env.curriculum();
        if let Some(d) = self.state.curriculum {
            row.push(d);
        }
        self.csv.as_mut().expect("csv open").append(&row)?;
        Ok(())
    }
}
