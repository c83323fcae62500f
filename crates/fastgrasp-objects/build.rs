//! Embeds the MuJoCo runtime folder as an rpath for this crate's tests and benches.

fn main() {
    fastgrasp_build::emit_mujoco_rpath();
}
