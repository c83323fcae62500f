//! configs/synth.toml is the Rust default, and bad configs are refused with the key named.

use fastgrasp_synth::SynthConfig;

#[test]
fn shipped_config_equals_the_default() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/synth.toml");
    let cfg = SynthConfig::from_toml_file(&path).unwrap();
    assert_eq!(cfg, SynthConfig::default());
}

#[test]
fn bad_values_name_their_key() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "[validation]\nmax_displacement_m = nan\n").unwrap();
    let e = SynthConfig::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("validation.max_displacement_m"), "{e}");
    std::fs::write(&p, "[optimizer]\nsteps = 3\n").unwrap();
    let e = SynthConfig::from_toml_file(&p).unwrap_err().to_string();
    assert!(
        e.contains("bad.toml") && e.contains("configs/synth.toml"),
        "{e}"
    );
}
