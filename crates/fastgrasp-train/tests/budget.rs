//! `fastgrasp tables train`'s budget runs on the CI smoke preset (primitives, heuristic
//! guidance, 4 envs): an interrupted run resumes to exactly the budget's iteration, its
//! checkpoint ships without the optimiser state and loads as a policy, a second call trains
//! nothing, and a run folder trained with another preset is refused.

use std::path::{Path, PathBuf};

use fastgrasp_eval::table_runner::TablesTrainConfig;
use fastgrasp_train::budget::{BudgetStatus, budget_preset, train_at_budget};
use fastgrasp_train::train::{TrainOptions, train};

fn smoke() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/train/smoke.toml")
}

#[test]
fn a_budget_run_resumes_to_its_iteration_ships_once_and_refuses_another_preset() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = TablesTrainConfig {
        runs: dir.path().join("runs"),
        shipped: dir.path().join("models"),
        iterations: 2,
        threads: 1,
    };
    // A run interrupted after 1 of its 2 iterations.
    let preset = budget_preset(&smoke(), &cfg).unwrap();
    let run = cfg.run_dir(&smoke()).unwrap();
    assert_eq!(run, dir.path().join("runs/smoke"));
    train(
        &preset,
        &TrainOptions {
            out: run.clone(),
            iterations: Some(1),
            resume: false,
            progress: false,
        },
    )
    .unwrap();
    let o = train_at_budget(&smoke(), &cfg).unwrap();
    assert_eq!(o.status, BudgetStatus::Resumed);
    assert_eq!((o.from_iteration, o.iterations), (1, 2));
    let shipped = dir.path().join("models/smoke");
    let ck = shipped.join("checkpoints/iter_000002");
    assert!(ck.join("model.bpk").is_file() && ck.join("state.json").is_file());
    assert!(
        !ck.join("optim.bpk").exists(),
        "the optimiser state stays in the run"
    );
    assert_eq!(
        std::fs::read_to_string(shipped.join("checkpoints/latest")).unwrap(),
        "iter_000002"
    );
    for f in ["preset.toml", "metrics.csv", "summary.json"] {
        assert!(shipped.join(f).is_file(), "{f}");
    }
    // What the table runners load: the shipped checkpoint with its preset.
    fastgrasp_train::PolicyFactory::load(&ck).unwrap();
    fastgrasp_train::learned_setup(&ck, None, fastgrasp_eval::CloudKind::Full, 1).unwrap();
    // Nothing left to do.
    let again = train_at_budget(&smoke(), &cfg).unwrap();
    assert_eq!(again.status, BudgetStatus::Shipped);

    // Another budget over a run folder whose preset was changed: refused, nothing written.
    let cfg3 = TablesTrainConfig {
        shipped: dir.path().join("models3"),
        iterations: 3,
        ..cfg.clone()
    };
    let own = run.join("preset.toml");
    let text = std::fs::read_to_string(&own).unwrap();
    std::fs::write(&own, text.replace("seed = 0", "seed = 7")).unwrap();
    let e = train_at_budget(&smoke(), &cfg3).unwrap_err().to_string();
    assert!(
        e.contains("another preset") && e.contains("runs/smoke"),
        "{e}"
    );
    assert!(!dir.path().join("models3").exists());
    // Restored, the same run goes on from 2 to 3.
    std::fs::write(&own, text).unwrap();
    let o3 = train_at_budget(&smoke(), &cfg3).unwrap();
    assert_eq!((o3.status, o3.from_iteration), (BudgetStatus::Resumed, 2));
    assert!(
        dir.path()
            .join("models3/smoke/checkpoints/iter_000003/model.bpk")
            .is_file()
    );
}
