//! Real scans as users download them (data/objects/ycb-dev: YCB `google_16k`, CC BY 4.0): the
//! tuna can's coincident back-to-back triangles are repaired and reported, not rejected; a
//! clean convex lemon is one easy part; thin-walled cups stay within the part budget, their
//! collision fill is measured and most of their inside stays open; a mug with a handle and a
//! mug-sized cup collide within 1.5x their volume; a folder with a broken file imports the rest and names the
//! broken one; a manifest sets difficulty and mass per object.

mod common;

use std::path::{Path, PathBuf};

use fastgrasp_core::{Difficulty, Split};
use fastgrasp_objects::decompose::{
    DecompositionConfig, Method, ShellConfig, decompose, shell_parts, uncovered_distance,
    union_volume, vhacd_parts, volume_fit,
};
use fastgrasp_objects::geometry::norm;
use fastgrasp_objects::hull::convex_hull;
use fastgrasp_objects::import::read_mesh_file;
use fastgrasp_objects::stl::write_binary_stl;
use fastgrasp_objects::tessellate::box_mesh;
use fastgrasp_objects::{
    ImportConfig, ImportManifest, Mesh, ScaleMode, import_mesh, import_mesh_folder, repair_mesh,
};

fn scan(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/objects/ycb-dev")
        .join(format!("{name}.stl"))
}

fn metres() -> ImportConfig {
    ImportConfig {
        scale: ScaleMode::Factor(1.0),
        ..Default::default()
    }
}

#[test]
fn a_scan_with_back_to_back_triangles_is_repaired_and_keeps_its_volume() {
    let (o, r) = import_mesh(&scan("007_tuna_fish_can"), "tuna", &metres()).unwrap();
    assert!(r.repairs.back_to_back_pairs >= 1, "{:?}", r.repairs);
    assert!(r.watertightness.is_watertight());
    // The can is about 8.6 cm across and 3.3 cm tall.
    assert!((o.dims_m[0] - 0.086).abs() < 0.005, "{:?}", o.dims_m);
    assert!((o.dims_m[2] - 0.033).abs() < 0.005, "{:?}", o.dims_m);
    // Mass = 500 kg/m^3 x the repaired mesh's volume; the repair drops only zero-volume pairs,
    // so the volume is that of a 8.6 x 3.3 cm can within 25 % (pi r^2 h = 192 cm^3).
    assert!((o.mass_kg - 500.0 * r.volume_m3).abs() < 1e-12);
    assert!(
        (r.volume_m3 - 1.92e-4).abs() < 0.25 * 1.92e-4,
        "{} m^3",
        r.volume_m3
    );
    assert!(r.repairs.describe().contains("back-to-back"));
}

#[test]
fn a_clean_convex_scan_is_one_easy_part() {
    let (o, r) = import_mesh(&scan("014_lemon"), "lemon", &metres()).unwrap();
    assert!(!r.repairs.changed_shape_data(), "{:?}", r.repairs);
    assert_eq!(r.parts, 1);
    assert_eq!(o.difficulty, Difficulty::Easy);
    assert_eq!(r.cavity_open_fraction, None, "a convex scan has no cavity");
    // One hull around a convex scan: collision volume within 3 % of the mesh volume.
    assert!(
        (r.collision_ratio - 1.0).abs() < 0.03,
        "{}",
        r.collision_ratio
    );
    // A 16k-triangle scan imports in well under a second (about 0.1 s measured, release).
    assert!(r.seconds < 5.0, "{} s", r.seconds);
}

/// The importer's preparation of a mesh at scale 1: repaired, outward, recentred on its box.
fn prepared(path: &Path) -> Mesh {
    let mut mesh = read_mesh_file(path).unwrap();
    let ext = norm(mesh.aabb().unwrap().size());
    repair_mesh(&mut mesh, 1e-7 * ext);
    if mesh.signed_volume() < 0.0 {
        mesh.flip();
    }
    let c = mesh.aabb().unwrap().center();
    mesh.translate([-c[0], -c[1], -c[2]]);
    mesh
}

#[test]
fn thin_walled_cups_respect_the_part_budget_and_their_fill_is_measured() {
    for max_hulls in [16, 6] {
        let cfg = ImportConfig {
            decomposition: DecompositionConfig {
                max_hulls,
                ..Default::default()
            },
            ..metres()
        };
        let (o, r) = import_mesh(&scan("065-a_cups"), "cups", &cfg).unwrap();
        assert!(
            r.parts as u32 <= max_hulls,
            "{} parts > {max_hulls}",
            r.parts
        );
        assert_eq!(
            o.difficulty,
            Difficulty::Hard,
            "a cup's solidity is {}",
            r.solidity
        );
        assert!(o.geoms_xml.matches("<geom").count() == r.parts);
        // More than the mesh and less than its hull (1/solidity = 5.3x) always.
        assert!(r.collision_ratio >= 1.0, "{}", r.collision_ratio);
        assert!(
            r.collision_ratio < 1.0 / r.solidity,
            "{} vs hull",
            r.collision_ratio
        );
        let open = r.cavity_open_fraction.expect("a cup has a cavity");
        eprintln!("065-a cups, {max_hulls} parts: cavity open {open:.3}");
        if max_hulls == 16 {
            // Measured 0.77: three quarters of the space inside the hull stays free to reach
            // into (a solid-filled cup gives 0).
            assert!(open > 0.7, "cavity open {open:.3}");
            // Measured 2.02x the 1-2 mm wall's volume at 16 parts: VHACD's parts, which beat
            // the surface patches' 2.32x on this cup; the goal of 1.5x is not met
            // (docs/objects.md, Real scans).
            assert!(
                r.collision_ratio < 2.1,
                "collision / mesh volume {:.2}",
                r.collision_ratio
            );
        }
    }
}

#[test]
fn surface_patches_of_a_scanned_cup_cover_its_surface_within_the_budget() {
    let mesh = prepared(&scan("065-a_cups"));
    let volume = mesh.signed_volume();
    for max_hulls in [16, 6] {
        let parts = shell_parts(&mesh, max_hulls, &ShellConfig::default()).unwrap();
        assert!(parts.len() <= max_hulls, "{} parts", parts.len());
        // Every vertex of the scan inside or on some part: fingers cannot pass the wall.
        let gap = uncovered_distance(&parts, &mesh.vertices);
        assert!(
            gap <= 1e-3,
            "a vertex lies {:.2} mm outside every part",
            gap * 1e3
        );
        let fit = volume_fit(&parts, &mesh, 128);
        assert!(
            fit.uncovered_fraction() < 0.01,
            "{:.3} of the wall's volume outside every part",
            fit.uncovered_fraction()
        );
        let ratio = union_volume(&parts, 128) / volume;
        assert!(ratio >= 1.0, "collision / mesh volume {ratio:.2}");
        if max_hulls == 16 {
            // Measured 2.32x (VHACD: 2.02x, so the importer keeps VHACD's parts on this cup).
            assert!(ratio < 2.45, "collision / mesh volume {ratio:.2}");
        }
    }
    // VHACD's parts, the importer's choice here, cover the surface too.
    let cfg = DecompositionConfig::default();
    let d = decompose(&mesh, convex_hull(&mesh.vertices).unwrap(), &cfg).unwrap();
    assert_eq!(d.method, Method::Vhacd, "{d:?}");
    assert!(d.shell_ratio.is_some_and(|s| s > d.vhacd_ratio.unwrap()));
    let gap = uncovered_distance(&d.parts, &mesh.vertices);
    assert!(
        gap <= 1e-3,
        "a vertex lies {:.2} mm outside every part",
        gap * 1e3
    );
}

#[test]
fn the_choice_keeps_the_smaller_collision_volume_on_a_clean_thin_cup() {
    // A stacking cup: 6.5 cm across, 6.5 cm tall, 1.5 mm walls and base, 64 segments of
    // full-height triangles (no scan noise).
    let (ro, ri, h, b) = (0.0325, 0.031, 0.065, 0.0015);
    let cup = common::lathe(
        &[(0.0, 0.0), (ro, 0.0), (ro, h), (ri, h), (ri, b), (0.0, b)],
        64,
    );
    let volume = cup.signed_volume();
    let cfg = DecompositionConfig::default();
    let d = decompose(&cup, convex_hull(&cup.vertices).unwrap(), &cfg).unwrap();
    assert!(d.parts.len() <= 16, "{} parts", d.parts.len());
    let ratio = union_volume(&d.parts, 128) / volume;
    let (shell, vhacd) = (d.shell_ratio.unwrap(), d.vhacd_ratio.unwrap());
    eprintln!(
        "clean thin cup: {:?}, collision / mesh volume {ratio:.2} (patches {shell:.2}, VHACD {vhacd:.2})",
        d.method
    );
    // Measured: VHACD 1.91x, the surface patches 5.21x (patches of full-height slivers mix
    // base and wall and fill the corner), so VHACD's parts are kept.
    assert!(
        ratio <= shell.min(vhacd) + 1e-12,
        "kept {ratio:.2} of patches {shell:.2} / VHACD {vhacd:.2}"
    );
    assert!(ratio < 2.0, "collision / mesh volume {ratio:.2}");
    let gap = uncovered_distance(&d.parts, &cup.vertices);
    assert!(
        gap <= 1e-3,
        "a vertex lies {:.2} mm outside every part",
        gap * 1e3
    );
}

#[test]
fn solid_scans_keep_their_decomposition() {
    let cfg = DecompositionConfig::default();
    // The tuna can (solidity 0.82): VHACD's parts, unchanged by the shell rule.
    let tuna = prepared(&scan("007_tuna_fish_can"));
    let d = decompose(&tuna, convex_hull(&tuna.vertices).unwrap(), &cfg).unwrap();
    assert_eq!(d.method, Method::Vhacd);
    assert!(d.shell_ratio.is_none(), "the shell is not tried on a solid");
    assert_eq!(d.parts, vhacd_parts(&tuna, &cfg).unwrap());
    assert_eq!(d.parts.len(), 14);
    let ratio = union_volume(&d.parts, 128) / tuna.signed_volume();
    assert!(
        (ratio - 1.08).abs() < 0.02,
        "collision / mesh volume {ratio:.3}"
    );
    let gap = uncovered_distance(&d.parts, &tuna.vertices);
    assert!(
        gap <= 1e-3,
        "a vertex lies {:.2} mm outside every part",
        gap * 1e3
    );
    // The lemon (convex): its hull.
    let lemon = prepared(&scan("014_lemon"));
    let d = decompose(&lemon, convex_hull(&lemon.vertices).unwrap(), &cfg).unwrap();
    assert_eq!(d.method, Method::Hull);
    assert_eq!(d.parts.len(), 1);
    assert_eq!(uncovered_distance(&d.parts, &lemon.vertices), 0.0);
}

#[test]
fn a_folder_goes_on_past_a_broken_file_and_a_manifest_sets_difficulty_and_mass() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(scan("014_lemon"), dir.path().join("lemon.stl")).unwrap();
    let cube = write_binary_stl(&box_mesh([0.025; 3]));
    std::fs::write(dir.path().join("cube.stl"), &cube).unwrap();
    std::fs::write(dir.path().join("cut.stl"), &cube[..cube.len() - 30]).unwrap();
    let m: ImportManifest = toml::from_str(
        "[objects.lemon]\ndifficulty = \"hard\"\nmass_kg = 0.05\nsplit = \"train\"\n",
    )
    .unwrap();
    let r = import_mesh_folder(dir.path(), &metres(), Some(&m), true, |_, _, _| {}).unwrap();
    let ids: Vec<_> = r.imported.iter().map(|(o, _)| o.id.as_str()).collect();
    assert_eq!(ids, ["cube", "lemon"]);
    assert_eq!(r.failed.len(), 1);
    assert_eq!(r.failed[0].id, "cut");
    assert!(r.failed[0].error.contains("cut.stl") && r.failed[0].error.contains("truncated"));
    let lemon = &r.imported[1].0;
    assert_eq!(lemon.difficulty, Difficulty::Hard);
    assert_eq!(lemon.split, Split::Train);
    assert!((lemon.mass_kg - 0.05).abs() < 1e-12);
    // 5 cm cube x 500 kg/m^3 = 62.5 g, from the default density.
    assert!(
        (r.imported[0].0.mass_kg - 0.0625).abs() < 1e-6,
        "f32 STL corners"
    );
    // Without keep-going the broken file stops the import with its error.
    let e = import_mesh_folder(dir.path(), &metres(), None, false, |_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("cut.stl"), "{e}");
    // A manifest id with no file is refused (a typo would silently do nothing).
    let typo: ImportManifest = toml::from_str("[objects.lemno]\nmass_kg = 0.05\n").unwrap();
    let e = import_mesh_folder(dir.path(), &metres(), Some(&typo), true, |_, _, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("lemno"), "{e}");
}

#[test]
fn a_hollow_mug_with_a_handle_keeps_its_cavity_within_one_and_a_half_times_its_volume() {
    // A mug the size of YCB's 025 mug (the example: 137 cm^3 of plastic): 8 cm
    // across, 8.1 cm tall, 4.5 mm walls, a 6 mm base, 48 segments, and a C-shaped handle
    // (a 12 x 8 mm tube on a 2.8 cm arc) whose ends touch the outer wall.
    let (ro, ri, h, b) = (0.04, 0.0355, 0.081, 0.006);
    let mut mug = common::lathe(
        &[(0.0, 0.0), (ro, 0.0), (ro, h), (ri, h), (ri, b), (0.0, b)],
        48,
    );
    let (r, hw, ht) = (0.028, 0.006, 0.004);
    let handle = common::arc_tube(
        [ro, 0.0, 0.5 * h],
        r,
        (-0.5 * std::f64::consts::PI, 0.5 * std::f64::consts::PI),
        hw,
        ht,
        24,
    );
    mug.append(&handle);
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mug.stl");
    std::fs::write(&p, write_binary_stl(&mug)).unwrap();
    let (o, rep) = import_mesh(&p, "mug", &metres()).unwrap();
    // Wall + base pi (ro^2 - ri^2)(h - b) + pi ro^2 b = 110 cm^3, handle pi r (2 hw)(2 ht)
    // = 8.4 cm^3 (48- and 24-gons: under 0.5 % less).
    let exact =
        std::f64::consts::PI * ((ro * ro - ri * ri) * (h - b) + ro * ro * b + r * 4.0 * hw * ht);
    assert!(
        (rep.volume_m3 - exact).abs() < 0.01 * exact,
        "{} m^3 against {exact} m^3",
        rep.volume_m3
    );
    assert_eq!(o.difficulty, Difficulty::Hard, "solidity {}", rep.solidity);
    assert!(rep.parts <= 16, "{} parts", rep.parts);
    eprintln!(
        "mug with handle: {} parts, collision / mesh volume {:.3}, solidity {:.3}, cavity open {:?}, {:.2} s",
        rep.parts, rep.collision_ratio, rep.solidity, rep.cavity_open_fraction, rep.seconds
    );
    assert!(
        rep.collision_ratio < 1.5,
        "collision parts fill the cavity: {:.2}x the mug's volume ({} parts)",
        rep.collision_ratio,
        rep.parts
    );
    // Measured 0.88 of the space between the mug and its hull (the cavity and the handle's
    // gap) stays free.
    let open = rep.cavity_open_fraction.expect("a mug has a cavity");
    assert!(open > 0.85, "cavity open {open:.3}");
}

#[test]
fn a_hollow_mug_keeps_its_cavity_within_one_and_a_half_times_its_volume() {
    // A mug-sized cup: 8 cm across, 10 cm tall, 5 mm walls and a 6 mm base (ceramic), as a
    // closed surface of revolution with 48 segments.
    let (ro, ri, h, b) = (0.04, 0.035, 0.10, 0.006);
    let cup = common::lathe(
        &[(0.0, 0.0), (ro, 0.0), (ro, h), (ri, h), (ri, b), (0.0, b)],
        48,
    );
    assert!(cup.watertightness().is_watertight());
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("mug.stl");
    std::fs::write(&p, write_binary_stl(&cup)).unwrap();
    let (o, r) = import_mesh(&p, "mug", &metres()).unwrap();
    // Wall + base: pi (ro^2 - ri^2)(h - b) + pi ro^2 b = 140 cm^3 (48-gon: 0.3 % less).
    let exact = std::f64::consts::PI * ((ro * ro - ri * ri) * (h - b) + ro * ro * b);
    assert!(
        (r.volume_m3 - exact).abs() < 0.01 * exact,
        "{} m^3",
        r.volume_m3
    );
    assert_eq!(o.difficulty, Difficulty::Hard, "solidity {}", r.solidity);
    assert!(r.parts <= 16);
    eprintln!(
        "mug: {} parts, collision / mesh volume {:.3}, solidity {:.3}, {:.2} s",
        r.parts, r.collision_ratio, r.solidity, r.seconds
    );
    assert!(
        r.collision_ratio < 1.5,
        "collision parts fill the cavity: {:.2}x the mug's volume ({} parts)",
        r.collision_ratio,
        r.parts
    );
}
