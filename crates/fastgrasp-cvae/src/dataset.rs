//! Reader for the synthesized grasp dataset (`fastgrasp-grasps/1`, fastgrasp-synth): the
//! manifest and one `.npz` shard per object; only grasps with `kept == 1` are used.
//!
//! ```text
//! DIR/manifest.json  {"format":"fastgrasp-grasps/1", "objects":[{"index","id","difficulty","split","shard",...}], ...}
//! DIR/shards/<index:04>_<id>.npz  cloud (P,3) f64 object frame (m); pos (K,3) f64 palm origin (m);
//!     rot6d (K,6) f64; qpos (K,16) f64 (rad); kept (K,) u8; valid (K,) u8; penetration_mm (K,) f64; ...
//! ```
//!
//! The writer ([`write_shard`], [`write_manifest`]) produces the same layout; tests use it for
//! fixtures.

use crate::error::{CvaeError, Result};
use fastgrasp_grasp::HAND_DOF;
use ndarray::{Array1, Array2};
use ndarray_npy::{NpzReader, NpzWriter};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::path::{Path, PathBuf};

/// Manifest format string this reader accepts.
pub const FORMAT: &str = "fastgrasp-grasps/1";

/// One manifest row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestObject {
    pub index: usize,
    pub id: String,
    /// `easy` or `hard`.
    pub difficulty: String,
    /// The object library split (`train` / `test`).
    pub split: String,
    /// Shard path relative to the dataset directory.
    pub shard: String,
    #[serde(default)]
    pub dims_m: Option<[f64; 3]>,
    #[serde(default)]
    pub kept: Option<usize>,
}

#[derive(Debug, Clone, Deserialize)]
struct Manifest {
    format: String,
    objects: Vec<ManifestObject>,
}

/// One object's cloud and its kept grasps (object frame).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectGrasps {
    pub index: usize,
    pub id: String,
    pub difficulty: String,
    /// Full surface cloud (P, 3), m.
    pub cloud: Vec<[f64; 3]>,
    /// Palm origins (m). # Shapes: [K][3].
    pub pos: Vec<[f64; 3]>,
    /// 6-D rotations. # Shapes: [K][6].
    pub rot6d: Vec<[f64; 6]>,
    /// Joints (rad). # Shapes: [K][16].
    pub qpos: Vec<[f64; HAND_DOF]>,
}

impl ObjectGrasps {
    /// Number of grasps.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// No grasps.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

/// A loaded dataset.
#[derive(Debug, Clone)]
pub struct GraspDataset {
    pub dir: PathBuf,
    /// Objects with at least one kept grasp, in manifest order.
    pub objects: Vec<ObjectGrasps>,
    /// Manifest objects skipped because they had no kept grasp (or no shard yet).
    pub skipped: Vec<String>,
    /// Objects whose shard exists but holds no kept grasp: their cloud only (not trained on;
    /// `cvae eval` still evaluates the generator on them).
    pub without_grasps: Vec<ObjectGrasps>,
}

fn read2(npz: &mut NpzReader<File>, path: &Path, name: &str, cols: usize) -> Result<Array2<f64>> {
    let a: Array2<f64> = npz.by_name(name).map_err(|e| {
        CvaeError::dataset(
            path,
            format!("array `{name}` missing or not float64 2-D ({e}); regenerate the shard with `fastgrasp synth`"),
        )
    })?;
    if a.ncols() != cols {
        return Err(CvaeError::dataset(
            path,
            format!(
                "array `{name}` has shape {:?}, expected (K, {cols})",
                a.shape()
            ),
        ));
    }
    Ok(a)
}

/// Read one shard: the cloud and the grasps with `kept == 1`.
pub fn read_shard(path: &Path, m: &ManifestObject) -> Result<ObjectGrasps> {
    let file = File::open(path).map_err(|e| CvaeError::io(path, e))?;
    fastgrasp_core::npy_guard::check_npz(path).map_err(|e| CvaeError::dataset(path, e.detail()))?;
    let mut npz = NpzReader::new(file)
        .map_err(|e| CvaeError::dataset(path, format!("not a readable .npz ({e})")))?;
    let cloud = read2(&mut npz, path, "cloud", 3)?;
    let pos = read2(&mut npz, path, "pos", 3)?;
    let rot6d = read2(&mut npz, path, "rot6d", 6)?;
    let qpos = read2(&mut npz, path, "qpos", HAND_DOF)?;
    let kept: Array1<u8> = npz.by_name("kept").map_err(|e| {
        CvaeError::dataset(path, format!("array `kept` missing or not uint8 ({e})"))
    })?;
    let k = pos.nrows();
    if rot6d.nrows() != k || qpos.nrows() != k || kept.len() != k {
        return Err(CvaeError::dataset(
            path,
            format!(
                "row counts differ: pos {k}, rot6d {}, qpos {}, kept {}",
                rot6d.nrows(),
                qpos.nrows(),
                kept.len()
            ),
        ));
    }
    if cloud.nrows() == 0 {
        return Err(CvaeError::dataset(path, "cloud is empty"));
    }
    let all_finite = cloud
        .iter()
        .chain(pos.iter())
        .chain(rot6d.iter())
        .chain(qpos.iter());
    if all_finite.clone().any(|v| !v.is_finite()) {
        return Err(CvaeError::dataset(
            path,
            "non-finite value in cloud/pos/rot6d/qpos",
        ));
    }
    let mut out = ObjectGrasps {
        index: m.index,
        id: m.id.clone(),
        difficulty: m.difficulty.clone(),
        cloud: cloud
            .rows()
            .into_iter()
            .map(|r| [r[0], r[1], r[2]])
            .collect(),
        pos: Vec::new(),
        rot6d: Vec::new(),
        qpos: Vec::new(),
    };
    for i in (0..k).filter(|&i| kept[i] == 1) {
        out.pos.push(std::array::from_fn(|j| pos[[i, j]]));
        out.rot6d.push(std::array::from_fn(|j| rot6d[[i, j]]));
        out.qpos.push(std::array::from_fn(|j| qpos[[i, j]]));
    }
    Ok(out)
}

impl GraspDataset {
    /// Load `dir` (manifest + shards). Objects whose shard is missing or has no kept grasp are
    /// listed in `skipped`; a dataset without any usable object is an error.
    pub fn load(dir: &Path) -> Result<GraspDataset> {
        let mpath = dir.join("manifest.json");
        let text = std::fs::read_to_string(&mpath).map_err(|e| {
            CvaeError::dataset(
                &mpath,
                format!("cannot read the manifest ({e}); pass a directory written by `fastgrasp synth --out DIR`"),
            )
        })?;
        let man: Manifest = serde_json::from_str(&text)
            .map_err(|e| CvaeError::dataset(&mpath, format!("not a grasp manifest: {e}")))?;
        if man.format != FORMAT {
            return Err(CvaeError::dataset(
                &mpath,
                format!("format `{}`, this build reads `{FORMAT}`", man.format),
            ));
        }
        let mut objects = Vec::new();
        let mut skipped = Vec::new();
        let mut without_grasps = Vec::new();
        for m in &man.objects {
            let p = dir.join(&m.shard);
            if !p.exists() {
                skipped.push(m.id.clone());
                continue;
            }
            let o = read_shard(&p, m)?;
            if o.is_empty() {
                skipped.push(m.id.clone());
                without_grasps.push(o);
            } else {
                objects.push(o);
            }
        }
        if objects.is_empty() {
            return Err(CvaeError::dataset(
                dir,
                "no object has a kept grasp; run `fastgrasp synth` to completion first",
            ));
        }
        Ok(GraspDataset {
            dir: dir.to_path_buf(),
            objects,
            skipped,
            without_grasps,
        })
    }

    /// Total kept grasps.
    pub fn num_grasps(&self) -> usize {
        self.objects.iter().map(|o| o.len()).sum()
    }

    /// Index of the object with `id`.
    pub fn position(&self, id: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.id == id)
    }

    /// The object `id` with grasps, else its cloud from [`Self::without_grasps`].
    pub fn find(&self, id: &str) -> Option<&ObjectGrasps> {
        self.objects
            .iter()
            .chain(&self.without_grasps)
            .find(|o| o.id == id)
    }

    /// Ids of every object with a shard (with grasps first, then those without), manifest
    /// order within each.
    pub fn all_ids(&self) -> Vec<String> {
        self.objects
            .iter()
            .chain(&self.without_grasps)
            .map(|o| o.id.clone())
            .collect()
    }
}

/// Write one shard in the dataset layout (every grasp kept and valid; energy zero-width).
pub fn write_shard(path: &Path, o: &ObjectGrasps) -> Result<()> {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).map_err(|e| CvaeError::io(p, e))?;
    }
    let file = File::create(path).map_err(|e| CvaeError::io(path, e))?;
    let k = o.len();
    let cloud = Array2::from_shape_fn((o.cloud.len(), 3), |(i, j)| o.cloud[i][j]);
    let pos = Array2::from_shape_fn((k, 3), |(i, j)| o.pos[i][j]);
    let rot6d = Array2::from_shape_fn((k, 6), |(i, j)| o.rot6d[i][j]);
    let rot = Array2::from_shape_fn((k, 3), |(i, j)| {
        let m = fastgrasp_core::rotation::matrix_from_rot6d(o.rot6d[i]);
        fastgrasp_core::rotation::euler_from_matrix(&m)[j]
    });
    let qpos = Array2::from_shape_fn((k, HAND_DOF), |(i, j)| o.qpos[i][j]);
    let ones = Array1::from_elem(k, 1u8);
    let mut w = NpzWriter::new(file);
    let e = |e: ndarray_npy::WriteNpzError| CvaeError::dataset(path, format!("write failed: {e}"));
    w.add_array("cloud", &cloud).map_err(e)?;
    w.add_array("object_index", &Array1::from_elem(k, o.index as i64))
        .map_err(e)?;
    w.add_array("pos", &pos).map_err(e)?;
    w.add_array("rot", &rot).map_err(e)?;
    w.add_array("rot6d", &rot6d).map_err(e)?;
    w.add_array("qpos", &qpos).map_err(e)?;
    w.add_array("energy", &Array2::<f64>::zeros((k, 0)))
        .map_err(e)?;
    w.add_array("valid", &ones).map_err(e)?;
    w.add_array("kept", &ones).map_err(e)?;
    w.add_array("fail_reason", &Array1::<i32>::zeros(k))
        .map_err(e)?;
    w.add_array("penetration_mm", &Array1::<f64>::zeros(k))
        .map_err(e)?;
    w.add_array("max_displacement_mm", &Array1::<f64>::zeros(k))
        .map_err(e)?;
    w.finish().map_err(e)?;
    Ok(())
}

/// Shard path of an object (relative to the dataset directory).
pub fn shard_name(index: usize, id: &str) -> String {
    format!("shards/{index:04}_{id}.npz")
}

/// Write `DIR/manifest.json` and every shard for `objects`.
pub fn write_dataset(dir: &Path, objects: &[ObjectGrasps]) -> Result<()> {
    let mut rows = Vec::new();
    for o in objects {
        let shard = shard_name(o.index, &o.id);
        write_shard(&dir.join(&shard), o)?;
        rows.push(serde_json::json!({
            "index": o.index, "id": o.id, "difficulty": o.difficulty, "split": "train",
            "dims_m": [0.0, 0.0, 0.0], "shard": shard,
            "proposals": o.len(), "valid": o.len(), "kept": o.len(),
        }));
    }
    let man = serde_json::json!({
        "format": FORMAT, "config": {}, "energy_terms": [], "fail_reasons": {}, "objects": rows,
    });
    let p = dir.join("manifest.json");
    std::fs::write(&p, serde_json::to_vec_pretty(&man).expect("json"))
        .map_err(|e| CvaeError::io(&p, e))
}
