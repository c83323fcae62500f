//! Candidate grasp files (`.npz`, numpy-readable) — the CVAE sampler writes them, `select` reads.
//!
//! Layout (all `float64`, written with `np.savez`, i.e. uncompressed; K = number of candidates):
//! - `pos`  (K, 3): palm frame origin (m),
//! - `rot`  (K, 3): fixed-axis XYZ Euler angles (rad), `R = Rz·Ry·Rx`,
//! - `qpos` (K, 16): hand joints (rad), order if(mcp,rot,pip,dip), mf, rf, th(cmc,axl,mcp,ipl),
//! - `rot6d` (K, 6), optional: first two columns of `R`; when present it wins over `rot`
//!   (Gram–Schmidt), since it is what the network outputs.
//!
//! All rows in one frame (the object or world frame, the same as the point cloud's).

use std::fs::File;
use std::path::Path;

use nalgebra::Vector3;
use ndarray::{Array2, ArrayView2};
use ndarray_npy::{NpzReader, NpzWriter};

use crate::grasp::{Frame, Grasp, HAND_DOF};

/// Errors reading or writing candidate / point files.
#[derive(Debug, thiserror::Error)]
pub enum CandidateIoError {
    /// File could not be opened / created.
    #[error("cannot open {path}")]
    Io {
        /// The path.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// npz/npy format problem.
    #[error("{path}: {msg}")]
    Format {
        /// The path.
        path: String,
        /// What is wrong and how to fix it.
        msg: String,
    },
}

fn fmt_err(path: &Path, msg: impl Into<String>) -> CandidateIoError {
    CandidateIoError::Format {
        path: path.display().to_string(),
        msg: msg.into(),
    }
}

fn read_array(
    npz: &mut NpzReader<File>,
    path: &Path,
    name: &str,
    cols: usize,
) -> Result<Option<Array2<f64>>, CandidateIoError> {
    let names = npz.names().map_err(|e| {
        fmt_err(
            path,
            format!("not a readable .npz ({e}); write it with np.savez"),
        )
    })?;
    let key = if names.iter().any(|n| n == name) {
        name.to_string()
    } else if names.iter().any(|n| n == &format!("{name}.npy")) {
        format!("{name}.npy")
    } else {
        return Ok(None);
    };
    let a: Array2<f64> = npz.by_name(&key).map_err(|e| {
        fmt_err(
            path,
            format!(
                "array `{name}` must be float64 with shape (K, {cols}) ({e}); np.savez uncompressed"
            ),
        )
    })?;
    if a.ncols() != cols {
        return Err(fmt_err(
            path,
            format!(
                "array `{name}` has shape {:?}, expected (K, {cols})",
                a.shape()
            ),
        ));
    }
    if let Some(((r, c), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(fmt_err(
            path,
            format!("array `{name}`[{r}, {c}] is {v}; every entry must be finite"),
        ));
    }
    Ok(Some(a))
}

/// Read candidates from an `.npz` with the layout of this module.
pub fn read_candidates<F: Frame>(path: &Path) -> Result<Vec<Grasp<F>>, CandidateIoError> {
    let file = File::open(path).map_err(|source| CandidateIoError::Io {
        path: path.display().to_string(),
        source,
    })?;
    fastgrasp_core::npy_guard::check_npz(path).map_err(|e| fmt_err(path, e.detail()))?;
    let mut npz =
        NpzReader::new(file).map_err(|e| fmt_err(path, format!("not a readable .npz ({e})")))?;
    let need = |a: Option<Array2<f64>>, name: &str| {
        a.ok_or_else(|| fmt_err(path, format!("missing array `{name}`; the file needs pos (K,3), rot (K,3) or rot6d (K,6), qpos (K,16)")))
    };
    let pos = need(read_array(&mut npz, path, "pos", 3)?, "pos")?;
    let qpos = need(read_array(&mut npz, path, "qpos", HAND_DOF)?, "qpos")?;
    let rot6d = read_array(&mut npz, path, "rot6d", 6)?;
    let rot = read_array(&mut npz, path, "rot", 3)?;
    if rot.is_none() && rot6d.is_none() {
        return Err(fmt_err(
            path,
            "missing array `rot` (K,3) (or `rot6d` (K,6))",
        ));
    }
    let k = pos.nrows();
    for (name, rows) in [
        ("qpos", qpos.nrows()),
        ("rot", rot.as_ref().map_or(k, |a| a.nrows())),
        ("rot6d", rot6d.as_ref().map_or(k, |a| a.nrows())),
    ] {
        if rows != k {
            return Err(fmt_err(
                path,
                format!("array `{name}` has {rows} rows but `pos` has {k}; all arrays need K rows"),
            ));
        }
    }
    if k == 0 {
        return Err(fmt_err(path, "zero candidates (K = 0)"));
    }
    if let Some(r6) = &rot6d {
        for i in 0..k {
            if let Some(why) = rot6d_degeneracy(std::array::from_fn(|j| r6[[i, j]])) {
                return Err(fmt_err(
                    path,
                    format!(
                        "array `rot6d` row {i} is not a rotation ({why}); each row is the first two \
                         columns of R, two non-zero, non-parallel 3-vectors"
                    ),
                ));
            }
        }
    }
    let mut out = Vec::with_capacity(k);
    for i in 0..k {
        let p = Vector3::new(pos[[i, 0]], pos[[i, 1]], pos[[i, 2]]);
        let mut q = [0.0; HAND_DOF];
        for (j, v) in q.iter_mut().enumerate() {
            *v = qpos[[i, j]];
        }
        let g = match (&rot6d, &rot) {
            (Some(r6), _) => Grasp::from_rot6d(p, std::array::from_fn(|j| r6[[i, j]]), q),
            (None, Some(r)) => Grasp::new(p, [r[[i, 0]], r[[i, 1]], r[[i, 2]]], q),
            (None, None) => unreachable!("checked above"),
        };
        out.push(g);
    }
    Ok(out)
}

/// Why a 6-D rotation row cannot be turned into a rotation, or `None` when it can: a column
/// shorter than 1e-6 or the two columns within 1e-6 rad of parallel (Gram–Schmidt would
/// silently return the identity, `fastgrasp_core::matrix_from_rot6d`).
fn rot6d_degeneracy(r: [f64; 6]) -> Option<&'static str> {
    let a = Vector3::new(r[0], r[1], r[2]);
    let b = Vector3::new(r[3], r[4], r[5]);
    if a.norm() < 1e-6 || b.norm() < 1e-6 {
        return Some("a zero column");
    }
    if a.cross(&b).norm() < 1e-6 * a.norm() * b.norm() {
        return Some("parallel columns");
    }
    None
}

/// Write candidates as an `.npz` (uncompressed) with `pos`, `rot`, `qpos` and `rot6d`.
pub fn write_candidates<F: Frame>(
    path: &Path,
    grasps: &[Grasp<F>],
) -> Result<(), CandidateIoError> {
    let file = File::create(path).map_err(|source| CandidateIoError::Io {
        path: path.display().to_string(),
        source,
    })?;
    let k = grasps.len();
    let pos = Array2::from_shape_fn((k, 3), |(i, j)| grasps[i].pos[j]);
    let rot = Array2::from_shape_fn((k, 3), |(i, j)| grasps[i].rot[j]);
    let qpos = Array2::from_shape_fn((k, HAND_DOF), |(i, j)| grasps[i].qpos[j]);
    let r6: Vec<[f64; 6]> = grasps.iter().map(|g| g.rot6d()).collect();
    let rot6d = Array2::from_shape_fn((k, 6), |(i, j)| r6[i][j]);
    let mut w = NpzWriter::new(file);
    let e = |e: ndarray_npy::WriteNpzError| fmt_err(path, format!("write failed: {e}"));
    w.add_array("pos", &pos).map_err(e)?;
    w.add_array("rot", &rot).map_err(e)?;
    w.add_array("qpos", &qpos).map_err(e)?;
    w.add_array("rot6d", &rot6d).map_err(e)?;
    w.finish().map_err(e)?;
    Ok(())
}

/// Read an object point cloud `.npy` of shape (N, 3), float64 or float32 (m).
pub fn read_points(path: &Path) -> Result<Vec<[f64; 3]>, CandidateIoError> {
    let file = File::open(path).map_err(|source| CandidateIoError::Io {
        path: path.display().to_string(),
        source,
    })?;
    fastgrasp_core::npy_guard::check_npy(path).map_err(|e| fmt_err(path, e.detail()))?;
    let a: Array2<f64> = match ndarray_npy::ReadNpyExt::read_npy(&file) {
        Ok(a) => a,
        Err(_) => {
            let f = File::open(path).map_err(|source| CandidateIoError::Io {
                path: path.display().to_string(),
                source,
            })?;
            let a32: Array2<f32> = ndarray_npy::ReadNpyExt::read_npy(f).map_err(|e| {
                fmt_err(
                    path,
                    format!("expected an .npy of shape (N, 3), float64 or float32 ({e})"),
                )
            })?;
            a32.mapv(f64::from)
        }
    };
    points_from_view(path, a.view())
}

fn points_from_view(path: &Path, a: ArrayView2<f64>) -> Result<Vec<[f64; 3]>, CandidateIoError> {
    if a.ncols() != 3 {
        return Err(fmt_err(
            path,
            format!("point cloud has shape {:?}, expected (N, 3)", a.shape()),
        ));
    }
    if a.nrows() == 0 {
        return Err(fmt_err(
            path,
            "point cloud is empty (N = 0); pass at least one point",
        ));
    }
    if let Some(((r, c), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(fmt_err(
            path,
            format!("point [{r}, {c}] is {v}; every coordinate must be finite"),
        ));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// Write a point cloud `.npy` (N, 3) float64.
pub fn write_points(path: &Path, points: &[[f64; 3]]) -> Result<(), CandidateIoError> {
    let a = Array2::from_shape_fn((points.len(), 3), |(i, j)| points[i][j]);
    ndarray_npy::write_npy(path, &a).map_err(|e| fmt_err(path, format!("write failed: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::ObjectFrame;

    #[test]
    fn candidates_round_trip_and_rot6d_wins() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.npz");
        let g: Vec<Grasp<ObjectFrame>> = (0..3)
            .map(|i| {
                Grasp::new(
                    Vector3::new(i as f64, 0.1, 0.2),
                    [0.1 * i as f64, -0.2, 0.3],
                    [0.05 * i as f64; HAND_DOF],
                )
            })
            .collect();
        write_candidates(&path, &g).unwrap();
        let back: Vec<Grasp<ObjectFrame>> = read_candidates(&path).unwrap();
        assert_eq!(back.len(), 3);
        for (a, b) in g.iter().zip(&back) {
            assert!((a.pos - b.pos).norm() < 1e-15 && a.qpos == b.qpos);
            assert!((a.rotation_matrix() - b.rotation_matrix()).norm() < 1e-12);
        }
    }

    #[test]
    fn headers_claiming_more_than_the_file_holds_are_refused_before_reading() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.npz");
        let g: Vec<Grasp<ObjectFrame>> = (0..3)
            .map(|i| Grasp::new(Vector3::new(i as f64, 0.0, 0.0), [0.0; 3], [0.0; HAND_DOF]))
            .collect();
        write_candidates(&path, &g).unwrap();
        // The guard reads the zip that ndarray-npy writes.
        fastgrasp_core::npy_guard::check_npz(&path).unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        let at = bytes
            .windows(6)
            .position(|w| w == b"(3, 3)")
            .expect("pos header");
        bytes[at + 1] = b'9';
        std::fs::write(&path, &bytes).unwrap();
        let e = read_candidates::<ObjectFrame>(&path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("claims shape [9, 3]") && e.contains("c.npz"),
            "{e}"
        );
        // The same for a point cloud .npy.
        let p = dir.path().join("p.npy");
        write_points(&p, &[[0.0; 3]; 2]).unwrap();
        read_points(&p).unwrap();
        let mut bytes = std::fs::read(&p).unwrap();
        let at = bytes.windows(6).position(|w| w == b"(2, 3)").unwrap();
        bytes[at + 1] = b'8';
        std::fs::write(&p, &bytes).unwrap();
        let e = read_points(&p).unwrap_err().to_string();
        assert!(e.contains("claims shape [8, 3]"), "{e}");
    }

    #[test]
    fn bad_files_give_errors_naming_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let missing = read_candidates::<ObjectFrame>(&dir.path().join("nope.npz")).unwrap_err();
        assert!(missing.to_string().contains("nope.npz"));
        // Wrong qpos width.
        let path = dir.path().join("bad.npz");
        let mut w = NpzWriter::new(File::create(&path).unwrap());
        w.add_array("pos", &Array2::<f64>::zeros((2, 3))).unwrap();
        w.add_array("rot", &Array2::<f64>::zeros((2, 3))).unwrap();
        w.add_array("qpos", &Array2::<f64>::zeros((2, 15))).unwrap();
        w.finish().unwrap();
        let e = read_candidates::<ObjectFrame>(&path)
            .unwrap_err()
            .to_string();
        assert!(e.contains("qpos") && e.contains("16"), "{e}");
        // A 6-D rotation that is no rotation (all zero, or two parallel columns): Gram–Schmidt
        // would make it the identity and the candidate would be scored as a wrong grasp.
        for (row, why) in [
            ([0.0; 6], "a zero column"),
            ([1.0, 0.0, 0.0, 2.0, 0.0, 0.0], "parallel columns"),
        ] {
            let mut w = NpzWriter::new(File::create(&path).unwrap());
            w.add_array("pos", &Array2::<f64>::zeros((2, 3))).unwrap();
            let mut r6 = Array2::<f64>::zeros((2, 6));
            r6[[0, 0]] = 1.0;
            r6[[0, 4]] = 1.0;
            for (j, v) in row.iter().enumerate() {
                r6[[1, j]] = *v;
            }
            w.add_array("rot6d", &r6).unwrap();
            w.add_array("qpos", &Array2::<f64>::zeros((2, HAND_DOF)))
                .unwrap();
            w.finish().unwrap();
            let e = read_candidates::<ObjectFrame>(&path)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("rot6d") && e.contains("row 1") && e.contains(why),
                "{e}"
            );
        }
        // Point cloud with NaN and wrong shape.
        let p = dir.path().join("p.npy");
        write_points(&p, &[[0.0, f64::NAN, 0.0]]).unwrap();
        assert!(read_points(&p).unwrap_err().to_string().contains("finite"));
        ndarray_npy::write_npy(&p, &Array2::<f64>::zeros((4, 2))).unwrap();
        assert!(read_points(&p).unwrap_err().to_string().contains("(N, 3)"));
    }
}
