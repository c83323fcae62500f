//! One object's shard of the `fastgrasp-grasps/1` dataset: an uncompressed `.npz` with every
//! proposal (K rows) and the object's surface cloud, written atomically (temporary file in the
//! same folder, fsync, rename) and read back with full shape checks (a truncated or corrupt
//! shard is an error, so a resumed run redoes it).

use std::fs::File;
use std::path::{Path, PathBuf};

use fastgrasp_grasp::HAND_DOF;
use ndarray::{Array1, Array2};
use ndarray_npy::{NpzReader, NpzWriter, ReadableElement, WritableElement};

use crate::energy::ENERGY_TERMS;
use crate::error::SynthError;

/// Number of energy columns.
pub const E: usize = ENERGY_TERMS.len();

/// The arrays of one shard (K proposals, N cloud points), in the documented units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ShardData {
    /// Surface cloud in the object frame (N × 3, m).
    pub cloud: Vec<[f64; 3]>,
    /// Object index per row.
    pub object_index: Vec<i64>,
    /// Palm-frame origin in the object frame (m).
    pub pos: Vec<[f64; 3]>,
    /// Fixed-axis XYZ Euler angles (rad).
    pub rot: Vec<[f64; 3]>,
    /// First two columns of R.
    pub rot6d: Vec<[f64; 6]>,
    /// Hand joints (rad), LEAP order.
    pub qpos: Vec<[f64; HAND_DOF]>,
    /// Final energy terms, columns = [`ENERGY_TERMS`].
    pub energy: Vec<[f64; E]>,
    /// Passed the six-direction validation.
    pub valid: Vec<u8>,
    /// Valid and kept by the diversity filter.
    pub kept: Vec<u8>,
    /// Failure code (0 = valid).
    pub fail_reason: Vec<i32>,
    /// Initial hand–object penetration (mm).
    pub penetration_mm: Vec<f64>,
    /// Largest end-of-test displacement (mm; NaN when no test ran).
    pub max_displacement_mm: Vec<f64>,
}

impl ShardData {
    /// Number of proposals (rows).
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// No proposals.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

fn a2<const C: usize>(rows: &[[f64; C]]) -> Array2<f64> {
    Array2::from_shape_vec(
        (rows.len(), C),
        rows.iter().flat_map(|r| r.iter().copied()).collect(),
    )
    .expect("C values per row")
}

/// The temporary path a shard is written to before the rename.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Write `d` to `path` atomically.
pub fn write_shard(path: &Path, d: &ShardData) -> Result<(), SynthError> {
    let tmp = tmp_path(path);
    let err = |e: &dyn std::fmt::Display| SynthError::io(&tmp, format!("cannot write shard: {e}"));
    {
        let file = File::create(&tmp).map_err(|e| err(&e))?;
        let mut w = NpzWriter::new(file);
        let e = |e: ndarray_npy::WriteNpzError| err(&e);
        w.add_array("cloud", &a2(&d.cloud)).map_err(e)?;
        w.add_array("object_index", &Array1::from(d.object_index.clone()))
            .map_err(e)?;
        w.add_array("pos", &a2(&d.pos)).map_err(e)?;
        w.add_array("rot", &a2(&d.rot)).map_err(e)?;
        w.add_array("rot6d", &a2(&d.rot6d)).map_err(e)?;
        w.add_array("qpos", &a2(&d.qpos)).map_err(e)?;
        w.add_array("energy", &a2(&d.energy)).map_err(e)?;
        w.add_array("valid", &Array1::from(d.valid.clone()))
            .map_err(e)?;
        w.add_array("kept", &Array1::from(d.kept.clone()))
            .map_err(e)?;
        w.add_array("fail_reason", &Array1::from(d.fail_reason.clone()))
            .map_err(e)?;
        w.add_array("penetration_mm", &Array1::from(d.penetration_mm.clone()))
            .map_err(e)?;
        w.add_array(
            "max_displacement_mm",
            &Array1::from(d.max_displacement_mm.clone()),
        )
        .map_err(e)?;
        let file = w.finish().map_err(e)?;
        file.sync_all().map_err(|e| err(&e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        SynthError::io(
            path,
            format!("cannot move the finished shard into place: {e}"),
        )
    })
}

fn key(names: &[String], name: &str) -> Option<String> {
    if names.iter().any(|n| n == name) {
        Some(name.to_string())
    } else {
        let n = format!("{name}.npy");
        names.iter().any(|x| x == &n).then_some(n)
    }
}

fn get1<T: ReadableElement + WritableElement + Clone>(
    npz: &mut NpzReader<File>,
    names: &[String],
    name: &str,
) -> Result<Vec<T>, String> {
    let k = key(names, name).ok_or_else(|| format!("array `{name}` is missing"))?;
    let a: Array1<T> = npz
        .by_name(&k)
        .map_err(|e| format!("array `{name}`: {e}"))?;
    Ok(a.to_vec())
}

fn get2<const C: usize>(
    npz: &mut NpzReader<File>,
    names: &[String],
    name: &str,
) -> Result<Vec<[f64; C]>, String> {
    let k = key(names, name).ok_or_else(|| format!("array `{name}` is missing"))?;
    let a: Array2<f64> = npz
        .by_name(&k)
        .map_err(|e| format!("array `{name}`: {e}"))?;
    if a.ncols() != C {
        return Err(format!(
            "array `{name}` has {} columns, expected {C}",
            a.ncols()
        ));
    }
    Ok(a.rows()
        .into_iter()
        .map(|r| std::array::from_fn(|i| r[i]))
        .collect())
}

/// Read and check a shard: every array present, every row count equal, codes consistent.
pub fn read_shard(path: &Path) -> Result<ShardData, SynthError> {
    let bad = |msg: String| SynthError::io(path, format!("not a complete grasp shard: {msg}"));
    let file = File::open(path).map_err(|e| bad(e.to_string()))?;
    fastgrasp_core::npy_guard::check_npz(path).map_err(|e| bad(e.detail()))?;
    let mut npz = NpzReader::new(file).map_err(|e| bad(e.to_string()))?;
    let names = npz.names().map_err(|e| bad(e.to_string()))?;
    let d = (|| -> Result<ShardData, String> {
        Ok(ShardData {
            cloud: get2::<3>(&mut npz, &names, "cloud")?,
            object_index: get1(&mut npz, &names, "object_index")?,
            pos: get2::<3>(&mut npz, &names, "pos")?,
            rot: get2::<3>(&mut npz, &names, "rot")?,
            rot6d: get2::<6>(&mut npz, &names, "rot6d")?,
            qpos: get2::<HAND_DOF>(&mut npz, &names, "qpos")?,
            energy: get2::<E>(&mut npz, &names, "energy")?,
            valid: get1(&mut npz, &names, "valid")?,
            kept: get1(&mut npz, &names, "kept")?,
            fail_reason: get1(&mut npz, &names, "fail_reason")?,
            penetration_mm: get1(&mut npz, &names, "penetration_mm")?,
            max_displacement_mm: get1(&mut npz, &names, "max_displacement_mm")?,
        })
    })()
    .map_err(bad)?;
    let k = d.pos.len();
    let lens = [
        d.object_index.len(),
        d.rot.len(),
        d.rot6d.len(),
        d.qpos.len(),
        d.energy.len(),
        d.valid.len(),
        d.kept.len(),
        d.fail_reason.len(),
        d.penetration_mm.len(),
        d.max_displacement_mm.len(),
    ];
    if lens.iter().any(|&l| l != k) || d.cloud.is_empty() {
        return Err(bad(format!(
            "row counts differ ({k} poses vs {lens:?}) or the cloud is empty"
        )));
    }
    for i in 0..k {
        let v = d.valid[i] == 1;
        if (d.fail_reason[i] == 0) != v || (d.kept[i] == 1 && !v) {
            return Err(bad(format!("row {i}: valid/kept/fail_reason disagree")));
        }
    }
    Ok(d)
}
