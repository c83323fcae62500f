//! Depth noise of the D435i stereo camera (FACTS.md §4, from depth = f·B/d).

/// Standard deviation of the depth error (m) at depth `z_m` (m):
/// `σ_z(Z) = Z² · σ_d / (f_px · B)` with subpixel disparity noise `sigma_disparity_px` (px),
/// focal length `focal_px` (px) and stereo baseline `baseline_m` (m).
///
/// Example (FACTS §4): 848 px wide, HFOV 87° → f ≈ 447 px; σ_d = 0.08 px, B = 0.05 m:
/// σ_z(1 m) ≈ 3.6 mm.
pub fn depth_sigma(z_m: f64, sigma_disparity_px: f64, focal_px: f64, baseline_m: f64) -> f64 {
    z_m * z_m * sigma_disparity_px / (focal_px * baseline_m)
}

/// Focal length in pixels of a sensor `width_px` wide with horizontal field of view
/// `hfov_rad`: `f_px = 0.5 · width / tan(HFOV / 2)`.
pub fn focal_px(width_px: f64, hfov_rad: f64) -> f64 {
    0.5 * width_px / (0.5 * hfov_rad).tan()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn facts_example_gives_millimetres_at_one_metre_and_quadruples_at_two() {
        // FACTS §4 quotes f ≈ 424 px for 848 px (HFOV 90° in Intel's formula): 3.8 mm at 1 m.
        let s1 = depth_sigma(1.0, 0.08, 424.0, 0.05);
        assert!((s1 - 0.00377).abs() < 1e-4, "3.8 mm at 1 m: {s1}");
        assert!(
            (depth_sigma(2.0, 0.08, 424.0, 0.05) / s1 - 4.0).abs() < 1e-12,
            "quadratic in depth"
        );
        assert!((focal_px(848.0, 90f64.to_radians()) - 424.0).abs() < 1e-9);
    }
}
