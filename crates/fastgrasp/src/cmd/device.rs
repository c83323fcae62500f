//! The burn device the binary runs its networks on (`--device`): the one place a backend is
//! chosen. `cpu` (burn's `flex` backend) is always built; `cuda[:N]` and `wgpu` exist only in
//! a binary built with `--features cuda` / `--features wgpu` (they compile out by default).
//! PPO is not on this list: its update and inference run on the hand-derived CPU kernels of
//! `fastgrasp_rl::flat_mlp`, so a GPU would only hold its weights.

use anyhow::{Result, bail};
use burn::tensor::Device;

/// The device named by `spec` (`cpu`, `cuda`, `cuda:N`, `wgpu`), or an error that says which
/// names this binary knows and which feature builds the missing one.
pub fn burn_device(spec: &str) -> Result<Device> {
    let s = spec.trim().to_ascii_lowercase();
    let (kind, index) = match s.split_once(':') {
        Some((k, i)) => {
            let Ok(n) = i.parse::<usize>() else {
                bail!("--device {spec}: the index after ':' must be a GPU number, e.g. cuda:0");
            };
            (k.to_string(), Some(n))
        }
        None => (s.clone(), None),
    };
    match (kind.as_str(), index) {
        ("cpu" | "flex", None) => Ok(Device::flex()),
        ("cuda", i) => cuda(spec, i.unwrap_or(0)),
        ("wgpu", None) => wgpu(spec),
        _ => bail!(
            "--device {spec}: unknown device; use cpu, cuda[:N] (built with --features cuda) or wgpu (built with --features wgpu)"
        ),
    }
}

#[cfg(feature = "cuda")]
fn cuda(_spec: &str, index: usize) -> Result<Device> {
    Ok(Device::cuda(index))
}

#[cfg(not(feature = "cuda"))]
fn cuda(spec: &str, _index: usize) -> Result<Device> {
    bail!(
        "--device {spec}: this binary was built without CUDA; rebuild with `cargo build --release -p fastgrasp --features cuda`, or use --device cpu"
    )
}

#[cfg(feature = "wgpu")]
fn wgpu(_spec: &str) -> Result<Device> {
    Ok(Device::wgpu(Default::default()))
}

#[cfg(not(feature = "wgpu"))]
fn wgpu(spec: &str) -> Result<Device> {
    bail!(
        "--device {spec}: this binary was built without wgpu; rebuild with `cargo build --release -p fastgrasp --features wgpu`, or use --device cpu"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_is_always_there_and_unknown_or_missing_devices_are_named() {
        assert!(burn_device("cpu").is_ok() && burn_device(" CPU ").is_ok());
        let e = burn_device("tpu").unwrap_err().to_string();
        assert!(e.contains("--device tpu") && e.contains("cpu"), "{e}");
        let e = burn_device("cuda:x").unwrap_err().to_string();
        assert!(e.contains("cuda:0"), "{e}");
        #[cfg(not(feature = "cuda"))]
        {
            let e = burn_device("cuda:1").unwrap_err().to_string();
            assert!(e.contains("--features cuda"), "{e}");
        }
        #[cfg(not(feature = "wgpu"))]
        {
            let e = burn_device("wgpu").unwrap_err().to_string();
            assert!(e.contains("--features wgpu"), "{e}");
        }
    }
}
