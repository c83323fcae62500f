//! The scripted controllers by name (`fastgrasp eval --controller NAME`, `tables` rows): one
//! place that turns a name and optional parameter files into a [`ControllerFactory`].

use std::path::Path;

use fastgrasp_core::Error;

use crate::burgess::{BurgessFactory, BurgessParams};
use crate::controller::ControllerFactory;
use crate::reach_follower::{ReachFollowerFactory, ReachFollowerParams};
use crate::simple::{RandomFactory, ZeroFactory};

/// The names [`scripted_factory`] accepts.
pub const SCRIPTED_CONTROLLERS: [&str; 4] = ["burgess", "reach-follower", "zero", "random"];

/// Read a parameter TOML (every key optional, unknown keys refused) and check it; the error
/// names the file and the key.
fn read_params<T>(
    path: &Path,
    parse: impl Fn(&str) -> fastgrasp_core::Result<T>,
    validate: impl Fn(&T) -> fastgrasp_core::Result<()>,
) -> fastgrasp_core::Result<T> {
    let s = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let input = |e: Error| Error::Input {
        path: path.to_path_buf(),
        msg: e.to_string(),
    };
    let p = parse(&s).map_err(input)?;
    validate(&p).map_err(input)?;
    Ok(p)
}

/// The Burgess parameters of `path` (default: `BurgessParams::default()`).
pub fn burgess_params(path: Option<&Path>) -> fastgrasp_core::Result<BurgessParams> {
    path.map_or(Ok(BurgessParams::default()), |p| {
        read_params(p, BurgessParams::from_toml_str, BurgessParams::validate)
    })
}

/// The reach-follower parameters of `path` (default: `ReachFollowerParams::default()`).
pub fn follower_params(path: Option<&Path>) -> fastgrasp_core::Result<ReachFollowerParams> {
    path.map_or(Ok(ReachFollowerParams::default()), |p| {
        read_params(
            p,
            ReachFollowerParams::from_toml_str,
            ReachFollowerParams::validate,
        )
    })
}

/// The factory of the scripted controller `name` ([`SCRIPTED_CONTROLLERS`]): `burgess` (the
/// Table I point-target baseline, with `burgess`), `reach-follower` (follows g's whole-body
/// reach solution, with `follower`; give it reachable guidance), `zero`, `random`.
pub fn scripted_factory(
    name: &str,
    burgess: BurgessParams,
    follower: ReachFollowerParams,
) -> fastgrasp_core::Result<Box<dyn ControllerFactory>> {
    Ok(match name {
        "burgess" => Box::new(BurgessFactory { params: burgess }),
        "reach-follower" => Box::new(ReachFollowerFactory { params: follower }),
        "zero" => Box::new(ZeroFactory),
        "random" => Box::new(RandomFactory),
        other => {
            return Err(Error::config(
                "controller",
                format!(
                    "unknown controller `{other}`: use {}",
                    SCRIPTED_CONTROLLERS.join(", ")
                ),
            ));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_name_builds_and_others_are_refused_by_name() {
        for n in SCRIPTED_CONTROLLERS {
            let f = scripted_factory(n, Default::default(), Default::default()).unwrap();
            assert_eq!(f.name(), n);
        }
        let e = scripted_factory("burges", Default::default(), Default::default())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("burges") && e.contains("reach-follower"), "{e}");
    }

    #[test]
    fn a_parameter_file_is_read_and_its_bad_key_named() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        let ok = d.join("ok.toml");
        std::fs::write(&ok, "slow_fraction = 0.05\n").unwrap();
        assert_eq!(follower_params(Some(&ok)).unwrap().slow_fraction, 0.05);
        let bad = d.join("bad.toml");
        std::fs::write(&bad, "slow_fraction = 2.0\n").unwrap();
        let e = follower_params(Some(&bad)).unwrap_err().to_string();
        assert!(e.contains("bad.toml") && e.contains("slow_fraction"), "{e}");
        // The reach check poses the hand the follower comes in with: derived, not set.
        let pre = d.join("preshape.toml");
        std::fs::write(&pre, "[reach]\npregrasp_hand_fraction = 0.8\n").unwrap();
        let e = follower_params(Some(&pre)).unwrap_err().to_string();
        assert!(e.contains("preshape_fraction"), "{e}");
        std::fs::write(&pre, "preshape_fraction = 0.8\n[reach]\nstarts = 4\n").unwrap();
        let r = follower_params(Some(&pre)).unwrap().reach_params();
        assert_eq!(
            (r.pregrasp_hand_fraction, r.descent_checks, r.starts),
            (0.8, 4, 4)
        );
        let e = burgess_params(Some(&d.join("missing.toml")))
            .unwrap_err()
            .to_string();
        assert!(e.contains("missing.toml"), "{e}");
    }
}
