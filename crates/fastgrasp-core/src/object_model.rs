//! The one interface through which the simulator receives an object (procedural or imported).
//!
//! Producers (the object library, mesh import, or the primitives fallback) fill an
//! [`ObjectModel`]; the scene builder in `fastgrasp-sim` splices `asset_xml` into `<asset>`
//! and `geoms_xml` into `<body name="object"><freejoint/>…</body>`.

use serde::{Deserialize, Serialize};

/// Contact attributes of every object geom, in one place: collision bits (docs/decisions.md:
/// object = contype 2, collides with everything), condim 6 (sliding, torsional and rolling
/// friction: a contact's condim is the larger of its two geoms', so every object contact —
/// fingers, palm, table — resists spinning and rolling; docs/decisions.md "object contacts"),
/// sliding friction 0.8, torsional 0.01 m, rolling 0.0002 m (MuJoCo takes each coefficient's
/// larger value of the pair, so the fingertips' 0.05 m applies against them), and soft
/// contacts matching the LEAP geoms.
pub const OBJECT_GEOM_ATTRS: &str = r#"contype="2" conaffinity="31" condim="6" friction="0.8 0.01 0.0002" solref="0.008 1" solimp="0.95 0.99 0.001""#;

/// Grasp difficulty label (paper §V-A: easy / hard test cases by geometric complexity).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Difficulty {
    Easy,
    Hard,
}

/// Dataset split; the split is by object, never by grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    Train,
    Test,
}

/// An object ready for MuJoCo plus its surface for point sampling.
///
/// Conventions: object frame origin at the centre of its axis-aligned bounding box in the
/// resting orientation (z up); all lengths in m, mass in kg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectModel {
    /// Stable id, unique in its set; also the prefix of every MJCF name it defines.
    pub id: String,
    /// Category (e.g. `"box"`, `"mug"`).
    pub category: String,
    pub difficulty: Difficulty,
    pub split: Split,
    /// Total mass (kg); the geoms carry it (MJCF `mass` or `density`).
    pub mass_kg: f64,
    /// Axis-aligned extent (x, y, z) in the resting orientation (m).
    pub dims_m: [f64; 3],
    /// MJCF children of `<asset>` (e.g. `<mesh .../>`); names start with `id`. May be empty.
    pub asset_xml: String,
    /// MJCF `<geom .../>` elements in the object frame. They must use
    /// `contype="2" conaffinity="31"` (see docs/decisions.md, collision bits) and names
    /// starting with `obj_`.
    pub geoms_xml: String,
    /// Height of the object-frame origin above its lowest point when resting (m):
    /// spawn the body at `table_top + rest_z`.
    pub rest_z: f64,
    /// Surface triangle mesh in the object frame, for point-cloud sampling.
    pub vertices: Vec<[f64; 3]>,
    pub faces: Vec<[u32; 3]>,
}
