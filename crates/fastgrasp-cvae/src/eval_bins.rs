//! 95 % intervals and object-height bins of `cvae eval` (issue 23 item 3): every figure is an
//! object-weighted mean of per-object rates (as `raw_valid_rate` and `top1_valid_rate` are),
//! per bin of resting height (`fastgrasp_eval::report::HEIGHT_BINS_CM`: < 6, 6–9, 9–13,
//! ≥ 13 cm) and over all objects. Its interval is the union of the percentile bootstrap over
//! objects (`fastgrasp_eval::stats`, 2000 resamples, deterministic by seed: objects differ) and
//! the Wilson interval of the pooled outcomes (samples or trials: the bootstrap collapses to a
//! point for a group of one object) — the more conservative of the two at each end.

use crate::eval::ObjectEval;
use fastgrasp_eval::report::{height_bin_edges, in_height_bin};
use fastgrasp_eval::stats::{BootstrapConfig, Z95, bootstrap_mean, wilson};
use serde::Serialize;

/// An object-weighted rate and its 95 % bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rate {
    pub rate: f64,
    pub ci95: [f64; 2],
    /// Objects it averages.
    pub objects: usize,
}

/// The figures of one group of objects (a height bin or all); `None` where not measured
/// (no reach check, no refinement).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupFigures {
    /// Lower bound of resting height (cm; 0 for all objects).
    pub lo_cm: f64,
    /// Upper bound (cm), `None` for the last bin and for all objects.
    pub hi_cm: Option<f64>,
    pub objects: usize,
    /// Unrefined raw samples valid.
    pub raw_valid: Option<Rate>,
    /// Unrefined ES top-1 valid.
    pub top1_valid: Option<Rate>,
    /// Unrefined ES top-1 reachable by the whole body.
    pub top1_reachable: Option<Rate>,
    /// Unrefined ES top-1 valid and reachable.
    pub top1_valid_reachable: Option<Rate>,
    /// The pipeline's unrefined choice (ES ranking, then its reach filter) valid and reachable.
    pub choice_valid_reachable: Option<Rate>,
    /// The pipeline's refined choice valid.
    pub refined_choice_valid: Option<Rate>,
    /// The pipeline's refined choice valid and reachable.
    pub refined_choice_valid_reachable: Option<Rate>,
}

/// One per-object figure: name, bootstrap stream, (successes, outcomes) of an object (None:
/// not measured).
type Metric = (&'static str, u64, fn(&ObjectEval) -> Option<(usize, usize)>);

fn per_trial(k: Option<usize>, o: &ObjectEval) -> Option<(usize, usize)> {
    k.map(|k| (k, o.top1_trials))
}

const METRICS: [Metric; 7] = [
    ("raw_valid", 1, |o| {
        Some((
            (o.raw_valid_rate * o.samples as f64).round() as usize,
            o.samples,
        ))
    }),
    ("top1_valid", 2, |o| per_trial(Some(o.top1_valid), o)),
    ("top1_reachable", 3, |o| per_trial(o.top1_reachable, o)),
    ("top1_valid_reachable", 4, |o| {
        per_trial(o.top1_valid_reachable, o)
    }),
    ("choice_valid_reachable", 5, |o| {
        per_trial(o.choice_valid_reachable, o)
    }),
    ("refined_choice_valid", 6, |o| {
        per_trial(o.refined.as_ref().map(|r| r.choice_refined_valid), o)
    }),
    ("refined_choice_valid_reachable", 7, |o| {
        per_trial(
            o.refined
                .as_ref()
                .and_then(|r| r.choice_refined_valid_reachable),
            o,
        )
    }),
];

fn rate(objs: &[&ObjectEval], m: &Metric, seed: u64, bin: u64) -> Option<Rate> {
    let kn: Vec<(usize, usize)> = objs.iter().filter_map(|o| (m.2)(o)).collect();
    if kn.is_empty() || kn.len() < objs.len() {
        return None;
    }
    let v: Vec<f64> = kn
        .iter()
        .map(|&(k, n)| k as f64 / n.max(1) as f64)
        .collect();
    let b = bootstrap_mean(&v, &BootstrapConfig::default(), seed, 100 * bin + m.1)?;
    let (k, n) = kn.iter().fold((0, 0), |a, &(k, n)| (a.0 + k, a.1 + n));
    let w = wilson(k as u64, n as u64, Z95);
    let ci95 = [b[0].min(w[0]), b[1].max(w[1])];
    Some(Rate {
        rate: v.iter().sum::<f64>() / v.len() as f64,
        ci95,
        objects: v.len(),
    })
}

fn group(
    objs: &[&ObjectEval],
    lo_cm: f64,
    hi_cm: Option<f64>,
    seed: u64,
    bin: u64,
) -> GroupFigures {
    let r = |i: usize| rate(objs, &METRICS[i], seed, bin);
    GroupFigures {
        lo_cm,
        hi_cm,
        objects: objs.len(),
        raw_valid: r(0),
        top1_valid: r(1),
        top1_reachable: r(2),
        top1_valid_reachable: r(3),
        choice_valid_reachable: r(4),
        refined_choice_valid: r(5),
        refined_choice_valid_reachable: r(6),
    }
}

/// All objects (first) and each height bin (by `ObjectEval::height_m`), intervals seeded by
/// `seed`.
pub fn summarize(objects: &[ObjectEval], seed: u64) -> (GroupFigures, Vec<GroupFigures>) {
    let all: Vec<&ObjectEval> = objects.iter().collect();
    let total = group(&all, 0.0, None, seed, 0);
    let mut bins = Vec::new();
    for (k, (lo_cm, hi_cm)) in height_bin_edges().into_iter().enumerate() {
        let inb: Vec<&ObjectEval> = objects
            .iter()
            .filter(|o| in_height_bin(o.height_m, lo_cm, hi_cm))
            .collect();
        bins.push(group(&inb, lo_cm, hi_cm, seed, k as u64 + 1));
    }
    (total, bins)
}

/// `12.3 % [8.1, 17.0]`, or `–` when not measured.
pub fn cell(r: &Option<Rate>) -> String {
    match r {
        Some(r) => format!(
            "{:.1} % [{:.1}, {:.1}]",
            100.0 * r.rate,
            100.0 * r.ci95[0],
            100.0 * r.ci95[1]
        ),
        None => "–".into(),
    }
}

/// The Markdown table of `total` and `bins`.
pub fn markdown(total: &GroupFigures, bins: &[GroupFigures]) -> String {
    let mut s = String::from(
        "| resting height | objects | raw valid | ES top-1 valid | top-1 reachable | top-1 valid and reachable | pipeline choice (reach filter) valid and reachable | refined choice valid | refined choice valid and reachable |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for g in bins.iter().chain(std::iter::once(total)) {
        let label = match (g.lo_cm, g.hi_cm) {
            (_, None) if std::ptr::eq(g, total) => "all".to_string(),
            (lo, None) => format!("≥ {lo:.0} cm"),
            (lo, Some(hi)) if lo <= 0.0 => format!("< {hi:.0} cm"),
            (lo, Some(hi)) => format!("{lo:.0}–{hi:.0} cm"),
        };
        s.push_str(&format!(
            "| {label} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            g.objects,
            cell(&g.raw_valid),
            cell(&g.top1_valid),
            cell(&g.top1_reachable),
            cell(&g.top1_valid_reachable),
            cell(&g.choice_valid_reachable),
            cell(&g.refined_choice_valid),
            cell(&g.refined_choice_valid_reachable),
        ));
    }
    s
}
