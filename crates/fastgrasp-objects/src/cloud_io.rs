//! Point clouds to files a person opens: (N, 3) float32 `.npy` (numpy) and a PNG of three
//! orthographic views (`fastgrasp_core::plot::three_views`: plotters, embedded DejaVu Sans).

use std::path::Path;

use fastgrasp_core::plot::{ViewStyle, three_views};
use ndarray::Array2;
use plotters::prelude::*;

use crate::error::ObjectError;
use crate::geometry::V3;

/// Write `points` (m) as an (N, 3) little-endian float32 `.npy`.
pub fn write_npy(path: &Path, points: &[V3]) -> Result<(), ObjectError> {
    let flat: Vec<f32> = points
        .iter()
        .flat_map(|p| p.iter().map(|x| *x as f32))
        .collect();
    let a = Array2::from_shape_vec((points.len(), 3), flat).expect("3 values per point");
    ndarray_npy::write_npy(path, &a)
        .map_err(|e| ObjectError::Other(format!("cannot write {}: {e}", path.display())))
}

/// Read an (N, 3) float32 `.npy` back (m).
pub fn read_npy(path: &Path) -> Result<Vec<V3>, ObjectError> {
    fastgrasp_core::npy_guard::check_npy(path)
        .map_err(|e| ObjectError::import(path, e.detail()))?;
    let a: Array2<f32> = ndarray_npy::read_npy(path)
        .map_err(|e| ObjectError::import(path, format!("{e}; expected an (N, 3) float32 .npy")))?;
    if a.ncols() != 3 {
        return Err(ObjectError::import(
            path,
            format!("shape ({}, {}), expected (N, 3)", a.nrows(), a.ncols()),
        ));
    }
    Ok(a.rows()
        .into_iter()
        .map(|r| [r[0] as f64, r[1] as f64, r[2] as f64])
        .collect())
}

/// Draw `points` (m) as top (x–y), front (x–z) and side (y–z) views, 1200 × 420 px, with
/// `title` above; equal axis scales in every view.
pub fn write_png(path: &Path, points: &[V3], title: &str) -> Result<(), ObjectError> {
    let style = ViewStyle {
        title: 20,
        caption: 16,
        x_label_area: 30,
        y_label_area: 50,
    };
    three_views(path, title, &style, points, |chart, a, b| {
        chart.draw_series(
            points
                .iter()
                .map(|p| Circle::new((p[a], p[b]), 2, RGBColor(200, 90, 20).filled())),
        )?;
        Ok(())
    })
    .map_err(|e| ObjectError::Other(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_round_trip_keeps_float32_values() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pc.npy");
        let pts = vec![[0.01, 0.02, 0.03], [-0.5, 0.25, 1.0]];
        write_npy(&p, &pts).unwrap();
        let back = read_npy(&p).unwrap();
        assert_eq!(back.len(), 2);
        assert!(
            (back[0][2] - 0.03).abs() < 1e-8,
            "float32 keeps 3 cm to 10 nm"
        );
    }

    #[test]
    fn png_is_written_with_labels() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pc.png");
        write_png(&p, &[[0.0, 0.0, 0.0], [0.05, 0.02, 0.01]], "test").unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
}
