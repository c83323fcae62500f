//! Train/validation split by object (never by grasp): a seeded shuffle of the object ids within
//! each difficulty, the first `round(val_fraction · n)` of each go to validation (at least one
//! object overall when the fraction is > 0 and there are two or more objects).

use crate::dataset::GraspDataset;
use fastgrasp_core::{SeedStream, seeded_rng};
use rand::seq::SliceRandom;

/// Object ids of the two sides of the split, each sorted.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectSplit {
    pub train: Vec<String>,
    pub val: Vec<String>,
}

/// Split `ds`'s objects with `seed`.
pub fn split_by_object(ds: &GraspDataset, val_fraction: f64, seed: u64) -> ObjectSplit {
    let mut train = Vec::new();
    let mut val = Vec::new();
    let mut groups: Vec<String> = ds.objects.iter().map(|o| o.difficulty.clone()).collect();
    groups.sort();
    groups.dedup();
    for (gi, d) in groups.iter().enumerate() {
        let mut ids: Vec<String> = ds
            .objects
            .iter()
            .filter(|o| &o.difficulty == d)
            .map(|o| o.id.clone())
            .collect();
        ids.sort();
        ids.shuffle(&mut seeded_rng(seed, SeedStream::Misc, 1000 + gi as u64));
        let k = (val_fraction * ids.len() as f64).round() as usize;
        val.extend(ids.drain(..k.min(ids.len())));
        train.extend(ids);
    }
    if val.is_empty() && val_fraction > 0.0 && train.len() >= 2 {
        train.sort();
        let mut r = seeded_rng(seed, SeedStream::Misc, 999);
        train.shuffle(&mut r);
        val.push(train.pop().expect("two or more"));
    }
    train.sort();
    val.sort();
    ObjectSplit { train, val }
}
