//! `fastgrasp tables train`: train every learned row of `configs/tables.toml` with the shared
//! budget of its `[train]` table (`fastgrasp_train::budget`), resumable across sessions, and
//! ship each row's checkpoint at that budget where `tables table1|table2` read it.

use std::time::Instant;

use fastgrasp_eval::table_runner::{TablesConfig, TablesTrainConfig};
use fastgrasp_train::budget::{BudgetStatus, train_at_budget};
use serde_json::json;

use super::Output;
use super::tables::Args;

pub fn run(cfg: &TablesConfig, a: &Args) -> anyhow::Result<Output> {
    let t0 = Instant::now();
    let mut train_cfg = cfg.train.clone();
    if a.threads > 0 {
        train_cfg.threads = a.threads;
    }
    let mut presets = cfg.presets();
    if !a.only.is_empty() {
        let stems: Vec<String> = presets
            .iter()
            .map(|p| TablesTrainConfig::stem(p).map_err(anyhow::Error::msg))
            .collect::<anyhow::Result<_>>()?;
        for o in &a.only {
            if !stems.contains(o) {
                anyhow::bail!(
                    "--only `{o}`: no learned row of the tables config trains a preset of that \
                     name; the presets are: {}",
                    stems.join(", ")
                );
            }
        }
        presets.retain(|p| {
            TablesTrainConfig::stem(p)
                .map(|s| a.only.contains(&s))
                .unwrap_or(false)
        });
    }
    if presets.is_empty() {
        anyhow::bail!(
            "the tables config has no rows with a `preset`; see configs/tables.toml for the learned rows"
        );
    }
    let mut rows = Vec::new();
    let mut human = String::new();
    for (i, p) in presets.iter().enumerate() {
        eprintln!(
            "[{}/{}] {} — {} iterations into {}",
            i + 1,
            presets.len(),
            p.display(),
            train_cfg.iterations,
            train_cfg.run_dir(p).map_err(anyhow::Error::msg)?.display()
        );
        let o = train_at_budget(p, &train_cfg)?;
        let what = match o.status {
            BudgetStatus::Shipped => "already shipped".to_string(),
            BudgetStatus::ShippedFromRun => "run at the budget, shipped".to_string(),
            BudgetStatus::Trained | BudgetStatus::Resumed => format!(
                "trained {} → {} in {:.0} s (training success {}), shipped",
                o.from_iteration,
                o.iterations,
                o.wall_s,
                o.final_success_rate
                    .map(|r| format!("{:.1} %", 100.0 * r))
                    .unwrap_or_else(|| "-".into())
            ),
        };
        human += &format!("{}: {what} → {}\n", o.stem, o.shipped.display());
        rows.push(serde_json::to_value(&o)?);
    }
    Ok(Output {
        json: a.json,
        human,
        value: json!({
            "table": "train",
            "iterations": train_cfg.iterations,
            "rows": rows,
            "wall_s": t0.elapsed().as_secs_f64(),
        }),
    })
}
