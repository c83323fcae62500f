//! `fastgrasp objects import` on a folder as users have it: a real YCB scan (repaired), a
//! truncated file (skipped, named in stderr, the JSON and import.md) and a manifest that sets
//! the scan's difficulty and mass; a second import of the same folder reads the convex parts
//! from the decomposition cache and writes the same set; a folder where nothing imports exits 1
//! and writes nothing.

use std::path::Path;
use std::process::Command;

fn run(args: &[&str], cache: &Path) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fastgrasp"))
        .args(args)
        .env("XDG_CACHE_HOME", cache)
        .output()
        .expect("run fastgrasp");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn last_json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout.lines().last().unwrap()).unwrap()
}

#[test]
fn a_folder_import_reports_every_file_and_goes_on_past_a_broken_one() {
    let d = tempfile::tempdir().unwrap();
    let meshes = d.path().join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    let tuna = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/objects/ycb-dev/007_tuna_fish_can.stl");
    std::fs::copy(&tuna, meshes.join("tuna.stl")).unwrap();
    let bytes = std::fs::read(&tuna).unwrap();
    std::fs::write(meshes.join("cut.stl"), &bytes[..bytes.len() / 2]).unwrap();
    let manifest = d.path().join("objects.toml");
    std::fs::write(
        &manifest,
        "[objects.tuna]\ndifficulty = \"easy\"\nmass_kg = 0.17\n",
    )
    .unwrap();
    let cache = d.path().join("cache");
    let (m, mf) = (meshes.to_str().unwrap(), manifest.to_str().unwrap());
    let import = |out: &Path| {
        run(
            &[
                "objects",
                "import",
                "--dir",
                m,
                "--out",
                out.to_str().unwrap(),
                "--scale",
                "1",
                "--manifest",
                mf,
                "--json",
            ],
            &cache,
        )
    };
    let out = d.path().join("set");
    let (code, stdout, stderr) = import(&out);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains("skipped") && stderr.contains("cut.stl"),
        "{stderr}"
    );
    let v = last_json(&stdout);
    assert_eq!(v["objects"], 1);
    assert_eq!(v["files"], 2);
    assert_eq!(v["failed"], 1);
    assert_eq!(v["cached"], 0, "a fresh cache");
    assert_eq!(v["repaired"], 1, "the tuna can's back-to-back pairs: {v}");
    assert_eq!(v["test_easy"], 1, "difficulty from the manifest");
    assert!(
        v["reports"][0]["repairs"]["back_to_back_pairs"]
            .as_u64()
            .unwrap()
            >= 1
    );
    let table = std::fs::read_to_string(out.join("import.md")).unwrap();
    assert!(
        table.contains("| tuna.stl | tuna | imported | Easy | 170.0 |"),
        "{table}"
    );
    assert!(
        table.contains("cut.stl") && table.contains("truncated"),
        "{table}"
    );
    let set = fastgrasp_objects::load_set(&out).unwrap();
    assert!((set[0].mass_kg - 0.17).abs() < 1e-9);
    assert!(cache.join("fastgrasp/parts").read_dir().unwrap().count() >= 1);

    // The same folder again: parts from the cache, the same object.
    let again = d.path().join("again");
    let (code, stdout, stderr) = import(&again);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(last_json(&stdout)["cached"], 1);
    assert_eq!(fastgrasp_objects::load_set(&again).unwrap(), set);

    // Nothing imports: exit 1 with the first error, and no set is written.
    std::fs::remove_file(meshes.join("tuna.stl")).unwrap();
    let out2 = d.path().join("set2");
    let (code, stdout, _) = run(
        &[
            "objects",
            "import",
            "--dir",
            m,
            "--out",
            out2.to_str().unwrap(),
            "--json",
        ],
        &cache,
    );
    assert_eq!(code, Some(1));
    assert!(
        stdout.contains("truncated") && stdout.contains("nothing written"),
        "{stdout}"
    );
    assert!(!out2.exists());
}
