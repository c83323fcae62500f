fn main() {
    fastgrasp_build::emit_mujoco_rpath();
}
