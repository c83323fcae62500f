//! Built-in primitive objects (cube, cylinder, sphere, box): the fallback object set and the
//! objects of the physical sanity tests. Same [`ObjectModel`] interface as the object library.

use fastgrasp_core::{Difficulty, OBJECT_GEOM_ATTRS, ObjectModel, Split};

/// Display colour of the primitives.
const RGBA: &str = r#"rgba="0.9 0.45 0.1 1""#;

/// A box of full size `size` (m) and mass (kg).
pub fn box_object(id: &str, size: [f64; 3], mass_kg: f64) -> ObjectModel {
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    let (vertices, faces) = box_mesh(h);
    ObjectModel {
        id: id.into(),
        category: "box".into(),
        difficulty: Difficulty::Easy,
        split: Split::Test,
        mass_kg,
        dims_m: size,
        asset_xml: String::new(),
        geoms_xml: format!(
            r#"<geom name="obj_0" type="box" size="{} {} {}" mass="{mass_kg}" {RGBA} {OBJECT_GEOM_ATTRS}/>"#,
            h[0], h[1], h[2]
        ),
        rest_z: h[2],
        vertices,
        faces,
    }
}

/// An upright cylinder of diameter `d`, height `h` (m) and mass (kg).
pub fn cylinder_object(id: &str, d: f64, h: f64, mass_kg: f64) -> ObjectModel {
    let (vertices, faces) = cylinder_mesh(d / 2.0, h / 2.0, 32);
    ObjectModel {
        id: id.into(),
        category: "cylinder".into(),
        difficulty: Difficulty::Easy,
        split: Split::Test,
        mass_kg,
        dims_m: [d, d, h],
        asset_xml: String::new(),
        geoms_xml: format!(
            r#"<geom name="obj_0" type="cylinder" size="{} {}" mass="{mass_kg}" {RGBA} {OBJECT_GEOM_ATTRS}/>"#,
            d / 2.0,
            h / 2.0
        ),
        rest_z: h / 2.0,
        vertices,
        faces,
    }
}

/// A 5 cm, 100 g box for scenes whose object does not matter: the robot's kinematic model of
/// a deployed loop, the reach check (which moves its object out of the way). One definition, so
/// every such scene compiles the same robot and table.
pub fn probe_object() -> ObjectModel {
    box_object("probe_box", [0.05, 0.05, 0.05], 0.1)
}

/// The default primitive set used until (or instead of) the object library.
pub fn default_primitives() -> Vec<ObjectModel> {
    vec![
        box_object("prim_cube5", [0.05, 0.05, 0.05], 0.10),
        cylinder_object("prim_cyl6", 0.06, 0.12, 0.20),
        box_object("prim_box_6x6x15", [0.06, 0.06, 0.15], 0.25),
        cylinder_object("prim_can7", 0.07, 0.12, 0.30),
    ]
}

fn box_mesh(h: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut v = Vec::with_capacity(8);
    for i in 0..8u32 {
        let s = |b: u32| if i & b != 0 { 1.0 } else { -1.0 };
        v.push([s(1) * h[0], s(2) * h[1], s(4) * h[2]]);
    }
    let f = vec![
        [0, 2, 3],
        [0, 3, 1],
        [4, 5, 7],
        [4, 7, 6],
        [0, 1, 5],
        [0, 5, 4],
        [2, 6, 7],
        [2, 7, 3],
        [0, 4, 6],
        [0, 6, 2],
        [1, 3, 7],
        [1, 7, 5],
    ];
    (v, f)
}

fn cylinder_mesh(r: f64, hz: f64, n: u32) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        v.push([r * a.cos(), r * a.sin(), -hz]);
        v.push([r * a.cos(), r * a.sin(), hz]);
    }
    let (bc, tc) = (2 * n, 2 * n + 1);
    v.push([0.0, 0.0, -hz]);
    v.push([0.0, 0.0, hz]);
    let mut f = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        let (b0, t0, b1, t1) = (2 * i, 2 * i + 1, 2 * j, 2 * j + 1);
        f.push([b0, b1, t1]);
        f.push([b0, t1, t0]);
        f.push([bc, b1, b0]);
        f.push([tc, t0, t1]);
    }
    (v, f)
}
