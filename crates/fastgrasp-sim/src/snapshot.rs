//! Offscreen pictures of a scene (MuJoCo's renderer over EGL; Mesa software rendering works
//! headless): several free-camera views tiled into one PNG so a person can look at the robot,
//! the table and the object, and at the hand on the object.

use fastgrasp_core::{Error, Result};
use mujoco_rs::prelude::*;
use mujoco_rs::renderer::MjRenderer;
use mujoco_rs::wrappers::mj_model::traits::ModelType;
use std::path::Path;

/// One free-camera view.
#[derive(Debug, Clone, Copy)]
pub struct View {
    /// Point looked at (world, m).
    pub lookat: [f64; 3],
    /// Distance from the look-at point (m).
    pub distance: f64,
    /// Azimuth and elevation (deg).
    pub azimuth: f64,
    pub elevation: f64,
}

/// Render `views` of `data` side by side (each `w`×`h` pixels) into a PNG at `out`.
pub fn render_views<M: ModelType>(
    data: &mut MjData<M>,
    views: &[View],
    w: u32,
    h: u32,
    out: &Path,
) -> Result<()> {
    let model: &MjModel = data.model();
    let mut r = MjRenderer::builder()
        .width(w)
        .height(h)
        .build(model)
        .map_err(|e| {
            Error::Other(format!(
                "renderer (EGL/OpenGL) unavailable: {e:?}; install libegl1 and libgl1-mesa-dri"
            ))
        })?;
    let (w, h) = (w as usize, h as usize);
    let mut canvas = vec![0u8; w * views.len() * h * 3];
    for (k, v) in views.iter().enumerate() {
        let cam = MjvCamera {
            type_: MjtCamera::mjCAMERA_FREE as i32,
            lookat: v.lookat,
            distance: v.distance,
            azimuth: v.azimuth,
            elevation: v.elevation,
            ..Default::default()
        };
        r.set_camera(cam);
        r.sync_data(data)
            .map_err(|e| Error::Other(format!("render sync: {e:?}")))?;
        r.render()
            .map_err(|e| Error::Other(format!("render: {e:?}")))?;
        let rgb = r
            .rgb_flat()
            .ok_or_else(|| Error::Other("renderer returned no RGB".into()))?;
        for row in 0..h {
            let src = &rgb[row * w * 3..(row + 1) * w * 3];
            let dst = (row * w * views.len() + k * w) * 3;
            canvas[dst..dst + w * 3].copy_from_slice(src);
        }
    }
    let tmp = out.with_extension("png.tmp");
    {
        let f = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
        let mut enc = png::Encoder::new(
            std::io::BufWriter::new(f),
            (w * views.len()) as u32,
            h as u32,
        );
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc
            .write_header()
            .map_err(|e| Error::Other(format!("png: {e}")))?;
        wr.write_image_data(&canvas)
            .map_err(|e| Error::Other(format!("png: {e}")))?;
    }
    std::fs::rename(&tmp, out).map_err(|e| Error::io(out, e))?;
    Ok(())
}
