//! On-disk cache of convex decompositions: the parts of a mesh are computed once per
//! (repaired, scaled mesh, decomposition settings) and read back on the next import of the same
//! file, so re-importing a set costs the parse and the repair only.

use std::path::{Path, PathBuf};

use crate::decompose::DecompositionConfig;
use crate::mesh::Mesh;

/// Version of the cached layout and of the decomposition code; bump it when either changes
/// so that old entries are not read.
const CACHE_VERSION: u64 = 2;

/// One convex part: vertices (m) and triangles.
type Part = (Vec<[f64; 3]>, Vec<[u32; 3]>);

#[derive(serde::Serialize, serde::Deserialize)]
struct Entry {
    version: u64,
    key: String,
    parts: Vec<Part>,
}

/// FNV-1a (64 bit) over bytes: stable across builds and platforms, unlike std's hasher.
fn fnv1a(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= *b as u64;
        *h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// The cache key of `mesh` (vertex bits and faces) decomposed with `cfg`, as 16 hex digits.
pub fn cache_key(mesh: &Mesh, cfg: &DecompositionConfig) -> String {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    fnv1a(&mut h, &CACHE_VERSION.to_le_bytes());
    for v in &mesh.vertices {
        for x in v {
            fnv1a(&mut h, &x.to_bits().to_le_bytes());
        }
    }
    for f in &mesh.faces {
        for i in f {
            fnv1a(&mut h, &i.to_le_bytes());
        }
    }
    fnv1a(&mut h, &cfg.resolution.to_le_bytes());
    fnv1a(&mut h, &cfg.max_hulls.to_le_bytes());
    fnv1a(&mut h, &cfg.concavity.to_bits().to_le_bytes());
    fnv1a(&mut h, &cfg.convex_tolerance.to_bits().to_le_bytes());
    // The surface-patch rule (version 2): its settings choose between two decompositions.
    let sh = &cfg.shell;
    for x in [
        sh.max_solidity,
        sh.normal_weight,
        sh.compactness,
        sh.max_uncovered_fraction,
        sh.accept_ratio,
    ] {
        fnv1a(&mut h, &x.to_bits().to_le_bytes());
    }
    for n in [sh.seeds, sh.iterations, sh.plane_rounds, sh.cells] {
        fnv1a(&mut h, &(n as u64).to_le_bytes());
    }
    format!("{h:016x}")
}

fn entry_path(dir: &Path, key: &str) -> PathBuf {
    dir.join(format!("parts-{key}.json"))
}

/// The cached parts under `key`, if a readable entry of this version holds them (a damaged
/// or foreign file is ignored: the parts are then computed again and the entry rewritten).
pub fn load(dir: &Path, key: &str) -> Option<Vec<Mesh>> {
    let text = std::fs::read_to_string(entry_path(dir, key)).ok()?;
    let e: Entry = serde_json::from_str(&text).ok()?;
    if e.version != CACHE_VERSION || e.key != key || e.parts.is_empty() {
        return None;
    }
    let parts: Vec<Mesh> = e.parts.into_iter().map(|(v, f)| Mesh::new(v, f)).collect();
    parts.iter().all(|p| p.validate().is_ok()).then_some(parts)
}

/// Store `parts` under `key` (written to a temporary file and renamed, so a killed import
/// never leaves a half-written entry). Errors are returned for the caller to report; the
/// import itself does not depend on the cache.
pub fn store(dir: &Path, key: &str, parts: &[Mesh]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let e = Entry {
        version: CACHE_VERSION,
        key: key.into(),
        parts: parts
            .iter()
            .map(|p| (p.vertices.clone(), p.faces.clone()))
            .collect(),
    };
    let path = entry_path(dir, key);
    let text = serde_json::to_string(&e).expect("entry serialises");
    fastgrasp_core::write_atomic(&path, text.as_bytes()).map_err(|e| match e {
        fastgrasp_core::Error::Io { source, .. } => source,
        other => std::io::Error::other(other.to_string()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tessellate::box_mesh;

    #[test]
    fn parts_round_trip_and_the_key_follows_mesh_and_settings() {
        let dir = tempfile::tempdir().unwrap();
        let m = box_mesh([0.02; 3]);
        let cfg = DecompositionConfig::default();
        let key = cache_key(&m, &cfg);
        assert!(load(dir.path(), &key).is_none());
        store(dir.path(), &key, std::slice::from_ref(&m)).unwrap();
        assert_eq!(load(dir.path(), &key).unwrap(), vec![m.clone()]);
        let other = DecompositionConfig {
            max_hulls: 8,
            ..cfg
        };
        assert_ne!(cache_key(&m, &other), key);
        let mut moved = m.clone();
        moved.translate([1e-6, 0.0, 0.0]);
        assert_ne!(cache_key(&moved, &cfg), key);
        // A damaged entry is ignored, not an error.
        std::fs::write(entry_path(dir.path(), &key), "{ not json").unwrap();
        assert!(load(dir.path(), &key).is_none());
    }
}
