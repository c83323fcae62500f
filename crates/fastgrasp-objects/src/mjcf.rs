//! MJCF text for object geoms and mesh assets: the shared contact attributes, number
//! formatting and element writers.

use crate::mesh::Mesh;

/// Attributes every object geom carries (docs/decisions.md "Collision bits" and
/// "Objects and perception", "object contacts"): collision bits of the object class,
/// `condim="6"` (sliding, torsional and rolling friction, so an object held in a few
/// fingertip contacts does not pivot or roll out of them), sliding friction 0.8 (moderate:
/// cardboard/plastic on rubber fingertips), and the soft contact parameters of the built-in
/// primitive objects in `fastgrasp-sim`.
pub use fastgrasp_core::OBJECT_GEOM_ATTRS;

/// Display colours cycled over an object's pieces (`rgba`); alpha must stay 1: MuJoCo's ray
/// casts skip transparent (alpha 0) geoms.
pub const PIECE_RGBA: [&str; 3] = ["0.85 0.45 0.15 1", "0.75 0.38 0.12 1", "0.9 0.55 0.25 1"];

/// A number for MJCF (m, kg): 7 significant decimals after the point, trailing zeros cut.
pub fn num(x: f64) -> String {
    let s = format!("{x:.7}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.into()
    }
}

/// Space-separated numbers.
pub fn nums(xs: &[f64]) -> String {
    xs.iter().map(|x| num(*x)).collect::<Vec<_>>().join(" ")
}

/// `<mesh name=… vertex=… face=…/>` holding `mesh` inline (object-frame vertices, m).
pub fn mesh_asset(name: &str, mesh: &Mesh) -> String {
    let v: Vec<String> = mesh.vertices.iter().map(|p| nums(p)).collect();
    let f: Vec<String> = mesh
        .faces
        .iter()
        .map(|t| format!("{} {} {}", t[0], t[1], t[2]))
        .collect();
    format!(
        r#"<mesh name="{name}" vertex="{}" face="{}"/>"#,
        v.join("  "),
        f.join("  ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exact_to_a_tenth_of_a_micrometre() {
        assert_eq!(num(0.05), "0.05");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.123456789), "0.1234568");
        assert_eq!(num(-1e-9), "0");
    }
}
