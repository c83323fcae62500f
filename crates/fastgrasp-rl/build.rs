//! Tests link MuJoCo through fastgrasp-tasks: embed its rpath.
fn main() {
    fastgrasp_build::emit_mujoco_rpath();
}
