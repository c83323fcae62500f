//! Import manifest (`objects import --manifest FILE.toml`): per-object difficulty, split, mass
//! or density and scale for a folder of meshes, keyed by object id (the file stem).
//!
//! ```toml
//! [objects.024_bowl]
//! difficulty = "hard"      # "easy" | "hard"; default: by geometric complexity
//! mass_kg = 0.147          # or density_kg_m3 = 650; default: the import's --density
//! split = "train"          # "train" | "test"; default: test
//! scale = 1.0              # factor to metres; default: the import's --scale
//! max_hulls = 32           # collision parts; default: the import's --max-hulls
//! resolution = 128         # VHACD voxels; default: the import's --resolution
//! ```

use std::collections::BTreeMap;
use std::path::Path;

use fastgrasp_core::{Difficulty, Split};

use crate::error::ObjectError;
use crate::import::{ImportConfig, ScaleMode};

/// One object's settings; every field is optional and overrides the import's default.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectEntry {
    pub difficulty: Option<Difficulty>,
    pub split: Option<Split>,
    /// Object mass (kg).
    pub mass_kg: Option<f64>,
    /// Density (kg/m³); ignored when `mass_kg` is given.
    pub density_kg_m3: Option<f64>,
    /// Factor from file units to metres.
    pub scale: Option<f64>,
    /// Most convex collision parts (1..=256).
    pub max_hulls: Option<u32>,
    /// VHACD voxel resolution (16..=512).
    pub resolution: Option<u32>,
}

/// A parsed manifest: object id -> entry.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportManifest {
    #[serde(default)]
    pub objects: BTreeMap<String, ObjectEntry>,
}

impl ImportManifest {
    /// Read and check a manifest file; errors name the file, the object and the fix.
    pub fn load(path: &Path) -> Result<ImportManifest, ObjectError> {
        let text = std::fs::read_to_string(path).map_err(|e| ObjectError::io(path, e))?;
        let m: ImportManifest = toml::from_str(&text).map_err(|e| {
            ObjectError::import(
                path,
                format!("not a valid import manifest ({e}); see docs/objects.md § Manifest"),
            )
        })?;
        m.check()
            .map_err(|e| ObjectError::import(path, e.to_string()))?;
        Ok(m)
    }

    /// Range checks of every entry; the error ([`ObjectError::Config`]) names the key.
    pub fn check(&self) -> Result<(), ObjectError> {
        let bad = |key: String, msg: String| ObjectError::Config { key, msg };
        for (id, e) in &self.objects {
            for (key, v) in [
                ("mass_kg", e.mass_kg),
                ("density_kg_m3", e.density_kg_m3),
                ("scale", e.scale),
            ] {
                if let Some(v) = v
                    && !(v.is_finite() && v > 0.0)
                {
                    return Err(bad(
                        format!("objects.{id}.{key}"),
                        format!("{v}: must be a finite number > 0"),
                    ));
                }
            }
            if let Some(h) = e.max_hulls
                && !(1..=256).contains(&h)
            {
                return Err(bad(
                    format!("objects.{id}.max_hulls"),
                    format!("{h}: must lie in 1..=256"),
                ));
            }
            if let Some(r) = e.resolution
                && !(16..=512).contains(&r)
            {
                return Err(bad(
                    format!("objects.{id}.resolution"),
                    format!("{r}: must lie in 16..=512"),
                ));
            }
        }
        Ok(())
    }

    /// The import settings of object `id`: `base` with this manifest's entry applied.
    pub fn config_for(&self, id: &str, base: &ImportConfig) -> ImportConfig {
        let mut c = base.clone();
        if let Some(e) = self.objects.get(id) {
            if e.difficulty.is_some() {
                c.difficulty = e.difficulty;
            }
            if let Some(s) = e.split {
                c.split = s;
            }
            if let Some(d) = e.density_kg_m3 {
                c.density_kg_m3 = d;
            }
            if e.mass_kg.is_some() {
                c.mass_kg = e.mass_kg;
            }
            if let Some(f) = e.scale {
                c.scale = ScaleMode::Factor(f);
            }
            if let Some(h) = e.max_hulls {
                c.decomposition.max_hulls = h;
            }
            if let Some(r) = e.resolution {
                c.decomposition.resolution = r;
            }
        }
        c
    }

    /// Manifest ids that name no file of the folder (a typo would silently do nothing).
    pub fn unknown_ids<'a>(&'a self, ids: &[String]) -> Vec<&'a str> {
        self.objects
            .keys()
            .filter(|k| !ids.contains(k))
            .map(|k| k.as_str())
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_override_the_defaults_and_bad_values_are_named() {
        let m: ImportManifest = toml::from_str(
            "[objects.bowl]\ndifficulty = \"easy\"\nmass_kg = 0.147\n[objects.cup]\nsplit = \"train\"\nscale = 0.001\n",
        )
        .unwrap();
        m.check().unwrap();
        let base = ImportConfig::default();
        let bowl = m.config_for("bowl", &base);
        assert_eq!(bowl.difficulty, Some(Difficulty::Easy));
        assert_eq!(bowl.mass_kg, Some(0.147));
        let cup = m.config_for("cup", &base);
        assert_eq!(cup.split, Split::Train);
        assert_eq!(cup.scale, ScaleMode::Factor(0.001));
        assert_eq!(m.config_for("other", &base), base);
        assert_eq!(m.unknown_ids(&["bowl".into()]), vec!["cup"]);
        let bad: ImportManifest = toml::from_str("[objects.x]\nmass_kg = -1.0\n").unwrap();
        assert!(
            bad.check()
                .unwrap_err()
                .to_string()
                .contains("objects.x.mass_kg")
        );
        let bad: ImportManifest = toml::from_str("[objects.x]\nmax_hulls = 0\n").unwrap();
        assert!(
            bad.check()
                .unwrap_err()
                .to_string()
                .contains("objects.x.max_hulls")
        );
        let hulls: ImportManifest =
            toml::from_str("[objects.x]\nmax_hulls = 32\nresolution = 128\n").unwrap();
        let c = hulls.config_for("x", &base);
        assert_eq!(
            (c.decomposition.max_hulls, c.decomposition.resolution),
            (32, 128)
        );
        assert!(toml::from_str::<ImportManifest>("[objects.x]\nmas_kg = 1.0\n").is_err());
    }
}
