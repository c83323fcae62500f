//! The closing-path check over the table (`[surface] closing_path_checks`): a curled top-down
//! grasp whose hand clears the table at g sweeps its fingertips lower on the way from the
//! follower's half-curled pre-shape, and the check measures that depth; off (0 checks) it
//! measures nothing, and a bad setting is refused by name.

use fastgrasp_synth::SynthConfig;
use fastgrasp_synth::energy::{closing_path_depth, support_depth};
use fastgrasp_synth::hand::HandModel;
use nalgebra::{Matrix3, Vector3};

/// A power curl: every finger's MCP, PIP and DIP at 1.4 rad, the thumb opposed and flexed.
const CURLED: [f64; 16] = [
    1.4, 0.0, 1.4, 1.4, 1.4, 0.0, 1.4, 1.4, 1.4, 0.0, 1.4, 1.4, 1.4, 0.6, 1.0, 1.0,
];

#[test]
fn a_curled_grasp_that_clears_the_table_at_g_reaches_it_while_closing() {
    let mut hand = HandModel::new().unwrap();
    // Top-down: the palm frame's z (away from the grasp side) up, so the fingers curl down.
    let (r, t) = (Matrix3::identity(), Vector3::zeros());
    let at_g = hand.shape(&CURLED);
    // The table 1 mm under the hand's lowest point at g: g itself clears it.
    let mut pts = Vec::new();
    hand.sample_points(&at_g, &mut pts);
    let lowest = pts.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    let z0 = lowest - 0.001;
    assert_eq!(support_depth(&hand, &at_g, &r, &t, z0), 0.0);
    // Half-curled (the reach follower's pre-shape) up to g: the fingertips pass lower.
    let depth = closing_path_depth(&mut hand, &CURLED, &r, &t, z0, 0.5, 4);
    println!(
        "closing path from 0.5 × g: {:.1} mm below the table",
        depth * 1e3
    );
    assert!(
        depth > 0.01,
        "the half-curled fingers should reach > 10 mm below a table that g clears, got {:.1} mm",
        depth * 1e3
    );
    // Off: nothing checked, nothing measured.
    assert_eq!(
        closing_path_depth(&mut hand, &CURLED, &r, &t, z0, 0.5, 0),
        0.0
    );
    // Starting at g itself checks g only, which clears the table.
    assert_eq!(
        closing_path_depth(&mut hand, &CURLED, &r, &t, z0, 1.0, 4),
        0.0
    );
}

#[test]
fn closing_path_settings_out_of_range_are_refused_by_name() {
    for (toml, key) in [
        (
            "[surface]\nclosing_path_checks = 65\n",
            "surface.closing_path_checks",
        ),
        (
            "[surface]\nclosing_path_start = 1.5\n",
            "surface.closing_path_start",
        ),
        (
            "[surface]\nclosing_path_start = nan\n",
            "surface.closing_path_start",
        ),
    ] {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("synth.toml");
        std::fs::write(&p, toml).unwrap();
        let e = SynthConfig::from_toml_file(&p)
            .and_then(|c| c.validate().map(|_| c))
            .expect_err(toml)
            .to_string();
        assert!(e.contains(key), "{toml}: {e}");
    }
    // The default is off and leaves the recorded run config as it was before the key existed.
    let c = SynthConfig::default();
    assert_eq!(c.surface.closing_path_checks, 0);
    let j = serde_json::to_value(&c).unwrap();
    assert!(j["surface"].get("closing_path_checks").is_none(), "{j}");
    assert!(j["surface"].get("closing_path_start").is_none(), "{j}");
}
