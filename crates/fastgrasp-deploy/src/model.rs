//! What the runtime knows about the robot: joint ranges (the robot model's, the same numbers
//! the policy's action mapping and the simulator use), the action mapping config and the
//! observation switches the policy was trained with.

use fastgrasp_core::HAND_DOF;
use std::sync::Arc;

use fastgrasp_env::config::{ObservationConfig, RobotConfig};
use fastgrasp_env::{EnvConfig, ModelBank};
use fastgrasp_sim::RobotLayout;

use crate::error::{DeployError, Result};

fn model_err(source: fastgrasp_core::Error) -> DeployError {
    DeployError::Model {
        what: "robot model",
        source,
    }
}

/// The robot description the loop decodes actions and clamps with.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// Joint ranges and ids from the compiled robot model (only the ranges are used off-sim).
    pub layout: RobotLayout,
    /// Action mapping and limits (paper §III Robot Setup, §IV-D Action).
    pub robot: RobotConfig,
    /// Observation switches of the trained policy (Table II ablations).
    pub observation: ObservationConfig,
}

impl RobotModel {
    /// Compile the robot model (with a small box as the object; the robot's joints do not
    /// depend on it) and read its layout. Errors name the model.
    pub fn from_env_config(env: &EnvConfig) -> Result<Self> {
        let obj = fastgrasp_sim::primitives::probe_object();
        let bank = Arc::new(
            ModelBank::for_robot(vec![obj], Default::default(), &env.robot).map_err(model_err)?,
        );
        let scene = bank.scene(0).map_err(model_err)?;
        Ok(RobotModel {
            layout: scene.layout.clone(),
            robot: env.robot.clone(),
            observation: env.observation.clone(),
        })
    }

    /// Arm joint ranges (rad), rows [lo, hi].
    pub fn arm_range(&self) -> [[f64; 2]; 5] {
        self.layout.arm_range
    }
    /// Hand joint ranges (rad), rows [lo, hi].
    pub fn hand_range(&self) -> [[f64; 2]; HAND_DOF] {
        self.layout.hand_range
    }
    /// The initial targets: arm at home, hand open (0 clamped to the range), as the env resets.
    pub fn initial_targets(&self) -> ([f64; 5], [f64; HAND_DOF]) {
        let h = self.hand_range();
        (
            self.robot.arm_home,
            std::array::from_fn(|i| 0.0f64.clamp(h[i][0], h[i][1])),
        )
    }
}
