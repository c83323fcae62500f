//! Feature `rerun`: a short episode written as a `.rrd` file starts with rerun's RRD magic
//! bytes, decodes with rerun's own decoder, and holds every documented entity on the
//! `sim_time` timeline; an existing file is kept unless forced.

#![cfg(feature = "rerun")]

mod common;

use fastgrasp_eval::CloudKind;
use fastgrasp_eval::simple::ZeroFactory;
use fastgrasp_record::{RRD_MAGIC, inspect_rrd, record_trial, write_rrd};

#[test]
fn short_episode_writes_a_decodable_rrd() {
    let bank = common::primitives();
    let zero = ZeroFactory;
    let r = common::runner(
        common::env_config(Some(0.4)),
        bank,
        common::heuristic(),
        &zero,
        CloudKind::Full,
    );
    let p = common::pipeline(CloudKind::Full);
    let ep = record_trial(&r, 0, Some(&p)).unwrap();
    assert!(ep.steps() >= 2, "{} steps", ep.steps());
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("sub/trial0.rrd");
    let info = write_rrd(&ep, &out, false).unwrap();
    assert!(out.is_file());
    assert!(!d.path().join("sub/trial0.rrd.partial").exists());
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(info.bytes, bytes.len() as u64);
    assert!(bytes.len() > 20_000, "{} bytes", bytes.len());
    assert_eq!(&bytes[..4], &RRD_MAGIC);
    assert_eq!(&RRD_MAGIC, b"RRF2");
    assert_eq!(info.frames, ep.frames.len());

    let s = inspect_rrd(&out).unwrap();
    assert!(s.chunks > 0 && s.rows > 0, "{s:?}");
    for e in [
        "/world/robot/base",
        "/world/robot/palm",
        "/world/scene/table",
        "/world/object",
        "/world/object/mesh",
        "/world/cloud",
        "/world/candidates",
        "/world/candidates/approach",
        "/world/candidates/chosen",
        "/world/guidance",
        "/world/paths/palm",
        "/tactile/palm",
        "/tactile/th_ds",
        "/reward/total",
        "/state/base_speed",
        "/episode",
    ] {
        assert!(s.entities.contains(e), "entity {e} in {:?}", s.entities);
    }
    for t in &ep.term_names {
        assert!(s.entities.contains(&format!("/reward/{t}")), "reward/{t}");
    }
    let end = ep.steps() as f64 * ep.policy_dt;
    assert!(
        (s.max_time_s - end).abs() < 1e-6,
        "{} vs {end}",
        s.max_time_s
    );

    // An existing file is kept unless forced.
    let e = write_rrd(&ep, &out, false).unwrap_err().to_string();
    assert!(e.contains("--force"), "{e}");
    assert_eq!(std::fs::read(&out).unwrap().len(), bytes.len());
    write_rrd(&ep, &out, true).unwrap();
    inspect_rrd(&out).unwrap();
}

#[test]
fn inspect_refuses_a_file_that_is_not_rrd() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("x.rrd");
    std::fs::write(&f, b"not a recording at all").unwrap();
    let e = inspect_rrd(&f).unwrap_err().to_string();
    assert!(e.contains("not an RRD file"), "{e}");
}
