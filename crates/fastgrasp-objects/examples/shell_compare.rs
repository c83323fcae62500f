//! Before/after of the thin-shell rule: every mesh file given (or every `.stl`/`.obj` of a
//! folder) imported at scale 1 with VHACD only (`ShellConfig::max_solidity = 0`, the importer
//! before the rule) and with the default decomposition; prints a markdown table of solidity,
//! method, parts, collision / mesh volume, import seconds and the surface coverage (largest
//! distance of a mesh vertex outside every part, mm) and the rule's candidates (surface
//! patches' collision / mesh volume and uncovered volume fraction, VHACD's collision / mesh).
//!
//! `cargo run --release -p fastgrasp-objects --example shell_compare -- DIR_OR_FILES...`

use std::path::{Path, PathBuf};

use fastgrasp_objects::decompose::{
    DecompositionConfig, Method, ShellConfig, decompose, uncovered_distance,
};
use fastgrasp_objects::hull::convex_hull;
use fastgrasp_objects::import::{mesh_files, read_mesh_file};
use fastgrasp_objects::{ImportConfig, ScaleMode, import_mesh, repair_mesh};

/// The importer's mesh preparation at scale 1 (repair, outward, recentred), then the
/// decomposition: (method, parts, largest uncovered vertex distance in m, the candidates'
/// figures as text).
fn decomposition(path: &Path, cfg: &DecompositionConfig) -> (Method, usize, f64, String) {
    let mut mesh = read_mesh_file(path).expect("read mesh");
    let ext = fastgrasp_objects::geometry::norm(mesh.aabb().expect("non-empty").size());
    repair_mesh(&mut mesh, 1e-7 * ext);
    if mesh.signed_volume() < 0.0 {
        mesh.flip();
    }
    let c = mesh.aabb().expect("non-empty").center();
    mesh.translate([-c[0], -c[1], -c[2]]);
    let hull = convex_hull(&mesh.vertices).expect("hull");
    let d = decompose(&mesh, hull, cfg).expect("decomposition");
    let gap = uncovered_distance(&d.parts, &mesh.vertices);
    let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.2}"));
    let candidates = format!(
        "{} / {} / {}",
        f(d.shell_ratio),
        f(d.shell_uncovered),
        f(d.vhacd_ratio)
    );
    (d.method, d.parts.len(), gap, candidates)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut files: Vec<PathBuf> = Vec::new();
    for a in &args {
        let p = PathBuf::from(a);
        if p.is_dir() {
            files.extend(
                mesh_files(&p)
                    .expect("mesh folder")
                    .into_iter()
                    .map(|(f, _)| f),
            );
        } else {
            files.push(p);
        }
    }
    let after = DecompositionConfig::default();
    let before = DecompositionConfig {
        shell: ShellConfig {
            max_solidity: 0.0,
            ..after.shell
        },
        ..after
    };
    println!(
        "| scan | solidity | before: parts | ratio | s | gap mm | after: method | parts | ratio | s | gap mm | patches ratio / uncovered / VHACD ratio |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let (mut tb, mut ta) = (0.0, 0.0);
    for f in &files {
        let run = |dc: DecompositionConfig| {
            let cfg = ImportConfig {
                scale: ScaleMode::Factor(1.0),
                decomposition: dc,
                ..Default::default()
            };
            import_mesh(f, "x", &cfg).expect("import").1
        };
        let (rb, ra) = (run(before), run(after));
        let (_, pb, gb, _) = decomposition(f, &before);
        let (ma, pa, ga, cand) = decomposition(f, &after);
        assert_eq!(
            (pb, pa),
            (rb.parts, ra.parts),
            "same preparation as the importer"
        );
        tb += rb.seconds;
        ta += ra.seconds;
        println!(
            "| {} | {:.2} | {} | {:.2} | {:.2} | {:.2} | {:?} | {} | {:.2} | {:.2} | {:.2} | {cand} |",
            f.file_stem().unwrap().to_string_lossy(),
            ra.solidity,
            rb.parts,
            rb.collision_ratio,
            rb.seconds,
            gb * 1e3,
            ma,
            ra.parts,
            ra.collision_ratio,
            ra.seconds,
            ga * 1e3
        );
    }
    println!(
        "total import seconds: before {tb:.2}, after {ta:.2} ({} files)",
        files.len()
    );
}
