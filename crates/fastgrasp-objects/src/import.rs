//! Import of user meshes (OBJ, ASCII/binary STL) as objects: shape-preserving repair,
//! watertightness check, scale normalisation, recentring, convex decomposition, mass from
//! density or a given mass, difficulty by geometric complexity; and loading a folder of such
//! files as an object set, every file's outcome reported.

use std::path::{Path, PathBuf};

use fastgrasp_core::{Difficulty, ObjectModel, Split};

use crate::decompose::{DecompositionConfig, convex_within, decompose, union_volume};
use crate::error::ObjectError;
use crate::geometry::scale;
use crate::hull::convex_hull;
use crate::import_manifest::ImportManifest;
use crate::mesh::{Mesh, Watertightness};
use crate::mjcf::{OBJECT_GEOM_ATTRS, PIECE_RGBA, mesh_asset, num};
use crate::obj::parse_obj;
use crate::part_cache;
use crate::repair::{RepairReport, repair_mesh};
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
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
    /// Difficulty label; `None`: by [`difficulty_by_complexity`].
    pub difficulty: Option<Difficulty>,
    /// Split label of imported objects (user objects are usually evaluated).
    pub split: Split,
    /// Object mass (kg); when set it replaces `density_kg_m3 × volume`.
    pub mass_kg: Option<f64>,
    /// Folder of cached convex decompositions (`part_cache`); `None`: always decompose.
    #[serde(default)]
    pub cache_dir: Option<PathBuf>,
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
            mass_kg: None,
            cache_dir: None,
        }
    }
}

/// What import found out about a mesh and what it changed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ImportReport {
    pub path: PathBuf,
    /// What the shape-preserving repair changed (see [`repair_mesh`]).
    pub repairs: RepairReport,
    /// Edge check after the repair.
    pub watertightness: Watertightness,
    /// Mesh volume / convex hull volume (1 for a convex solid).
    pub solidity: f64,
    pub convex: bool,
    /// Convex parts used for collision.
    pub parts: usize,
    /// Factor applied to file coordinates.
    pub scale: f64,
    /// Volume after scaling (m³).
    pub volume_m3: f64,
    /// Volume of the union of the collision parts (m³), on 128 × 128 vertical lines.
    pub collision_volume_m3: f64,
    /// `collision_volume_m3 / volume_m3`: how much the physics fills in (a hollow cup whose
    /// parts close its cavity shows well above 1).
    pub collision_ratio: f64,
    /// Fraction of the space between the mesh and its convex hull (a cup's cavity, the gap
    /// inside a handle) that the collision parts leave open, from [`cavity_open_fraction`]:
    /// 1 when nothing of it collides, 0 when the object collides as its hull; `None` for a
    /// convex or nearly convex mesh (solidity above 0.91, too little space to measure).
    pub cavity_open_fraction: Option<f64>,
    pub difficulty: Difficulty,
    pub mass_kg: f64,
    /// Whether the convex parts came from the decomposition cache.
    pub cached: bool,
    /// Wall-clock time of this import (s).
    pub seconds: f64,
}

/// Largest coordinate magnitude a mesh file may hold, in its own unit (1e12 m in mm): beyond
/// it areas and volumes overflow and no real object is described.
pub const MAX_FILE_COORDINATE: f64 = 1e15;

/// Largest bounding-box extent (m) an imported object may have after scaling: anything larger
/// is a unit mistake (a millimetre file read as metres is 1000x too big).
pub const MAX_OBJECT_EXTENT_M: f64 = 10.0;

/// Smallest bounding-box extent (m) below which an object counts as hard: thin plates, rods
/// and small parts leave the LEAP Hand little to close on (the procedural library's `plate`,
/// `disc`, `rod` and `small` categories are hard for the same reason).
pub const HARD_MIN_EXTENT_M: f64 = 0.03;
/// Solidity (mesh volume / hull volume) below which an object counts as hard: cavities,
/// handles, arms and arcs (the library's `mug`, `l_shape`, `t_shape`, `banana`).
pub const HARD_SOLIDITY: f64 = 0.87;

/// Smallest space between a mesh and its hull, as a fraction of the mesh volume, for which
/// [`cavity_open_fraction`] gives a figure (dimensionless).
pub const MIN_CAVITY_FRACTION: f64 = 0.1;

/// Fraction of the space between a mesh and its convex hull that collision parts leave open
/// (dimensionless, clamped to 0..=1): `(hull − collision) / (hull − mesh)` from the mesh's,
/// its hull's and the parts' union volume (m³). `None` when that space is under
/// [`MIN_CAVITY_FRACTION`] of the mesh volume (solidity above 0.91: the union volume's grid
/// error, about 1 % of the mesh volume, would be over a tenth of the figure) or a volume is
/// not finite; the importer also gives `None` for a mesh it treats as convex.
pub fn cavity_open_fraction(mesh_m3: f64, hull_m3: f64, collision_m3: f64) -> Option<f64> {
    let cavity = hull_m3 - mesh_m3;
    (cavity.is_finite()
        && collision_m3.is_finite()
        && cavity >= MIN_CAVITY_FRACTION * mesh_m3.abs()
        && cavity > 0.0)
        .then(|| ((hull_m3 - collision_m3) / cavity).clamp(0.0, 1.0))
}

/// Difficulty by geometric complexity (paper §V-A splits the test objects into easy and hard
/// "based on geometric complexity" without a rule; ours, in docs/decisions.md): hard when the
/// solidity is below [`HARD_SOLIDITY`] or the smallest extent below [`HARD_MIN_EXTENT_M`],
/// easy otherwise. `dims_m`: bounding box (m).
pub fn difficulty_by_complexity(solidity: f64, dims_m: [f64; 3]) -> Difficulty {
    let min_extent = dims_m.iter().cloned().fold(f64::INFINITY, f64::min);
    if solidity < HARD_SOLIDITY || min_extent < HARD_MIN_EXTENT_M {
        Difficulty::Hard
    } else {
        Difficulty::Easy
    }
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
            Err(_) => Err(ObjectError::Parse(
                "not a text file; OBJ is text: export the mesh again as OBJ".into(),
            )),
        },
        _ => Err(ObjectError::Parse(
            "unsupported file type; use .obj or .stl (ASCII or binary)".into(),
        )),
    };
    parsed.map_err(|e| match e {
        ObjectError::Parse(msg) => ObjectError::import(path, msg),
        other => other,
    })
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
    if let Some((i, x)) = mesh.vertices.iter().enumerate().find_map(|(i, v)| {
        v.iter()
            .find(|x| x.abs() > MAX_FILE_COORDINATE)
            .map(|x| (i, *x))
    }) {
        return Err(fail(format!(
            "vertex {i} has the coordinate {x:e}, beyond {MAX_FILE_COORDINATE:e} in any unit; the \
             file is corrupt or was exported with a wrong unit: export it again"
        )));
    }
    let ext = mesh
        .aabb()
        .map(|b| crate::geometry::norm(b.size()))
        .unwrap_or(0.0);
    if ext <= 0.0 {
        return Err(fail("all vertices coincide; the mesh has no extent".into()));
    }
    let t0 = std::time::Instant::now();
    let repairs = repair_mesh(&mut mesh, 1e-7 * ext);
    if mesh.faces.len() < 4 {
        return Err(fail(format!(
            "only {} non-degenerate triangles; a solid needs at least 4",
            mesh.faces.len()
        )));
    }
    let water = mesh.watertightness();
    if !water.is_watertight() && !cfg.allow_open {
        return Err(fail(not_watertight_message(&water, &repairs)));
    }
    if water.is_watertight() && mesh.signed_volume() < 0.0 {
        mesh.flip(); // inside-out file the per-shell orientation could not settle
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
    let largest = mesh
        .aabb()
        .expect("non-empty")
        .size()
        .iter()
        .cloned()
        .fold(0.0, f64::max);
    if !(largest.is_finite() && largest <= MAX_OBJECT_EXTENT_M) {
        return Err(fail(format!(
            "the mesh is {largest:e} m across after scaling by {factor:e}; a graspable object is \
             at most {MAX_OBJECT_EXTENT_M} m: give the file's unit with --scale (0.001 for mm, \
             0.0254 for inches) or leave --scale out to fit it to 12 cm"
        )));
    }
    let c = mesh.aabb().expect("non-empty").center();
    mesh.translate(scale(c, -1.0));
    let hull = convex_hull(&mesh.vertices)
        .map_err(|issue| fail(format!("{issue}; the mesh is flat or degenerate")))?;
    let hull_volume = hull.signed_volume();
    let mut from_cache = false;
    // `measured`: the decomposition's own collision / mesh volume, so it is not measured twice.
    let (volume, convex, parts, measured) = if water.is_watertight() {
        mesh.validate()
            .map_err(|issue| fail(format!("{issue}; repair the mesh")))?;
        let volume = mesh.signed_volume();
        let convex = convex_within(volume, hull_volume, cfg.decomposition.convex_tolerance);
        let key = cfg
            .cache_dir
            .as_ref()
            .map(|_| part_cache::cache_key(&mesh, &cfg.decomposition));
        let cached = match (&cfg.cache_dir, &key) {
            (Some(dir), Some(k)) => part_cache::load(dir, k),
            _ => None,
        };
        from_cache = cached.is_some();
        let (parts, measured) = match cached {
            Some(p) => (p, None),
            None => {
                let d = decompose(&mesh, hull.clone(), &cfg.decomposition)
                    .map_err(|e| fail(e.to_string()))?;
                let measured = d.collision_ratio();
                let p = d.parts;
                if let (Some(dir), Some(k)) = (&cfg.cache_dir, &key)
                    && let Err(e) = part_cache::store(dir, k, &p)
                {
                    eprintln!(
                        "note: decomposition cache {}: {e} (the import goes on without it)",
                        dir.display()
                    );
                }
                (p, measured)
            }
        };
        (volume, convex, parts, measured)
    } else {
        (hull_volume, true, vec![hull.clone()], None)
    };
    let solidity = (volume / hull_volume).clamp(0.0, 1.0);
    if parts.is_empty() {
        return Err(fail(
            "convex decomposition produced no part; repair the mesh".into(),
        ));
    }
    let mass_kg = cfg.mass_kg.unwrap_or(cfg.density_kg_m3 * volume);
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return Err(fail(match cfg.mass_kg {
            Some(m) => format!("mass_kg {m} must be finite and > 0"),
            None => format!(
                "mass {mass_kg} kg from density {} kg/m^3 is not positive",
                cfg.density_kg_m3
            ),
        }));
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
    let difficulty = cfg
        .difficulty
        .unwrap_or_else(|| difficulty_by_complexity(solidity, dims));
    let collision_volume = measured.map_or_else(|| union_volume(&parts, 128), |r| r * volume);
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
        repairs,
        watertightness: water,
        solidity,
        convex,
        parts: parts.len(),
        scale: factor,
        volume_m3: volume,
        collision_volume_m3: collision_volume,
        collision_ratio: collision_volume / volume,
        cavity_open_fraction: (!convex)
            .then(|| cavity_open_fraction(volume, hull_volume, collision_volume))
            .flatten(),
        difficulty,
        mass_kg,
        cached: from_cache,
        seconds: t0.elapsed().as_secs_f64(),
    };
    Ok((object, report))
}

/// The error text for a mesh still open or non-manifold after [`repair_mesh`]: what is wrong,
/// in the terms of this case, and the fix that works for it.
fn not_watertight_message(w: &Watertightness, repairs: &RepairReport) -> String {
    let mut what = Vec::new();
    if w.boundary_edges > 0 {
        what.push(format!(
            "{} boundary edges (holes: edges with one triangle)",
            w.boundary_edges
        ));
    }
    if w.nonmanifold_edges > 0 {
        what.push(format!(
            "{} non-manifold edges (shared by more than two triangles: shells that touch or cross)",
            w.nonmanifold_edges
        ));
    }
    if w.misoriented_edges > 0 {
        what.push(format!(
            "{} edges whose triangles cannot be oriented consistently (a one-sided surface)",
            w.misoriented_edges
        ));
    }
    let done = repairs.describe();
    let done = if done.is_empty() {
        String::new()
    } else {
        format!(" after the automatic repair ({done})")
    };
    let fix = if w.boundary_edges > 0 {
        "close its holes in a mesh tool (e.g. MeshLab's 'Close Holes' or Blender's 3D-Print \
         toolbox)"
    } else {
        "separate or union the touching shells in a mesh tool (e.g. Blender's 3D-Print toolbox \
         'Make Manifold')"
    };
    format!(
        "mesh is not watertight: {}{done}; {fix}, or pass --allow-open (ImportConfig::allow_open) to collide with its convex \
         hull (that fills every cavity and concavity, so mass and contacts change)",
        what.join(", ")
    )
}

/// One file that did not import, with the reason (the error names the file and the fix).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ImportFailure {
    pub path: PathBuf,
    pub id: String,
    pub error: String,
}

/// Every file's outcome of a folder import.
#[derive(Debug, Clone)]
pub struct FolderImport {
    pub imported: Vec<(ObjectModel, ImportReport)>,
    pub failed: Vec<ImportFailure>,
}

/// The `.obj` / `.stl` files of `dir`, sorted by name, each with a unique id from its stem
/// (`_2`, `_3`, … on clashes).
pub fn mesh_files(dir: &Path) -> Result<Vec<(PathBuf, String)>, ObjectError> {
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
    Ok(files
        .into_iter()
        .map(|f| {
            let base = id_from_path(&f);
            let mut id = base.clone();
            let mut k = 2;
            while !seen.insert(id.clone()) {
                id = format!("{base}_{k}");
                k += 1;
            }
            (f, id)
        })
        .collect())
}

/// Import every mesh file of `dir` (see [`mesh_files`]) with `cfg`, a manifest's per-object
/// entries applied. `keep_going`: a broken file is recorded in `failed` and the rest still
/// import; otherwise the first one stops the import with its error. `progress(done, total,
/// file)` is called before each file. A manifest id that names no file is an error.
pub fn import_mesh_folder(
    dir: &Path,
    cfg: &ImportConfig,
    manifest: Option<&ImportManifest>,
    keep_going: bool,
    mut progress: impl FnMut(usize, usize, &Path),
) -> Result<FolderImport, ObjectError> {
    let files = mesh_files(dir)?;
    if let Some(m) = manifest {
        let ids: Vec<String> = files.iter().map(|(_, id)| id.clone()).collect();
        let unknown = m.unknown_ids(&ids);
        if !unknown.is_empty() {
            return Err(ObjectError::import(
                dir,
                format!(
                    "the manifest names objects with no mesh file here: {}; ids are file stems \
                     (e.g. 024_bowl for 024_bowl.stl)",
                    unknown.join(", ")
                ),
            ));
        }
    }
    let mut out = FolderImport {
        imported: Vec::new(),
        failed: Vec::new(),
    };
    let total = files.len();
    for (k, (f, id)) in files.into_iter().enumerate() {
        progress(k, total, &f);
        let c = manifest.map_or_else(|| cfg.clone(), |m| m.config_for(&id, cfg));
        match import_mesh(&f, &id, &c) {
            Ok(o) => out.imported.push(o),
            Err(e) if keep_going => out.failed.push(ImportFailure {
                path: f,
                id,
                error: e.to_string(),
            }),
            Err(e) => return Err(e),
        }
    }
    Ok(out)
}

/// Import every `.obj` / `.stl` file of `dir` (sorted by name) as an object set; ids come from
/// file stems (made unique with `_2`, `_3`, …). The first broken file stops the load with an
/// error naming it (see [`import_mesh_folder`] to go on past it).
pub fn load_mesh_folder(
    dir: &Path,
    cfg: &ImportConfig,
) -> Result<Vec<(ObjectModel, ImportReport)>, ObjectError> {
    Ok(import_mesh_folder(dir, cfg, None, false, |_, _, _| {})?.imported)
}
