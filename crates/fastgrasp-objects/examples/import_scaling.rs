//! Import time against mesh size: a scan's triangles split 1-to-4 `k` times (the same shape
//! with 4^k times the triangles), each written as binary STL and imported; prints triangles,
//! seconds, parts and collision / mesh volume.
//!
//! `cargo run --release -p fastgrasp-objects --example import_scaling -- FILE.stl [K]`

use std::collections::HashMap;
use std::time::Instant;

use fastgrasp_objects::import::read_mesh_file;
use fastgrasp_objects::stl::write_binary_stl;
use fastgrasp_objects::{ImportConfig, Mesh, ScaleMode, import_mesh};

/// Split every triangle into four at its edge midpoints (shared midpoints stay shared).
fn subdivide(m: &Mesh) -> Mesh {
    let mut v = m.vertices.clone();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut at = |a: u32, b: u32, v: &mut Vec<[f64; 3]>| -> u32 {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            let (p, q) = (v[a as usize], v[b as usize]);
            v.push([
                (p[0] + q[0]) / 2.0,
                (p[1] + q[1]) / 2.0,
                (p[2] + q[2]) / 2.0,
            ]);
            (v.len() - 1) as u32
        })
    };
    let mut f = Vec::with_capacity(m.faces.len() * 4);
    for &[a, b, c] in &m.faces {
        let (ab, bc, ca) = (at(a, b, &mut v), at(b, c, &mut v), at(c, a, &mut v));
        f.extend_from_slice(&[[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Mesh::new(v, f)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let file = args.get(1).expect("usage: import_scaling FILE.stl [K]");
    let k: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2);
    let mut mesh = read_mesh_file(std::path::Path::new(file)).expect("read mesh");
    mesh.weld(1e-9);
    let dir = std::env::temp_dir().join("fastgrasp-import-scaling");
    std::fs::create_dir_all(&dir).expect("temp dir");
    let cfg = ImportConfig {
        scale: ScaleMode::Factor(1.0),
        ..Default::default()
    };
    println!(
        "| triangles | s (import_mesh, read included) | parts | collision / mesh |\n|---|---|---|---|"
    );
    for level in 0..=k {
        let p = dir.join(format!("level{level}.stl"));
        std::fs::write(&p, write_binary_stl(&mesh)).expect("write");
        let t = Instant::now();
        let (_, r) = import_mesh(&p, "x", &cfg).expect("import");
        println!(
            "| {} | {:.2} | {} | {:.2} |",
            mesh.faces.len(),
            t.elapsed().as_secs_f64(),
            r.parts,
            r.collision_ratio
        );
        mesh = subdivide(&mesh);
    }
}
