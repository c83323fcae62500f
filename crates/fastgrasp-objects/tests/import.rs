//! Mesh import: OBJ and ASCII/binary STL cubes come in as one convex part with
//! mass = density × volume after scale normalisation; a non-convex L prism is decomposed by
//! VHACD into several convex parts that MuJoCo compiles; a folder loads as a set; broken,
//! truncated, empty, open and unsupported files give errors that name the file and the fix.

mod common;

use std::path::Path;

use fastgrasp_core::Difficulty;
use fastgrasp_objects::import::import_mesh;
use fastgrasp_objects::obj::write_obj;
use fastgrasp_objects::scene::{compile, table_scene};
use fastgrasp_objects::stl::{write_ascii_stl, write_binary_stl};
use fastgrasp_objects::tessellate::box_mesh;
use fastgrasp_objects::{ImportConfig, ScaleMode, TableSceneConfig, load_mesh_folder};

fn cube_mm() -> fastgrasp_objects::Mesh {
    // A 50 mm cube in millimetres.
    box_mesh([25.0, 25.0, 25.0])
}

#[test]
fn cube_in_every_format_imports_as_one_convex_part_with_density_mass() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        ("cube.obj", write_obj(&cube_mm()).into_bytes()),
        ("cube_bin.stl", write_binary_stl(&cube_mm())),
        (
            "cube_ascii.STL",
            write_ascii_stl(&cube_mm(), "cube").into_bytes(),
        ),
    ];
    let cfg = ImportConfig {
        scale: ScaleMode::Factor(0.001),
        density_kg_m3: 800.0,
        ..Default::default()
    };
    for (name, bytes) in &files {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        let (o, r) = import_mesh(&p, "cube", &cfg).unwrap();
        assert!(
            r.convex && r.parts == 1 && r.watertightness.is_watertight(),
            "{name}: {r:?}"
        );
        // 5 cm cube: 125 cm^3 x 800 kg/m^3 = 100 g.
        assert!(
            (o.mass_kg - 0.1).abs() < 1e-6,
            "{name}: mass {} kg",
            o.mass_kg
        );
        assert!(
            o.dims_m.iter().all(|d| (d - 0.05).abs() < 1e-6),
            "{name}: {:?}",
            o.dims_m
        );
        assert_eq!(o.difficulty, Difficulty::Easy);
    }
    let fit = ImportConfig::default();
    let (o, r) = import_mesh(&dir.path().join("cube.obj"), "cube", &fit).unwrap();
    assert!(
        (o.dims_m[0] - 0.12).abs() < 1e-9 && (r.scale - 0.12 / 50.0).abs() < 1e-12,
        "largest extent fitted to 12 cm"
    );
}

#[test]
fn non_convex_l_prism_is_decomposed_and_compiles_in_mujoco() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ell.obj");
    std::fs::write(&p, write_obj(&common::l_prism(0.1, 0.03))).unwrap();
    let cfg = ImportConfig {
        scale: ScaleMode::Factor(1.0),
        ..Default::default()
    };
    let (o, r) = import_mesh(&p, "ell", &cfg).unwrap();
    assert!(!r.convex, "an L is not convex");
    assert!(r.parts >= 2, "VHACD splits the L into {} parts", r.parts);
    assert_eq!(o.difficulty, Difficulty::Hard);
    // L area 0.1^2 - 0.05^2 = 0.0075 m^2, x 0.03 m = 225 cm^3, x 500 kg/m^3 = 112.5 g.
    assert!((o.mass_kg - 0.1125).abs() < 1e-9, "mass {} kg", o.mass_kg);
    // Its hull adds the 37.5 cm^3 triangle across the notch; parts that follow the L leave
    // nearly all of it open.
    let open = r.cavity_open_fraction.expect("an L has a notch");
    eprintln!(
        "L prism: cavity open {open:.3}, collision / mesh {:.3}",
        r.collision_ratio
    );
    assert!(open > 0.8, "cavity open {open:.3}");
    let scene = table_scene(&[&o], &TableSceneConfig::default()).unwrap();
    let m = compile(&scene.xml, "ell").unwrap();
    assert_eq!(m.ffi().ngeom as usize, 2 + r.parts, "floor + table + parts");
}

fn import_err(dir: &Path, name: &str, bytes: &[u8]) -> String {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    let e = import_mesh(&p, "x", &ImportConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains(name), "error names the file: {e}");
    e
}

#[test]
fn broken_truncated_and_empty_files_give_errors_naming_file_and_fix() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = write_binary_stl(&cube_mm());
    let ascii = write_ascii_stl(&cube_mm(), "cube");
    let obj = write_obj(&cube_mm());

    assert!(import_err(d, "empty.stl", b"").contains("empty"));
    assert!(import_err(d, "empty.obj", b"").contains("empty"));
    assert!(import_err(d, "cut.stl", &bin[..bin.len() - 20]).contains("truncated"));
    assert!(import_err(d, "cut_header.stl", &bin[..40]).contains("truncated"));
    assert!(
        import_err(d, "cut_ascii.stl", &ascii.as_bytes()[..ascii.len() * 2 / 3])
            .contains("truncated")
    );
    let cut_obj = &obj[..obj.len() - 10];
    let e = import_err(d, "cut.obj", cut_obj.as_bytes());
    assert!(e.contains("line"), "{e}");
    assert!(import_err(d, "garbage.obj", b"v 1 2 banana\n").contains("vertex needs 3 numbers"));
    assert!(import_err(d, "binary.obj", &[0xff, 0xfe, 0x00, 0x01]).contains("not a text file"));
    assert!(
        import_err(d, "points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n").contains("no faces")
    );
    assert!(import_err(d, "mesh.ply", b"ply\n").contains("use .obj or .stl"));
    // A cube with one triangle missing is open.
    let mut open = cube_mm();
    open.faces.pop();
    let e = import_err(d, "open.obj", write_obj(&open).as_bytes());
    assert!(
        e.contains("not watertight") && e.contains("allow_open"),
        "{e}"
    );
    let nan = "v nan 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
    assert!(import_err(d, "nan.obj", nan.as_bytes()).contains("NaN"));
    // Open meshes are accepted on request, as their convex hull.
    let (o, r) = import_mesh(
        &d.join("open.obj"),
        "open",
        &ImportConfig {
            allow_open: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!r.watertightness.is_watertight() && r.parts == 1 && o.mass_kg > 0.0);
}

#[test]
fn a_folder_of_meshes_loads_as_a_set_and_an_empty_folder_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a cube.obj"), write_obj(&cube_mm())).unwrap();
    std::fs::write(
        dir.path().join("ell.stl"),
        write_binary_stl(&common::l_prism(100.0, 30.0)),
    )
    .unwrap();
    std::fs::write(dir.path().join("notes.txt"), "not a mesh").unwrap();
    let set = load_mesh_folder(dir.path(), &ImportConfig::default()).unwrap();
    let ids: Vec<_> = set.iter().map(|(o, _)| o.id.as_str()).collect();
    assert_eq!(ids, ["a_cube", "ell"]);
    let empty = tempfile::tempdir().unwrap();
    let e = load_mesh_folder(empty.path(), &ImportConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no .obj or .stl files"), "{e}");
}

#[test]
fn the_cavity_open_fraction_is_the_free_share_of_the_space_inside_the_hull() {
    use fastgrasp_objects::cavity_open_fraction;
    // A 20 cm^3 shell in a 100 cm^3 hull colliding as 40 cm^3: 60 of the 80 cm^3 stay free.
    let f = cavity_open_fraction(20e-6, 100e-6, 40e-6).unwrap();
    assert!((f - 0.75).abs() < 1e-12, "{f}");
    // Parts as large as the hull close it; parts larger (grid error) still give 0, not < 0.
    assert_eq!(cavity_open_fraction(20e-6, 100e-6, 100e-6), Some(0.0));
    assert_eq!(cavity_open_fraction(20e-6, 100e-6, 101e-6), Some(0.0));
    // Parts no larger than the mesh leave it all open.
    assert_eq!(cavity_open_fraction(20e-6, 100e-6, 20e-6), Some(1.0));
    // No cavity, one under a tenth of the mesh volume (the grid's error would dominate), or a
    // volume that is not a number: no figure.
    assert_eq!(cavity_open_fraction(100e-6, 100e-6, 100e-6), None);
    assert_eq!(cavity_open_fraction(100e-6, 105e-6, 101e-6), None);
    assert!(cavity_open_fraction(100e-6, 120e-6, 101e-6).is_some());
    assert_eq!(cavity_open_fraction(f64::NAN, 100e-6, 40e-6), None);
    // The importer gives none for a convex cube (the L prism's is in its own test).
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cube.stl");
    std::fs::write(&p, write_binary_stl(&cube_mm())).unwrap();
    let cfg = ImportConfig {
        scale: ScaleMode::Factor(1e-3),
        ..Default::default()
    };
    let (_, r) = import_mesh(&p, "cube", &cfg).unwrap();
    assert_eq!(r.cavity_open_fraction, None);
}
