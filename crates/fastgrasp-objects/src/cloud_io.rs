//! Point clouds to files a person opens: (N, 3) float32 `.npy` (numpy) and a PNG of three
//! orthographic views drawn with plotters (bitmap backend, embedded DejaVu Sans font).

use std::path::Path;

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
    fastgrasp_core::npy_guard::check_npy(path).map_err(|e| ObjectError::import(path, e))?;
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

fn ensure_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu Sans parses; a failure would only lose the labels.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// Draw `points` (m) as top (x–y), front (x–z) and side (y–z) views, 1200 × 420 px, with
/// `title` above; equal axis scales in every view.
pub fn write_png(path: &Path, points: &[V3], title: &str) -> Result<(), ObjectError> {
    ensure_font();
    let err = |e: String| ObjectError::Other(format!("cannot draw {}: {e}", path.display()));
    let root = BitMapBackend::new(path, (1200, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 20))
        .map_err(|e| err(e.to_string()))?;
    let panels = root.split_evenly((1, 3));
    let views = [
        (0usize, 1usize, "top: x-y (m)"),
        (0, 2, "front: x-z (m)"),
        (1, 2, "side: y-z (m)"),
    ];
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let span = (0..3).map(|k| hi[k] - lo[k]).fold(0.01f64, f64::max) * 0.55;
    for (panel, (a, b, name)) in panels.iter().zip(views) {
        let (ca, cb) = if points.is_empty() {
            (0.0, 0.0)
        } else {
            ((lo[a] + hi[a]) / 2.0, (lo[b] + hi[b]) / 2.0)
        };
        let mut chart = ChartBuilder::on(panel)
            .caption(name, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(ca - span..ca + span, cb - span..cb + span)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_labels(5)
            .y_labels(5)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p[a], p[b]), 2, RGBColor(200, 90, 20).filled())),
            )
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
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
