//! Import of user meshes (OBJ, ASCII/binary STL) as objects: weld, watertightness check,
//! scale normalisation, recentring, convex decomposition, mass from density; and loading a
//! folder of such files as an object set.

use std::path::{Path, PathBuf};

use fastgrasp_core::{Difficulty, ObjectModel, Split};

use crate::decompose::{DecompositionConfig, convex_parts, is_convex};
use crate::error::ObjectError;
use crate::geometry::scale;
use crate::hull::convex_hull;
use crate::mesh::{Mesh, Watertightness};
use crate::mjcf::{OBJECT_GEOM_ATTRS, PIECE_RGBA, mesh_asset, num};
use crate::obj::parse_obj;
use crate::stl::parse_stl;

/// How file units become metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ScaleMode {
    /// Scale so that the largest bounding-box extent is this many metres.
    FitLargestExtent(f64),
    /// Multiply file coordinates by this factor (e.g. 0.001 for millimetres).
    Factor(f64),
}

/// Mesh import parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImportConfig {
    /// Unit handling; default: fit the largest extent to 0.12 m (a hand-sized object).
    pub scale: ScaleMode,
    /// Material density (kg/m³); mass = density × enclosed volume.
    pub density_kg_m3: f64,
    /// Accept meshes with holes (use their convex hull for volume and collision); when false
    /// such a mesh is an error that says how to repair it.
    pub allow_open: bool,
    /// Convex decomposition of non-convex meshes.
    pub decomposition: DecompositionConfig,
    /// Difficulty label; `None`: easy for convex meshes, hard for non-convex ones.
    pub difficulty: Option<Difficulty>,
    /// Split label of imported objects (user objects are usually evaluated).
    pub split: Split,
}

impl Default for ImportConfig {
    fn default() -> Self {
        ImportConfig {
            scale: ScaleMode::FitLargestExtent(0.12),
            density_kg_m3: 500.0,
            allow_open: false,
            decomposition: DecompositionConfig::default(),
            difficulty: None,
            split: Split::Test,
        }
    }
}

/// What import found out about a mesh.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ImportReport {
    pub path: PathBuf,
    pub watertightness: Watertightness,
    pub convex: bool,
    /// Convex parts used for collision.
    pub parts: usize,
    /// Factor applied to file coordinates.
    pub scale: f64,
    /// Volume after scaling (m³).
    pub volume_m3: f64,
}

/// Read a mesh file (by extension: `.obj`, `.stl`) into a triangle mesh in file units.
pub fn read_mesh_file(path: &Path) -> Result<Mesh, ObjectError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let bytes = std::fs::read(path).map_err(|e| ObjectError::io(path, e))?;
    let parsed = match ext.as_deref() {
        Some("stl") => parse_stl(&bytes),
        Some("obj") => match std::str::from_utf8(&bytes) {
            Ok(t) => parse_obj(t),
            Err(_) => Err("not a text file; OBJ is text: export the mesh again as OBJ".into()),
        },
        _ => Err("unsupported file type; use .obj or .stl (ASCII or binary)".into()),
    };
    parsed.map_err(|msg| ObjectError::import(path, msg))
}

/// An object id from a file stem: ASCII letters, digits, `_` and `-` kept, others become `_`.
pub fn id_from_path(path: &Path) -> String {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("mesh");
    let id: String = stem
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if id.is_empty() { "mesh".into() } else { id }
}

/// Import one mesh file as an object with id `id`.
pub fn import_mesh(
    path: &Path,
    id: &str,
    cfg: &ImportConfig,
) -> Result<(ObjectModel, ImportReport), ObjectError> {
    let raw = read_mesh_file(path)?;
    import_mesh_data(raw, path, id, cfg)
}

/// Import an already-parsed mesh (`path` only names it in messages).
pub fn import_mesh_data(
    mut mesh: Mesh,
    path: &Path,
    id: &str,
    cfg: &ImportConfig,
) -> Result<(ObjectModel, ImportReport), ObjectError> {
    let fail = |msg: String| ObjectError::import(path, msg);
    if let Some(i) = mesh
        .vertices
        .iter()
        .position(|v| v.iter().any(|x| !x.is_finite()))
    {
        return Err(fail(format!(
            "vertex {i} has a NaN or infinite coordinate; repair the mesh"
        )));
    }
    let ext = mesh
        .aabb()
        .map(|b| crate::geometry::norm(b.size()))
        .unwrap_or(0.0);
    if ext <= 0.0 {
        return Err(fail("all vertices coincide; the mesh has no extent".into()));
    }
    mesh.weld(1e-7 * ext);
    mesh.drop_degenerate_faces();
    if mesh.faces.len() < 4 {
        return Err(fail(format!(
            "only {} non-degenerate triangles; a solid needs at least 4",
            mesh.faces.len()
        )));
    }
    let water = mesh.watertightness();
    if !water.is_watertight() && !cfg.allow_open {
        return Err(fail(format!(
            "mesh is not watertight ({} boundary, {} non-manifold, {} misoriented edges); close its holes \
             (e.g. a mesh repair tool) or set allow_open to use its convex hull",
            water.boundary_edges, water.nonmanifold_edges, water.misoriented_edges
        )));
    }
    if water.is_watertight() && mesh.signed_volume() < 0.0 {
        mesh.flip(); // inside-out file
    }
    // Scale to metres, then recentre on the bounding box.
    let size = mesh.aabb().expect("non-empty").size();
    let factor = match cfg.scale {
        ScaleMode::FitLargestExtent(target) => target / size.iter().cloned().fold(0.0, f64::max),
        ScaleMode::Factor(f) => f,
    };
    if !(factor.is_finite() && factor > 0.0) {
        return Err(ObjectError::Config {
            key: "scale".into(),
            msg: format!("scale factor {factor} must be finite and > 0"),
        });
    }
    mesh.scale(factor);
    let c = mesh.aabb().expect("non-empty").center();
    mesh.translate(scale(c, -1.0));
    let hull = convex_hull(&mesh.vertices)
        .map_err(|issue| fail(format!("{issue}; the mesh is flat or degenerate")))?;
    let (volume, convex, parts) = if water.is_watertight() {
        mesh.validate()
            .map_err(|issue| fail(format!("{issue}; repair the mesh")))?;
        let convex = is_convex(&mesh, cfg.decomposition.convex_tolerance);
        let parts = convex_parts(&mesh, &cfg.decomposition)
            .map_err(|e| fail(format!("convex decomposition: {e}")))?;
        (mesh.signed_volume(), convex, parts)
    } else {
        (hull.signed_volume(), true, vec![hull.clone()])
    };
    if parts.is_empty() {
        return Err(fail(
            "convex decomposition produced no part; repair the mesh".into(),
        ));
    }
    let mass_kg = cfg.density_kg_m3 * volume;
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return Err(fail(format!(
            "mass {mass_kg} kg from density {} kg/m^3 is not positive",
            cfg.density_kg_m3
        )));
    }
    let part_volumes: Vec<f64> = parts.iter().map(|p| p.signed_volume()).collect();
    let total: f64 = part_volumes.iter().sum();
    let mut asset_xml = String::new();
    let mut geoms_xml = String::new();
    for (k, p) in parts.iter().enumerate() {
        let mesh_name = format!("{id}_m{k}");
        asset_xml.push_str(&mesh_asset(&mesh_name, p));
        asset_xml.push('\n');
        geoms_xml.push_str(&format!(
            r#"<geom name="obj_{id}_{k}" type="mesh" mesh="{mesh_name}" mass="{}" rgba="{}" {OBJECT_GEOM_ATTRS}/>"#,
            num(mass_kg * part_volumes[k] / total),
            PIECE_RGBA[k % PIECE_RGBA.len()]
        ));
        geoms_xml.push('\n');
    }
    let dims = mesh.aabb().expect("non-empty").size();
    let difficulty = cfg.difficulty.unwrap_or(if convex {
        Difficulty::Easy
    } else {
        Difficulty::Hard
    });
    let object = ObjectModel {
        id: id.into(),
        category: "imported".into(),
        difficulty,
        split: cfg.split,
        mass_kg,
        dims_m: dims,
        asset_xml,
        geoms_xml,
        rest_z: dims[2] / 2.0,
        vertices: mesh.vertices,
        faces: mesh.faces,
    };
    let report = ImportReport {
        path: path.into(),
        watertightness: water,
        convex,
        parts: parts.len(),
        scale: factor,
        volume_m3: volume,
    };
    Ok((object, report))
}

/// Import every `.obj` / `.stl` file of `dir` (sorted by name) as an object set; ids come from
/// file stems (made unique with `_2`, `_3`, …). The first broken file stops the load with an
/// error naming it.
pub fn load_mesh_folder(
    dir: &Path,
    cfg: &ImportConfig,
) -> Result<Vec<(ObjectModel, ImportReport)>, ObjectError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ObjectError::io(dir, e))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_file()
                && p.extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| e.eq_ignore_ascii_case("obj") || e.eq_ignore_ascii_case("stl"))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(ObjectError::import(
            dir,
            "no .obj or .stl files in this folder; put the meshes there or pick the right folder",
        ));
    }
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for f in files {
        let base = id_from_path(&f);
        let mut id = base.clone();
        let mut k = 2;
        while !seen.insert(id.clone()) {
            id = format!("{base}_{k}");
            k += 1;
        }
        out.push(import_mesh(&f, &id, cfg)?);
    }
    Ok(out)
}
