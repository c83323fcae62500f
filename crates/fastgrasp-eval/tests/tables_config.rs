//! The shipped `configs/tables.toml` parses into the table runner's config and names only
//! controllers (or training presets, or learned-policy checkpoints) and paper rows that exist.

use fastgrasp_eval::table_runner::{PAPER_TABLE1, TablesConfig};

#[test]
fn shipped_tables_config_parses_and_names_known_rows() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/tables.toml");
    let text = std::fs::read_to_string(path).expect("configs/tables.toml");
    let cfg = TablesConfig::from_toml_str(&text).expect("valid tables config");
    assert_eq!(cfg.table1.objects, "test");
    assert!(
        !cfg.table1.rows.is_empty(),
        "Table I lists at least one method"
    );
    for r in &cfg.table1.rows {
        assert!(
            r.ckpt.is_some()
                || r.preset.is_some()
                || ["burgess", "zero", "random"].contains(&r.controller.as_str()),
            "row {}: neither a preset, a checkpoint nor a known controller ({})",
            r.method,
            r.controller
        );
        if let Some(k) = &r.paper {
            assert!(
                PAPER_TABLE1.iter().any(|p| p.0 == k),
                "unknown paper row {k}"
            );
        }
    }
}
