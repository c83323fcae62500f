//! Property tests of the mesh readers and the repair (issue 25): arbitrary bytes never panic
//! the STL or OBJ parser; a written triangle soup reads back with the same triangles (STL to
//! f32 precision); repairing is idempotent and never panics; the collision-volume kernel gives a
//! rotated box's volume within 3 %. Then odd inputs get the right reason: an OBJ with a UTF-8
//! byte-order mark imports, 1e200 coordinates are named a corrupt file, and a 100 m box read
//! as metres a unit mistake whose fix is --scale.

use fastgrasp_objects::decompose::union_volume;
use fastgrasp_objects::obj::{parse_obj, write_obj};
use fastgrasp_objects::stl::{parse_stl, write_binary_stl};
use fastgrasp_objects::tessellate::box_mesh;
use fastgrasp_objects::{ImportConfig, Mesh, ScaleMode, import_mesh, repair_mesh};
use proptest::prelude::*;

fn soup() -> impl Strategy<Value = Mesh> {
    prop::collection::vec(
        prop::array::uniform3(prop::array::uniform3(-1.0f64..1.0)),
        1..40,
    )
    .prop_map(|tris| {
        let mut m = Mesh::default();
        for t in tris {
            let n = m.vertices.len() as u32;
            m.vertices.extend_from_slice(&t);
            m.faces.push([n, n + 1, n + 2]);
        }
        m
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn the_stl_parser_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        let _ = parse_stl(&bytes);
    }

    #[test]
    fn the_obj_parser_never_panics(text in "(v|f|vt|#| |[0-9]|-|\\.|/|e|\n){0,400}") {
        let _ = parse_obj(&text);
    }

    #[test]
    fn a_written_soup_reads_back(m in soup()) {
        let stl = parse_stl(&write_binary_stl(&m)).unwrap();
        prop_assert_eq!(stl.faces.len(), m.faces.len());
        for f in 0..m.faces.len() {
            for (a, b) in stl.tri(f).iter().zip(m.tri(f).iter()) {
                for k in 0..3 {
                    prop_assert!((a[k] - b[k]).abs() < 1e-6, "f32 corners");
                }
            }
        }
        let obj = parse_obj(&write_obj(&m)).unwrap();
        prop_assert_eq!(obj.faces.len(), m.faces.len());
    }

    #[test]
    fn repair_is_idempotent(m in soup()) {
        let mut m = m;
        let _ = repair_mesh(&mut m, 1e-9);
        let once = m.clone();
        let r = repair_mesh(&mut m, 1e-9);
        prop_assert!(!r.changed_shape_data(), "second repair changed {:?}", r);
        prop_assert_eq!(m, once);
    }

    #[test]
    fn union_volume_of_a_rotated_box_is_its_volume(
        half in prop::array::uniform3(0.01f64..0.1),
        yaw in 0.0f64..6.3,
        pitch in -1.5f64..1.5,
    ) {
        let mut b = box_mesh(half);
        let (cy, sy, cp, sp) = (yaw.cos(), yaw.sin(), pitch.cos(), pitch.sin());
        for v in &mut b.vertices {
            let [x, y, z] = *v;
            let (x1, z1) = (cp * x + sp * z, -sp * x + cp * z);
            *v = [cy * x1 - sy * y, sy * x1 + cy * y, z1];
        }
        let exact = 8.0 * half[0] * half[1] * half[2];
        let v = union_volume(std::slice::from_ref(&b), 128);
        prop_assert!((v - exact).abs() < 0.03 * exact, "{} vs {}", v, exact);
    }
}

#[test]
fn a_byte_order_mark_and_a_unit_mistake_get_the_right_reason() {
    let dir = tempfile::tempdir().unwrap();
    let cube = write_obj(&box_mesh([0.025; 3]));
    let bom = dir.path().join("bom.obj");
    std::fs::write(&bom, format!("\u{feff}{cube}")).unwrap();
    let metres = ImportConfig {
        scale: ScaleMode::Factor(1.0),
        ..Default::default()
    };
    let (o, _) = import_mesh(&bom, "bom", &metres).unwrap();
    assert!(
        (o.dims_m[0] - 0.05).abs() < 1e-9,
        "the first vertex was read"
    );
    // 1e200: overflow territory, named as a corrupt file (not "degenerate triangles").
    let p = dir.path().join("huge.obj");
    std::fs::write(&p, write_obj(&box_mesh([1e200; 3]))).unwrap();
    let e = import_mesh(&p, "huge", &ImportConfig::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("huge.obj") && e.contains("1e200") && e.contains("corrupt"),
        "{e}"
    );
    // A 100 m box read as metres: a unit mistake, and the fix names --scale.
    let p = dir.path().join("big.obj");
    std::fs::write(&p, write_obj(&box_mesh([50.0; 3]))).unwrap();
    let e = import_mesh(&p, "big", &metres).unwrap_err().to_string();
    assert!(e.contains("big.obj") && e.contains("--scale"), "{e}");
    // Fitted to 12 cm instead, the same file is a fine object.
    let (o, _) = import_mesh(&p, "big", &ImportConfig::default()).unwrap();
    assert!((o.dims_m[0] - 0.12).abs() < 1e-9);
}
