//! Collision fill of hollow mugs through the mesh importer: each procedural mug of the default
//! library (5 mm walls, 16 slabs, a handle) written as a binary STL and imported like a user's
//! scan; prints parts, solidity and collision / mesh volume per mug.
//!
//! `cargo run --release -p fastgrasp-objects --example mug_fill`

use fastgrasp_objects::stl::write_binary_stl;
use fastgrasp_objects::{ImportConfig, Mesh, ScaleMode, default_set, import_mesh};

fn main() {
    let dir = std::env::temp_dir().join("fastgrasp-mug-fill");
    std::fs::create_dir_all(&dir).expect("temp dir");
    println!("| mug | parts | solidity | collision / mesh | s |\n|---|---|---|---|---|");
    for o in default_set(0)
        .expect("library")
        .iter()
        .filter(|o| o.category == "mug")
    {
        let p = dir.join(format!("{}.stl", o.id));
        let mesh = Mesh::new(o.vertices.clone(), o.faces.clone());
        std::fs::write(&p, write_binary_stl(&mesh)).expect("write stl");
        let cfg = ImportConfig {
            scale: ScaleMode::Factor(1.0),
            ..Default::default()
        };
        match import_mesh(&p, &o.id, &cfg) {
            Ok((_, r)) => println!(
                "| {} | {} | {:.3} | {:.2} | {:.2} |",
                o.id, r.parts, r.solidity, r.collision_ratio, r.seconds
            ),
            Err(e) => println!("| {} | error: {e} | | | |", o.id),
        }
    }
}
