//! `fastgrasp objects ...`: generate the procedural set, import a mesh folder, write an
//! object's full or partial point cloud (.npy, optional .png).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use fastgrasp_core::{ObjectModel, SeedStream, seeded_rng};
use fastgrasp_objects::library::{LibraryConfig, build, plan};
use fastgrasp_objects::{
    DemoView, FolderImport, FullCloudConfig, ImportConfig, ImportManifest, MAX_CLOUD_POINTS,
    PartialCloudConfig, ScaleMode, capture_demo, full_cloud, import_mesh_folder, load_set,
    split_counts, table_scene, to_object, to_world, write_npy, write_png, write_set,
};

use super::Output;

/// Files an object set folder holds (`generate` and `import` write them).
const SET_FILES: &[&str] = &["manifest.json", "summary.md"];

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub command: ObjectsCommand,
}

/// Which cloud to write.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Whole surface: area-weighted samples + farthest-point downsampling.
    Full,
    /// What the wrist depth camera sees (ray cast in a table scene).
    Partial,
}

/// Frame of the written points.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frame {
    /// Object frame: origin at the bounding-box centre, z up.
    Object,
    /// World frame of the demo table scene (object centre at its spawn point).
    World,
}

#[derive(clap::Subcommand, Debug)]
pub enum ObjectsCommand {
    /// Generate the procedural set (default 418 objects, 60 easy + 36 hard test) into a folder:
    /// manifest.json, summary.md, <id>.xml (standalone MJCF) and <id>.json per object.
    Generate {
        #[arg(long)]
        out: PathBuf,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Replace the object set --out holds.
        #[arg(long)]
        force: bool,
        #[arg(long)]
        json: bool,
    },
    /// Import a folder of .obj/.stl meshes as an object set written like `generate`'s.
    Import {
        /// Folder holding the meshes.
        #[arg(long)]
        dir: PathBuf,
        #[arg(long)]
        out: PathBuf,
        /// Multiply file coordinates by this (e.g. 0.001 for mm); default: fit the largest
        /// extent to 0.12 m.
        #[arg(long)]
        scale: Option<f64>,
        /// Density (kg/m^3).
        #[arg(long, default_value_t = 500.0)]
        density: f64,
        /// Accept meshes with holes (their convex hull is used).
        #[arg(long)]
        allow_open: bool,
        /// Most convex collision parts per non-convex mesh.
        #[arg(long, default_value_t = 16)]
        max_hulls: u32,
        /// VHACD voxel resolution along the longest axis (thin walls need more).
        #[arg(long, default_value_t = 64)]
        resolution: u32,
        /// Per-object difficulty, split, mass/density and scale (TOML, keyed by file stem;
        /// docs/objects.md § Manifest).
        #[arg(long)]
        manifest: Option<PathBuf>,
        /// Stop at the first file that does not import (default: report it and go on).
        #[arg(long)]
        strict: bool,
        /// Folder of cached convex decompositions (default: $XDG_CACHE_HOME/fastgrasp/parts or
        /// ~/.cache/fastgrasp/parts); a re-import of the same file reads its parts back.
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Decompose every mesh again, reading and writing no cache.
        #[arg(long)]
        no_cache: bool,
        /// Replace the object set --out holds.
        #[arg(long)]
        force: bool,
        #[arg(long)]
        json: bool,
    },
    /// Write one object's point cloud as an (N, 3) float32 .npy.
    Pointcloud {
        /// Object id, e.g. `mug_003`.
        #[arg(long)]
        object: String,
        /// Set folder from `generate`/`import`; default: the procedural set of `--seed`.
        #[arg(long)]
        set: Option<PathBuf>,
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[arg(long, value_enum)]
        mode: Mode,
        #[arg(long)]
        out: PathBuf,
        /// Also draw the cloud (top, front and side views).
        #[arg(long)]
        png: Option<PathBuf>,
        /// Points N.
        #[arg(long, default_value_t = 1024)]
        points: usize,
        #[arg(long, value_enum, default_value = "object")]
        frame: Frame,
        /// Partial: camera distance from the object centre (m).
        #[arg(long, default_value_t = 0.6)]
        distance: f64,
        /// Partial: camera elevation above the table (deg).
        #[arg(long, default_value_t = 40.0)]
        elevation: f64,
        /// Partial: camera azimuth about z from +x (deg).
        #[arg(long, default_value_t = 210.0)]
        azimuth: f64,
        /// Partial: ray grid width x height.
        #[arg(long, default_value_t = 160)]
        width: usize,
        #[arg(long, default_value_t = 96)]
        height: usize,
        /// Partial: switch the D435i depth noise off.
        #[arg(long)]
        no_noise: bool,
        /// Replace an existing --out / --png file.
        #[arg(long)]
        force: bool,
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: Args) -> anyhow::Result<Output> {
    match args.command {
        ObjectsCommand::Generate {
            out,
            seed,
            force,
            json,
        } => {
            super::refuse_existing_dir(&out, SET_FILES, force, "--out", "an object set")?;
            generate(out, seed, json)
        }
        ObjectsCommand::Import {
            dir,
            out,
            scale,
            density,
            allow_open,
            max_hulls,
            resolution,
            manifest,
            strict,
            cache,
            no_cache,
            force,
            json,
        } => {
            if let Some(s) = scale
                && !(s.is_finite() && s > 0.0)
            {
                bail!("--scale {s}: must be a finite factor > 0 (e.g. 0.001 for mm files)");
            }
            if !(density.is_finite() && density > 0.0) {
                bail!("--density {density}: must be a finite density > 0 (kg/m^3; default 500)");
            }
            if !(1..=256).contains(&max_hulls) {
                bail!("--max-hulls {max_hulls}: must lie in 1..=256 (default 16)");
            }
            if !(16..=512).contains(&resolution) {
                bail!("--resolution {resolution}: must lie in 16..=512 voxels (default 64)");
            }
            super::refuse_existing_dir(&out, SET_FILES, force, "--out", "an object set")?;
            let cfg = ImportConfig {
                decomposition: fastgrasp_objects::DecompositionConfig {
                    max_hulls,
                    resolution,
                    ..Default::default()
                },
                scale: scale
                    .map(ScaleMode::Factor)
                    .unwrap_or(ScaleMode::FitLargestExtent(0.12)),
                density_kg_m3: density,
                allow_open,
                cache_dir: if no_cache {
                    None
                } else {
                    cache.or_else(default_part_cache)
                },
                ..Default::default()
            };
            let manifest = manifest.map(|p| ImportManifest::load(&p)).transpose()?;
            let t = Instant::now();
            let total = fastgrasp_objects::import::mesh_files(&dir)?.len();
            let bar = super::progress(total as u64, "meshes");
            let result = import_mesh_folder(&dir, &cfg, manifest.as_ref(), !strict, |k, _, f| {
                bar.set_position(k as u64);
                bar.set_message(
                    f.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default(),
                );
            })?;
            bar.finish_and_clear();
            if result.imported.is_empty() {
                let first = &result.failed[0];
                bail!(
                    "no mesh of {} imported ({} failed; nothing written); the first: {}",
                    dir.display(),
                    result.failed.len(),
                    first.error
                );
            }
            for f in &result.failed {
                eprintln!("skipped {}: {}", f.path.display(), f.error);
            }
            let reports: Vec<_> = result
                .imported
                .iter()
                .map(|(_, r)| serde_json::to_value(r).expect("report serialises"))
                .collect();
            let table = import_table(&result);
            let objects: Vec<ObjectModel> =
                result.imported.iter().map(|(o, _)| o.clone()).collect();
            write_set(
                &out,
                &objects,
                serde_json::json!({"imported_from": dir, "import": cfg, "manifest": manifest, "failed": result.failed}),
            )?;
            std::fs::write(out.join("import.md"), table)
                .with_context(|| format!("writing {}", out.join("import.md").display()))?;
            let c = split_counts(&objects);
            let repaired = result
                .imported
                .iter()
                .filter(|(_, r)| r.repairs.changed_shape_data())
                .count();
            let cached = result.imported.iter().filter(|(_, r)| r.cached).count();
            Ok(Output {
                json,
                human: format!(
                    "imported {} of {} meshes from {} into {} ({} repaired, {} failed; per file: {})",
                    c.objects,
                    total,
                    dir.display(),
                    out.display(),
                    repaired,
                    result.failed.len(),
                    out.join("import.md").display()
                ),
                value: serde_json::json!({"objects": c.objects, "train": c.train, "test": c.test, "test_easy": c.test_easy,
                    "test_hard": c.test_hard, "files": total, "failed": result.failed.len(), "repaired": repaired, "cached": cached,
                    "seconds": t.elapsed().as_secs_f64(), "out": out, "reports": reports, "failures": result.failed}),
            })
        }
        ObjectsCommand::Pointcloud {
            object,
            set,
            seed,
            mode,
            out,
            png,
            points,
            frame,
            distance,
            elevation,
            azimuth,
            width,
            height,
            no_noise,
            force,
            json,
        } => {
            if points == 0 || points > MAX_CLOUD_POINTS {
                bail!(
                    "--points {points}: must be in [1, {MAX_CLOUD_POINTS}] (default 1024; farthest-point sampling is quadratic in it)"
                );
            }
            super::refuse_existing(&out, force, "--out")?;
            if let Some(p) = &png {
                super::refuse_existing(p, force, "--png")?;
            }
            let o = find_object(&object, set.as_ref(), seed)?;
            let mut rng = seeded_rng(seed, SeedStream::Misc, 0);
            let view = DemoView {
                distance_m: distance,
                elevation_deg: elevation,
                azimuth_deg: azimuth,
                ..Default::default()
            };
            let (pts, extra) = match mode {
                Mode::Full => {
                    let local = full_cloud(
                        &o,
                        &FullCloudConfig {
                            points,
                            ..Default::default()
                        },
                        &mut rng,
                    )?;
                    let pts = match frame {
                        Frame::Object => local,
                        Frame::World => {
                            let scene = table_scene(&[&o], &Default::default())?;
                            to_world(&local, scene.spawn[0], &scene.rot)
                        }
                    };
                    (pts, serde_json::json!({}))
                }
                Mode::Partial => {
                    let cfg = PartialCloudConfig {
                        width,
                        height,
                        points,
                        noise: !no_noise,
                        ..Default::default()
                    };
                    let cap = capture_demo(&o, &view, &cfg, &mut rng).map_err(|e| match e {
                        fastgrasp_objects::ObjectError::Config { key, msg } => {
                            anyhow::anyhow!("--{key}: {msg}")
                        }
                        other => other.into(),
                    })?;
                    let pts = match frame {
                        Frame::Object => {
                            to_object(&cap.cloud.points, cap.object_pos, &cap.object_rot)
                        }
                        Frame::World => cap.cloud.points.clone(),
                    };
                    (
                        pts,
                        serde_json::json!({"rays": cap.cloud.rays, "hits": cap.cloud.hits, "camera_pos": cap.camera.pos}),
                    )
                }
            };
            write_npy(&out, &pts)?;
            if let Some(p) = &png {
                let title = format!(
                    "{} ({}), {:?} cloud, {} points, {:?} frame",
                    o.id,
                    o.category,
                    mode,
                    pts.len(),
                    frame
                );
                write_png(p, &pts, &title)?;
            }
            let mut value = serde_json::json!({"points": pts.len(), "mode": format!("{mode:?}").to_lowercase(), "out": out,
                "object": o.id, "frame": format!("{frame:?}").to_lowercase(), "png": png});
            if let (Some(v), Some(e)) = (value.as_object_mut(), extra.as_object()) {
                v.extend(e.clone());
            }
            Ok(Output {
                json,
                human: format!(
                    "wrote {} points of {} to {}",
                    pts.len(),
                    o.id,
                    out.display()
                ),
                value,
            })
        }
    }
}

fn generate(out: PathBuf, seed: u64, json: bool) -> anyhow::Result<Output> {
    let cfg = LibraryConfig {
        seed,
        ..Default::default()
    };
    let t = Instant::now();
    let bar = indicatif::ProgressBar::new(plan(&cfg)?.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} objects ({elapsed})")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message("generating");
    let objects = fastgrasp_objects::generate(&cfg, |done, _| bar.set_position(done as u64))?;
    bar.set_message("writing");
    write_set(
        &out,
        &objects,
        serde_json::json!({"generator": "fastgrasp objects generate", "library": cfg}),
    )
    .with_context(|| format!("writing the set to {}", out.display()))?;
    bar.finish_and_clear();
    let secs = t.elapsed().as_secs_f64();
    let c = split_counts(&objects);
    Ok(Output {
        json,
        human: format!(
            "{} objects ({} train, {} test: {} easy + {} hard) in {secs:.1} s -> {}",
            c.objects,
            c.train,
            c.test,
            c.test_easy,
            c.test_hard,
            out.join("manifest.json").display()
        ),
        value: serde_json::json!({"objects": c.objects, "train": c.train, "test": c.test, "test_easy": c.test_easy,
            "test_hard": c.test_hard, "seconds": secs, "out": out, "seed": seed}),
    })
}

/// The object `id` from a set folder, or built alone from the procedural plan of `seed`.
fn find_object(id: &str, set: Option<&PathBuf>, seed: u64) -> anyhow::Result<ObjectModel> {
    if let Some(dir) = set {
        let objects = load_set(dir)?;
        return objects.into_iter().find(|o| o.id == id).with_context(|| {
            format!(
                "no object `{id}` in {}; see its manifest.json for the ids",
                dir.display()
            )
        });
    }
    let cfg = LibraryConfig {
        seed,
        ..Default::default()
    };
    let Some(entry) = plan(&cfg)?.into_iter().find(|e| e.id == id) else {
        bail!(
            "no object `{id}` in the procedural set; ids look like box_000, mug_003 (run `fastgrasp objects generate`)"
        )
    };
    Ok(build(&cfg, &entry)?)
}

/// The default decomposition cache: `$XDG_CACHE_HOME/fastgrasp/parts`, else
/// `$HOME/.cache/fastgrasp/parts`; `None` (no cache) when neither is set.
fn default_part_cache() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("fastgrasp").join("parts"))
}

/// `import.md`: one row per file (imported or not) with what import found and changed.
fn import_table(r: &FolderImport) -> String {
    let mut t = String::from(
        "# Import report\n\n| file | id | outcome | difficulty | mass (g) | parts | solidity | collision / mesh volume | cavity open | repairs | s |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (o, rep) in &r.imported {
        let fixes = rep.repairs.describe();
        t.push_str(&format!(
            "| {} | {} | imported | {:?} | {:.1} | {} | {:.3} | {:.2} | {} | {} | {:.2} |\n",
            rep.path
                .file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default(),
            o.id,
            o.difficulty,
            o.mass_kg * 1e3,
            rep.parts,
            rep.solidity,
            rep.collision_ratio,
            rep.cavity_open_fraction
                .map_or_else(|| "-".to_string(), |f| format!("{:.0} %", 100.0 * f)),
            if fixes.is_empty() {
                "none".into()
            } else {
                fixes
            },
            rep.seconds
        ));
    }
    for f in &r.failed {
        t.push_str(&format!(
            "| {} | {} | failed: {} | | | | | | | | |\n",
            f.path
                .file_name()
                .map(|n| n.to_string_lossy())
                .unwrap_or_default(),
            f.id,
            f.error.replace('|', "/")
        ));
    }
    t
}
