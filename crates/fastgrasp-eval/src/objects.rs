//! Where the evaluated objects come from (the one function that resolves `--objects`):
//! `test` = the held-out split of the default 418-object library (60 easy + 36 hard),
//! `train` = its training split (322 objects; grasp synthesis),
//! `primitives` = the four built-in primitives (quick checks), or a set folder written by
//! `fastgrasp objects generate|import` (its test split, or every object if it has none).

use std::path::Path;

use fastgrasp_core::{ObjectModel, Split};
use fastgrasp_objects::library::{LibraryConfig, build, plan};

/// Resolve an `--objects` argument to the evaluated objects, in a fixed order.
/// `library_seed` is the object library's seed (the default set uses 0).
pub fn load_objects(source: &str, library_seed: u64) -> fastgrasp_core::Result<Vec<ObjectModel>> {
    match source {
        "test" | "train" => {
            let want = if source == "test" {
                Split::Test
            } else {
                Split::Train
            };
            let cfg = LibraryConfig {
                seed: library_seed,
                ..Default::default()
            };
            let entries = plan(&cfg).map_err(|e| fastgrasp_core::Error::Other(e.to_string()))?;
            entries
                .iter()
                .filter(|e| e.split == want)
                .map(|e| {
                    build(&cfg, e).map_err(|err| fastgrasp_core::Error::Other(err.to_string()))
                })
                .collect()
        }
        "primitives" => Ok(fastgrasp_sim::primitives::default_primitives()),
        dir => {
            let p = Path::new(dir);
            if !p.is_dir() {
                return Err(fastgrasp_core::Error::config(
                    "--objects",
                    format!(
                        "`{dir}` is neither `test`, `train`, `primitives` nor a set folder (write one with `fastgrasp objects generate --out DIR`)"
                    ),
                ));
            }
            let all = fastgrasp_objects::load_set(p).map_err(|e| fastgrasp_core::Error::Input {
                path: p.into(),
                msg: e.to_string(),
            })?;
            let test: Vec<ObjectModel> = all
                .iter()
                .filter(|o| o.split == Split::Test)
                .cloned()
                .collect();
            Ok(if test.is_empty() { all } else { test })
        }
    }
}
