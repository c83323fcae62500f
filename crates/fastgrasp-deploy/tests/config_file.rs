//! `configs/deploy.toml` lists every deployment parameter (loop, eq. 6 low-pass, limits,
//! watchdog, tactile adaptation, ROS 2 topic names, simulator) with its default value; it must
//! parse and equal `DeployConfig::default()` so the documented file never drifts from the code.
//! `FASTGRASP_WRITE_DEPLOY_TOML=1` regenerates it.

use fastgrasp_deploy::DeployConfig;

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/deploy.toml");

#[test]
fn shipped_deploy_toml_equals_the_defaults() {
    if std::env::var("FASTGRASP_WRITE_DEPLOY_TOML").is_ok() {
        let text = toml::to_string_pretty(&DeployConfig::default()).unwrap();
        std::fs::write(
            PATH,
            format!(
                "# FastGrasp deployment defaults (units in crates/fastgrasp-deploy/src/config.rs,\n# docs/deploy.md). Generated from DeployConfig::default(); a test keeps them equal.\n\n{text}"
            ),
        )
        .unwrap();
    }
    let cfg = DeployConfig::from_toml_file(std::path::Path::new(PATH)).unwrap();
    assert_eq!(cfg, DeployConfig::default());
}

#[test]
fn unknown_keys_are_named() {
    let e = DeployConfig::from_toml_str("[topics]\nbase_command = \"/x\"\n").unwrap_err();
    assert!(e.to_string().contains("base_command"), "{e}");
}
