//! Why the Burgess et al. controller's episodes end: runs it (parameters from an optional
//! TOML) on the held-out test objects at the paper's setting and prints, per end reason, the
//! count, the mean closest grasp-point–object distance, the share of episodes with any touch
//! and the mean step of the closest approach. A diagnostic for tuning the demonstrator.
//!
//! `cargo run --release -p fastgrasp-eval --example burgess_ends -- [PARAMS.toml] [TRIALS_PER_OBJECT]`

use std::collections::BTreeMap;
use std::sync::Arc;

use fastgrasp_env::{EnvConfig, HeuristicGuidance, ModelBank};
use fastgrasp_eval::burgess::controller::grasp_point;
use fastgrasp_eval::burgess::{BurgessFactory, BurgessParams};
use fastgrasp_eval::trial::{TrialEvent, TrialRunner};
use fastgrasp_eval::{CloudKind, StateView};
use rayon::prelude::*;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let params = match args.first() {
        Some(p) => BurgessParams::from_toml_str(
            &std::fs::read_to_string(p).map_err(|e| format!("{p}: {e}"))?,
        )
        .map_err(|e| format!("{p}: {e}"))?,
        None => BurgessParams::default(),
    };
    let per: u32 = args
        .get(1)
        .map_or(Ok(1), |s| s.parse())
        .map_err(|e| format!("TRIALS_PER_OBJECT: {e}"))?;
    let objects = fastgrasp_eval::objects::load_objects("test", 0).map_err(|e| e.to_string())?;
    let n = objects.len() as u64 * per as u64;
    let bank = Arc::new(ModelBank::new(objects, Default::default()).map_err(|e| e.to_string())?);
    let factory = BurgessFactory { params };
    let runner = TrialRunner {
        env_config: Arc::new(EnvConfig::default()),
        bank,
        guidance: Arc::new(HeuristicGuidance),
        factory: &factory,
        point_cloud: CloudKind::Full,
        seed: 0,
        trials_per_object: per,
    };
    // (reason, closest distance m, step of it, any touch)
    let rows: Vec<(String, f64, u32, bool)> = (0..n)
        .into_par_iter()
        .map(|t| {
            let (mut best, mut at, mut touched) = (f64::INFINITY, 0u32, false);
            let rec = runner
                .run_observed(t, &mut |ev, env| {
                    if let TrialEvent::Step { step, .. } = ev {
                        let s = StateView::new(env);
                        let g = grasp_point(&s);
                        let o = s.object_point();
                        let d =
                            ((g.x - o[0]).powi(2) + (g.y - o[1]).powi(2) + (g.z - o[2]).powi(2))
                                .sqrt();
                        if d < best {
                            (best, at) = (d, step);
                        }
                        touched |= s.touch().iter().any(|b| *b);
                    }
                })
                .map_err(|e| e.to_string())?;
            let key = if rec.detail.is_empty() {
                rec.reason.clone()
            } else {
                format!("{} ({})", rec.reason, rec.detail)
            };
            Ok((key, best, at, touched))
        })
        .collect::<Result<_, String>>()?;
    let mut by: BTreeMap<String, Vec<(f64, u32, bool)>> = BTreeMap::new();
    for (k, d, s, t) in rows {
        by.entry(k).or_default().push((d, s, t));
    }
    println!("{n} trials (test objects × {per}), paper setting, seed 0");
    println!("count  reason                      closest (m)  at step  touched");
    for (k, v) in by {
        let c = v.len() as f64;
        println!(
            "{:5}  {:26}  {:10.3}  {:7.1}  {:6.0} %",
            v.len(),
            k,
            v.iter().map(|x| x.0).sum::<f64>() / c,
            v.iter().map(|x| x.1 as f64).sum::<f64>() / c,
            100.0 * v.iter().filter(|x| x.2).count() as f64 / c
        );
    }
    Ok(())
}
