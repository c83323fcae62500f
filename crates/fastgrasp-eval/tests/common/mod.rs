//! Setup shared by the eval tests: the shipped held-out grasp dataset as guidance that the
//! reach follower's own check accepts.

use std::path::Path;
use std::sync::Arc;

use fastgrasp_core::ObjectModel;
use fastgrasp_env::{EnvConfig, ModelBank};
use fastgrasp_eval::dataset_guidance::{ReachableDatasetGuidance, load_dataset};
use fastgrasp_eval::reach_follower::ReachFollowerParams;

/// `data/grasps/test-table`: validated grasps of the 96 held-out objects.
pub fn dataset() -> &'static Path {
    Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/grasps/test-table"
    ))
}

/// The model bank of `objects` for `cfg`'s robot, and the dataset's grasps of them filtered by
/// the default follower's reach check (pre-shaped pre-grasp and descent).
pub fn follower_guidance(
    objects: &[ObjectModel],
    cfg: &EnvConfig,
) -> (Arc<ModelBank>, Arc<ReachableDatasetGuidance>) {
    let bank =
        Arc::new(ModelBank::for_robot(objects.to_vec(), Default::default(), &cfg.robot).unwrap());
    let grasps = load_dataset(dataset(), objects, 0).unwrap();
    let guidance = ReachableDatasetGuidance::for_follower(
        bank.clone(),
        grasps,
        cfg.clone(),
        &ReachFollowerParams::default(),
    )
    .unwrap();
    (bank, Arc::new(guidance))
}
