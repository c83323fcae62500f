//! Object sets on disk: `DIR/manifest.json`, per object `DIR/<id>.json` (the full
//! [`ObjectModel`], read back by [`load_set`]) and `DIR/<id>.xml` (a standalone MJCF: the
//! object on a floor, open it in MuJoCo's viewer), plus `DIR/summary.md`.

use std::collections::BTreeMap;
use std::path::Path;

use fastgrasp_core::{Difficulty, ObjectModel, Split};
use serde::{Deserialize, Serialize};

use crate::error::ObjectError;
use crate::mjcf::nums;

/// One manifest line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestEntry {
    pub id: String,
    pub category: String,
    pub difficulty: Difficulty,
    pub split: Split,
    /// Bounding-box extent (x, y, z) resting (m).
    pub dims_m: [f64; 3],
    pub mass_kg: f64,
    /// Origin height above the lowest point (m).
    pub rest_z: f64,
    /// Collision geoms.
    pub geoms: usize,
    /// Surface triangles.
    pub triangles: usize,
    /// Standalone MJCF file, relative to the set folder.
    pub mjcf: String,
    /// Full object file (JSON), relative to the set folder.
    pub model: String,
}

/// `DIR/manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Free-form provenance (e.g. the library config), kept as written.
    #[serde(default)]
    pub source: serde_json::Value,
    pub objects: Vec<ManifestEntry>,
}

/// Counts of a set by split and difficulty.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SplitCounts {
    pub objects: usize,
    pub train: usize,
    pub test: usize,
    pub test_easy: usize,
    pub test_hard: usize,
}

/// Count `objects` by split.
pub fn split_counts(objects: &[ObjectModel]) -> SplitCounts {
    let n = |f: &dyn Fn(&ObjectModel) -> bool| objects.iter().filter(|o| f(o)).count();
    SplitCounts {
        objects: objects.len(),
        train: n(&|o| o.split == Split::Train),
        test: n(&|o| o.split == Split::Test),
        test_easy: n(&|o| o.split == Split::Test && o.difficulty == Difficulty::Easy),
        test_hard: n(&|o| o.split == Split::Test && o.difficulty == Difficulty::Hard),
    }
}

/// A standalone MJCF of one object resting on a floor plane.
pub fn standalone_mjcf(o: &ObjectModel) -> String {
    format!(
        "<mujoco model=\"{id}\">\n  <asset>\n{assets}  </asset>\n  <worldbody>\n    <light pos=\"0 0 2\" dir=\"0 0 -1\"/>\n    \
         <geom name=\"floor\" type=\"plane\" size=\"1 1 0.1\" contype=\"1\" conaffinity=\"0\"/>\n    \
         <body name=\"object\" pos=\"{pos}\">\n      <freejoint name=\"object_free\"/>\n      {geoms}\n    </body>\n  </worldbody>\n</mujoco>\n",
        id = o.id,
        assets = o.asset_xml,
        pos = nums(&[0.0, 0.0, o.rest_z]),
        geoms = o.geoms_xml.trim_end().replace('\n', "\n      ")
    )
}

fn write(path: &Path, text: &str) -> Result<(), ObjectError> {
    std::fs::write(path, text).map_err(|e| ObjectError::io(path, e))
}

/// Write `objects` into `dir` (created if missing); `source` goes into the manifest as is.
pub fn write_set(
    dir: &Path,
    objects: &[ObjectModel],
    source: serde_json::Value,
) -> Result<Manifest, ObjectError> {
    std::fs::create_dir_all(dir).map_err(|e| ObjectError::io(dir, e))?;
    let mut entries = Vec::with_capacity(objects.len());
    for o in objects {
        let (mjcf, model) = (format!("{}.xml", o.id), format!("{}.json", o.id));
        write(&dir.join(&mjcf), &standalone_mjcf(o))?;
        write(
            &dir.join(&model),
            &serde_json::to_string(o).expect("ObjectModel serialises"),
        )?;
        entries.push(ManifestEntry {
            id: o.id.clone(),
            category: o.category.clone(),
            difficulty: o.difficulty,
            split: o.split,
            dims_m: o.dims_m.map(|d| (d * 1e6).round() / 1e6),
            mass_kg: (o.mass_kg * 1e6).round() / 1e6,
            rest_z: (o.rest_z * 1e6).round() / 1e6,
            geoms: o.geoms_xml.matches("<geom").count(),
            triangles: o.faces.len(),
            mjcf,
            model,
        });
    }
    let manifest = Manifest {
        source,
        objects: entries,
    };
    write(
        &dir.join("manifest.json"),
        &serde_json::to_string_pretty(&manifest).expect("manifest serialises"),
    )?;
    write(&dir.join("summary.md"), &summary_markdown(objects))?;
    Ok(manifest)
}

/// Read a set written by [`write_set`] back into objects, in manifest order; checks every id
/// and surface mesh.
pub fn load_set(dir: &Path) -> Result<Vec<ObjectModel>, ObjectError> {
    let mpath = dir.join("manifest.json");
    let text = std::fs::read_to_string(&mpath).map_err(|e| ObjectError::io(&mpath, e))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| ObjectError::Set {
        path: mpath.clone(),
        msg: format!("not a valid manifest ({e}); regenerate it with `fastgrasp objects generate`"),
    })?;
    let mut out = Vec::with_capacity(manifest.objects.len());
    for e in &manifest.objects {
        let p = dir.join(&e.model);
        let t = std::fs::read_to_string(&p).map_err(|err| ObjectError::io(&p, err))?;
        let o: ObjectModel = serde_json::from_str(&t).map_err(|err| ObjectError::Set {
            path: p.clone(),
            msg: format!("not a valid object file ({err}); regenerate the set"),
        })?;
        if o.id != e.id {
            return Err(ObjectError::Set {
                path: p,
                msg: format!("holds object `{}` but the manifest says `{}`", o.id, e.id),
            });
        }
        crate::scene::check_object(&o)?;
        out.push(o);
    }
    Ok(out)
}

/// Markdown summary: split counts and a per-category table (count, test, size and mass ranges).
pub fn summary_markdown(objects: &[ObjectModel]) -> String {
    let c = split_counts(objects);
    let mut s = format!(
        "# Object set\n\n{} objects: {} train, {} test ({} easy, {} hard).\n\n\
         | category | difficulty | objects | test | largest extent (cm) | mass (g) | triangles |\n|---|---|---|---|---|---|---|\n",
        c.objects, c.train, c.test, c.test_easy, c.test_hard
    );
    let mut cats: BTreeMap<(u8, String), Vec<&ObjectModel>> = BTreeMap::new();
    for o in objects {
        cats.entry((o.difficulty as u8, o.category.clone()))
            .or_default()
            .push(o);
    }
    for ((_, cat), os) in &cats {
        let ext: Vec<f64> = os
            .iter()
            .map(|o| o.dims_m.iter().cloned().fold(0.0, f64::max) * 100.0)
            .collect();
        let mass: Vec<f64> = os.iter().map(|o| o.mass_kg * 1000.0).collect();
        let tris: Vec<f64> = os.iter().map(|o| o.faces.len() as f64).collect();
        let range = |v: &[f64], prec: usize| {
            let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            format!("{lo:.prec$}–{hi:.prec$}")
        };
        let d = match os[0].difficulty {
            Difficulty::Easy => "easy",
            Difficulty::Hard => "hard",
        };
        s.push_str(&format!(
            "| {cat} | {d} | {} | {} | {} | {} | {} |\n",
            os.len(),
            os.iter().filter(|o| o.split == Split::Test).count(),
            range(&ext, 1),
            range(&mass, 0),
            range(&tris, 0)
        ));
    }
    s
}
