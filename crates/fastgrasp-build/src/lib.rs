//! Build-script helper shared by every crate whose tests, benches or binaries link MuJoCo.
//!
//! mujoco-rs links `libmujoco.so` dynamically from `MUJOCO_DYNAMIC_LINK_DIR` (set by
//! `.cargo/config.toml` to this checkout's `.mujoco/lib`, filled by `scripts/setup-mujoco.sh`).
//! A `cargo:rustc-link-arg` only reaches the artefacts of the package whose build script
//! prints it, so each such crate calls [`emit_mujoco_rpath`] from its `build.rs`.

use std::path::Path;

/// Print the cargo directives that embed the MuJoCo runtime folder as an rpath.
///
/// Prints a clear build error when the runtime is missing, naming the fix.
pub fn emit_mujoco_rpath() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") else {
        println!(
            "cargo::error=MUJOCO_DYNAMIC_LINK_DIR is not set; build through the repository \
             (its .cargo/config.toml sets it) after running scripts/setup-mujoco.sh"
        );
        return;
    };
    if !Path::new(&dir).join("libmujoco.so").exists() {
        println!(
            "cargo::error=MuJoCo runtime not found in {dir}; run scripts/setup-mujoco.sh \
             (it fetches libmujoco.so.3.17.0 from the mujoco==3.17.0 PyPI wheel)"
        );
        return;
    }
    println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
}
