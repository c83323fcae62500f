//! Which object point cloud a method sees: the full surface or the wrist camera's partial
//! view (paper Table I's column groups). One enum for the grasp pipeline, the CVAE's training
//! augmentation, the evaluation harness and the CLI's `--pc` flags.

use serde::{Deserialize, Serialize};

/// Full surface cloud or single-view (D435i) partial cloud; TOML/JSON `"full"` / `"partial"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum CloudKind {
    /// The whole object surface.
    #[default]
    Full,
    /// The side visible from the wrist camera.
    Partial,
}

impl CloudKind {
    /// Parse `"full"` / `"partial"` (the CLI's `--pc`); the error names both.
    pub fn parse(s: &str) -> crate::Result<Self> {
        match s {
            "full" => Ok(CloudKind::Full),
            "partial" => Ok(CloudKind::Partial),
            other => Err(crate::Error::config(
                "point cloud",
                format!("unknown `{other}`: use full or partial"),
            )),
        }
    }

    /// `"full"` / `"partial"`.
    pub fn as_str(self) -> &'static str {
        match self {
            CloudKind::Full => "full",
            CloudKind::Partial => "partial",
        }
    }
}

impl std::fmt::Display for CloudKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_parse_and_serde() {
        for k in [CloudKind::Full, CloudKind::Partial] {
            assert_eq!(CloudKind::parse(k.as_str()).unwrap(), k);
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(json, format!("\"{k}\""));
            assert_eq!(serde_json::from_str::<CloudKind>(&json).unwrap(), k);
        }
        let e = CloudKind::parse("depth").unwrap_err().to_string();
        assert!(e.contains("full") && e.contains("partial"), "{e}");
        assert_eq!(CloudKind::default(), CloudKind::Full);
    }
}
