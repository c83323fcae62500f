//! `configs/env.toml` lists every env parameter with its default value; it must parse and
//! equal `EnvConfig::default()` (so the documented file never drifts from the code), and bad
//! configs must fail with an error naming the key.

use fastgrasp_env::EnvConfig;

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/env.toml");

#[test]
fn shipped_env_toml_equals_the_defaults() {
    if std::env::var("FASTGRASP_WRITE_ENV_TOML").is_ok() {
        let text = toml::to_string_pretty(&EnvConfig::default()).unwrap();
        std::fs::write(PATH, format!("# FastGrasp env defaults (units in crates/fastgrasp-env/src/config.rs, rewards.rs,\n# randomization.rs). Generated from EnvConfig::default(); a test keeps them equal.\n\n{text}")).unwrap();
    }
    let cfg = EnvConfig::from_toml_file(std::path::Path::new(PATH)).unwrap();
    assert_eq!(cfg, EnvConfig::default());
}

#[test]
fn legacy_robot_toml_is_the_defaults_with_the_pre_fix_arm() {
    let path = std::path::Path::new(PATH).with_file_name("env-legacy-robot.toml");
    let cfg = EnvConfig::from_toml_file(&path).unwrap();
    let mut want = EnvConfig::default();
    want.robot.joint4_lock = fastgrasp_sim::Joint4Lock::LegacyTilted;
    want.robot.arm_home[4] = std::f64::consts::PI;
    want.robot.arm_action_half_range = [1.5, 1.2, 1.5, 1.5, 1.5];
    // The arm action noise as every run before the fix drew it (a share of the half-range).
    want.randomization.arm_noise_units = fastgrasp_env::randomization::ArmNoiseUnits::Normalized;
    assert_eq!(cfg, want);
    assert_eq!(cfg.robot.q4(), -std::f64::consts::FRAC_PI_2);
}

#[test]
fn nan_arm_home_is_refused_with_its_key() {
    let e = EnvConfig::from_toml_str("[robot]\narm_home = [3.14, nan, -1.6, 0.0, 1.9]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("robot.arm_home"), "{e}");
}

#[test]
fn bad_configs_name_the_key() {
    let e = EnvConfig::from_toml_str("[robot]\nmax_forward_speed = -1.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("robot.max_forward_speed"), "{e}");
    let e = EnvConfig::from_toml_str("[scene]\nobject_x = [1.0, 2.0]\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("2.0 m"), "{e}");
    let e = EnvConfig::from_toml_str("[robot]\nmax_fwd = 1.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_fwd"), "{e}");
    let e = EnvConfig::from_toml_str("[rewards.weights]\ntactile = nan\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("rewards.weights.tactile"), "{e}");
}
