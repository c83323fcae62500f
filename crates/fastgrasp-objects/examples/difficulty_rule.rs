//! How the imported-mesh difficulty rule (`difficulty_by_complexity`) labels the procedural
//! library, whose labels are by category: per category, the solidity range and how many
//! objects the rule calls easy and hard.
//!
//! `cargo run --release -p fastgrasp-objects --example difficulty_rule -- [SEED]`

use std::collections::BTreeMap;

use fastgrasp_core::Difficulty;
use fastgrasp_objects::hull::convex_hull;
use fastgrasp_objects::{Mesh, default_set, difficulty_by_complexity};

fn main() {
    let seed = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let set = default_set(seed).expect("procedural set");
    // category -> (label, min solidity, max solidity, rule easy, rule hard)
    let mut rows: BTreeMap<String, (Difficulty, f64, f64, usize, usize)> = BTreeMap::new();
    for o in &set {
        let m = Mesh::new(o.vertices.clone(), o.faces.clone());
        let hull = convex_hull(&m.vertices).expect("hull").signed_volume();
        let solidity = (m.signed_volume() / hull).clamp(0.0, 1.0);
        let r = rows
            .entry(o.category.clone())
            .or_insert((o.difficulty, f64::INFINITY, 0.0, 0, 0));
        r.1 = r.1.min(solidity);
        r.2 = r.2.max(solidity);
        match difficulty_by_complexity(solidity, o.dims_m) {
            Difficulty::Easy => r.3 += 1,
            Difficulty::Hard => r.4 += 1,
        }
    }
    println!(
        "| category | library label | solidity | rule: easy | rule: hard |\n|---|---|---|---|---|"
    );
    let (mut agree, mut total) = (0, 0);
    for (c, (label, lo, hi, e, h)) in &rows {
        println!("| {c} | {label:?} | {lo:.2}–{hi:.2} | {e} | {h} |");
        agree += if *label == Difficulty::Easy { e } else { h };
        total += e + h;
    }
    println!("\nrule agrees with the library label on {agree} of {total} objects");
}
