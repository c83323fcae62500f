//! A generated set written with `write_set` reads back identical with `load_set`; the
//! manifest carries the split and the standalone MJCF files compile in MuJoCo.

use fastgrasp_objects::library::{LibraryConfig, generate};
use fastgrasp_objects::scene::compile;
use fastgrasp_objects::{Manifest, load_set, write_set};

#[test]
fn written_set_loads_back_identical_and_its_mjcf_compiles() {
    let cfg = LibraryConfig {
        seed: 3,
        easy: 14,
        hard: 18,
        test_easy: 7,
        test_hard: 9,
        ..Default::default()
    };
    let objects = generate(&cfg, |_, _| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    write_set(dir.path(), &objects, serde_json::json!({"seed": 3})).unwrap();
    let back = load_set(dir.path()).unwrap();
    assert_eq!(back.len(), objects.len());
    // JSON floats round-trip to within an ulp or so (serde_json's fast parser).
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * a.abs().max(1.0);
    for (a, b) in back.iter().zip(&objects) {
        assert_eq!(
            (&a.id, &a.category, a.difficulty, a.split),
            (&b.id, &b.category, b.difficulty, b.split)
        );
        assert_eq!(
            (&a.asset_xml, &a.geoms_xml, &a.faces),
            (&b.asset_xml, &b.geoms_xml, &b.faces),
            "{}",
            a.id
        );
        assert!(
            close(a.mass_kg, b.mass_kg) && close(a.rest_z, b.rest_z),
            "{}",
            a.id
        );
        assert!(
            a.dims_m.iter().zip(&b.dims_m).all(|(x, y)| close(*x, *y)),
            "{}",
            a.id
        );
        assert_eq!(a.vertices.len(), b.vertices.len());
        assert!(
            a.vertices
                .iter()
                .flatten()
                .zip(b.vertices.iter().flatten())
                .all(|(x, y)| close(*x, *y)),
            "{} vertices",
            a.id
        );
    }
    let m: Manifest =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m.objects.len(), 32);
    assert_eq!(
        m.objects
            .iter()
            .filter(|e| e.split == fastgrasp_core::Split::Test)
            .count(),
        16
    );
    for e in m.objects.iter().step_by(5) {
        compile(
            &std::fs::read_to_string(dir.path().join(&e.mjcf)).unwrap(),
            &e.id,
        )
        .unwrap();
    }
    let md = std::fs::read_to_string(dir.path().join("summary.md")).unwrap();
    assert!(
        md.contains("32 objects: 16 train, 16 test (7 easy, 9 hard)"),
        "{md}"
    );
    // A corrupt object file is reported with its path.
    std::fs::write(dir.path().join(&m.objects[0].model), "{").unwrap();
    let e = load_set(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains(&m.objects[0].model) && e.contains("regenerate"),
        "{e}"
    );
}
