//! The procedural object library (paper §V-A: 418 objects, test = 60 easy + 36 hard, split by
//! object), deterministic by seed through `seeded_rng(seed, SeedStream::Objects, index)`.

use fastgrasp_core::{Difficulty, ObjectModel, SeedStream, Split, seeded_rng};
use rand::RngExt;

use crate::assemble::{ObjectSpec, assemble};
use crate::easy::{EASY_CATEGORIES, EASY_MASS_KG, easy_pieces};
use crate::error::ObjectError;
use crate::hard::{HARD_CATEGORIES, HARD_MASS_KG, hard_pieces};

/// Size and split of a generated set; categories share each difficulty's count evenly (the
/// first categories take the remainder), and so do the test objects.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LibraryConfig {
    /// Seed of every random draw (shapes, sizes, masses, split).
    pub seed: u64,
    /// Easy objects in the set.
    pub easy: usize,
    /// Hard objects in the set.
    pub hard: usize,
    /// Easy objects in the test split (paper: 60).
    pub test_easy: usize,
    /// Hard objects in the test split (paper: 36).
    pub test_hard: usize,
    /// Material density range (kg/m³); mass = density × volume, clamped to the difficulty's
    /// mass range (easy 50–500 g, hard 10–500 g).
    pub density_kg_m3: (f64, f64),
}

impl Default for LibraryConfig {
    /// 418 objects: 250 easy (60 test) and 168 hard (36 test), seed 0, densities 300–1000 kg/m³.
    fn default() -> Self {
        LibraryConfig {
            seed: 0,
            easy: 250,
            hard: 168,
            test_easy: 60,
            test_hard: 36,
            density_kg_m3: (300.0, 1000.0),
        }
    }
}

/// One entry of the generation plan: which object to make.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanEntry {
    /// Position in the set; also the RNG stream index.
    pub index: usize,
    pub id: String,
    pub category: &'static str,
    pub difficulty: Difficulty,
    pub split: Split,
}

/// `total` shared over `n` bins: the first `total % n` get one more.
fn share(total: usize, n: usize) -> Vec<usize> {
    (0..n)
        .map(|i| total / n + usize::from(i < total % n))
        .collect()
}

/// The ids, categories and splits of the set, without building any geometry.
pub fn plan(cfg: &LibraryConfig) -> Result<Vec<PlanEntry>, ObjectError> {
    if cfg.test_easy > cfg.easy || cfg.test_hard > cfg.hard {
        return Err(ObjectError::Config {
            key: "test_easy/test_hard".into(),
            msg: format!(
                "test counts ({} easy, {} hard) exceed the set ({} easy, {} hard); lower them",
                cfg.test_easy, cfg.test_hard, cfg.easy, cfg.hard
            ),
        });
    }
    let mut out = Vec::new();
    let groups: [(&[&'static str], usize, usize, Difficulty); 2] = [
        (&EASY_CATEGORIES, cfg.easy, cfg.test_easy, Difficulty::Easy),
        (&HARD_CATEGORIES, cfg.hard, cfg.test_hard, Difficulty::Hard),
    ];
    let mut cat_index = 0u64;
    for (cats, total, test, difficulty) in groups {
        let counts = share(total, cats.len());
        // Test objects per category, never more than the category holds.
        let mut tests = share(test, cats.len());
        let mut spill: usize = 0;
        for (t, c) in tests.iter_mut().zip(&counts) {
            if *t > *c {
                spill += *t - *c;
                *t = *c;
            }
        }
        for (t, c) in tests.iter_mut().zip(&counts) {
            let extra = spill.min(c - *t);
            *t += extra;
            spill -= extra;
        }
        for ((cat, &count), &n_test) in cats.iter().zip(&counts).zip(&tests) {
            // Choose the test members of this category by a seeded shuffle.
            let mut order: Vec<usize> = (0..count).collect();
            let mut rng = seeded_rng(cfg.seed, SeedStream::Objects, 1 << 32 | cat_index);
            for i in (1..order.len()).rev() {
                let j = rng.random_range(0..=i);
                order.swap(i, j);
            }
            let test_set: std::collections::HashSet<usize> =
                order[..n_test].iter().copied().collect();
            for k in 0..count {
                out.push(PlanEntry {
                    index: out.len(),
                    id: format!("{cat}_{k:03}"),
                    category: cat,
                    difficulty,
                    split: if test_set.contains(&k) {
                        Split::Test
                    } else {
                        Split::Train
                    },
                });
            }
            cat_index += 1;
        }
    }
    Ok(out)
}

/// Build one planned object.
pub fn build(cfg: &LibraryConfig, e: &PlanEntry) -> Result<ObjectModel, ObjectError> {
    let mut rng = seeded_rng(cfg.seed, SeedStream::Objects, e.index as u64);
    let (pieces, mass_range) = match e.difficulty {
        Difficulty::Easy => (easy_pieces(e.category, &mut rng), EASY_MASS_KG),
        Difficulty::Hard => (hard_pieces(e.category, &mut rng), HARD_MASS_KG),
    };
    let pieces =
        pieces.ok_or_else(|| ObjectError::Other(format!("unknown category `{}`", e.category)))?;
    let volume: f64 = pieces.iter().map(|p| p.volume()).sum();
    let (lo, hi) = cfg.density_kg_m3;
    let density = if hi > lo {
        rng.random_range(lo..hi)
    } else {
        lo
    };
    let mass_kg = (density * volume).clamp(mass_range.0, mass_range.1);
    let spec = ObjectSpec {
        id: e.id.clone(),
        category: e.category.into(),
        difficulty: e.difficulty,
        split: e.split,
        pieces,
        mass_kg,
    };
    assemble(spec).map_err(|issue| ObjectError::Mesh {
        what: format!("procedural object `{}`", e.id),
        issue,
    })
}

/// Generate the whole set; `progress(done, total)` is called after each object.
pub fn generate(
    cfg: &LibraryConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<ObjectModel>, ObjectError> {
    let entries = plan(cfg)?;
    let mut out = Vec::with_capacity(entries.len());
    for e in &entries {
        out.push(build(cfg, e)?);
        progress(out.len(), entries.len());
    }
    Ok(out)
}

/// The default 418-object set for `seed`.
pub fn default_set(seed: u64) -> Result<Vec<ObjectModel>, ObjectError> {
    generate(
        &LibraryConfig {
            seed,
            ..Default::default()
        },
        |_, _| {},
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_plan_has_418_objects_and_a_60_36_test_split() {
        let p = plan(&LibraryConfig::default()).unwrap();
        assert_eq!(p.len(), 418);
        let count = |d, s| {
            p.iter()
                .filter(|e| e.difficulty == d && e.split == s)
                .count()
        };
        assert_eq!(count(Difficulty::Easy, Split::Test), 60);
        assert_eq!(count(Difficulty::Hard, Split::Test), 36);
        let ids: std::collections::HashSet<_> = p.iter().map(|e| &e.id).collect();
        assert_eq!(ids.len(), 418, "ids are unique");
        for cat in EASY_CATEGORIES.iter().chain(&HARD_CATEGORIES) {
            assert!(
                p.iter()
                    .any(|e| e.category == *cat && e.split == Split::Test),
                "{cat} has test objects"
            );
        }
    }

    #[test]
    fn too_many_test_objects_is_a_config_error() {
        let cfg = LibraryConfig {
            easy: 10,
            test_easy: 11,
            ..Default::default()
        };
        assert!(matches!(plan(&cfg), Err(ObjectError::Config { .. })));
    }
}
