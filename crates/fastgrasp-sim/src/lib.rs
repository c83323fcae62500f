//! FastGrasp simulation layer over MuJoCo (mujoco-rs 7 / MuJoCo 3.17).
pub use mujoco_rs;
