//! Decomposition settings against collision fill: for each mesh file given, import it with a
//! few `DecompositionConfig`s and print parts, collision / mesh volume and seconds.
//!
//! `cargo run --release -p fastgrasp-objects --example decompose_sweep -- FILE.stl ...`

use std::path::Path;

use fastgrasp_objects::{DecompositionConfig, ImportConfig, ScaleMode, import_mesh};

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    let d = DecompositionConfig::default();
    let cfg = |resolution: u32, max_hulls: u32| DecompositionConfig {
        resolution,
        max_hulls,
        ..d
    };
    let configs = [
        ("default (64, 16)", d),
        ("res 128", cfg(128, 16)),
        ("32 parts", cfg(64, 32)),
        ("res 128, 32 parts", cfg(128, 32)),
        ("64 parts", cfg(64, 64)),
        ("res 128, 64 parts", cfg(128, 64)),
    ];
    println!("| file | config | parts | collision / mesh | s |");
    for f in &files {
        for (name, dc) in &configs {
            let cfg = ImportConfig {
                scale: ScaleMode::Factor(1.0),
                decomposition: *dc,
                ..Default::default()
            };
            let p = Path::new(f);
            match import_mesh(p, "x", &cfg) {
                Ok((_, r)) => println!(
                    "| {} | {name} | {} | {:.2} | {:.2} |",
                    p.file_name().unwrap().to_string_lossy(),
                    r.parts,
                    r.collision_ratio,
                    r.seconds
                ),
                Err(e) => println!("| {f} | {name} | error: {e} | | |"),
            }
        }
    }
}
