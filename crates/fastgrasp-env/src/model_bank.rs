//! One compiled scene model per object, shared by every env that uses that object
//! (compiled lazily and once, thread-safe).

use std::sync::{Arc, OnceLock};

use fastgrasp_core::{Error, ObjectModel, Result};
use fastgrasp_sim::mujoco_rs::prelude::*;
use fastgrasp_sim::{RobotLayout, TableGeometry, scene_xml_with_q4};

/// A compiled scene (robot + table + one object) and its resolved layout.
pub struct CompiledScene {
    pub model: MjModel,
    pub layout: RobotLayout,
}

impl CompiledScene {
    /// Compile the scene of `object` on `table` with joint 4 locked at `q4` (rad).
    pub fn compile(object: &ObjectModel, table: &TableGeometry, q4: f64) -> Result<Self> {
        let model_err = |msg: String| Error::Model {
            name: object.id.clone(),
            msg,
        };
        let xml = scene_xml_with_q4(object, table, q4).map_err(|e| model_err(e.to_string()))?;
        let model = MjModel::from_xml_string(&xml)
            .map_err(|e| model_err(format!("object `{}`: {e:?}", object.id)))?;
        let layout = RobotLayout::new(&model).map_err(|e| model_err(e.to_string()))?;
        Ok(CompiledScene { model, layout })
    }
}

/// The object set and its lazily compiled scenes.
pub struct ModelBank {
    objects: Vec<ObjectModel>,
    table: TableGeometry,
    /// The locked joint-4 angle every scene is compiled with (rad).
    q4: f64,
    scenes: Vec<OnceLock<std::result::Result<Arc<CompiledScene>, String>>>,
}

impl ModelBank {
    /// A bank over `objects` with the default robot (joint 4 locked as
    /// `RobotConfig::default()` says); nothing is compiled yet. Errors on an empty set.
    pub fn new(objects: Vec<ObjectModel>, table: TableGeometry) -> Result<Self> {
        Self::with_q4(objects, table, crate::RobotConfig::default().q4())
    }

    /// A bank whose robot is the one `robot` describes (its joint-4 lock); the env checks at
    /// reset that its config and its bank agree.
    pub fn for_robot(
        objects: Vec<ObjectModel>,
        table: TableGeometry,
        robot: &crate::RobotConfig,
    ) -> Result<Self> {
        Self::with_q4(objects, table, robot.q4())
    }

    /// A bank with joint 4 locked at `q4` (rad).
    pub fn with_q4(objects: Vec<ObjectModel>, table: TableGeometry, q4: f64) -> Result<Self> {
        if !q4.is_finite() {
            return Err(Error::config("robot.joint4_lock", format!("q4 = {q4} rad")));
        }
        if objects.is_empty() {
            return Err(Error::config(
                "objects",
                "the object set is empty; generate one with `fastgrasp objects generate` or use the primitives",
            ));
        }
        for o in &objects {
            fastgrasp_sim::robot_mjcf::validate_object(o)?;
        }
        let scenes = (0..objects.len()).map(|_| OnceLock::new()).collect();
        Ok(ModelBank {
            objects,
            table,
            q4,
            scenes,
        })
    }

    pub fn len(&self) -> usize {
        self.objects.len()
    }
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty()
    }
    pub fn object(&self, i: usize) -> &ObjectModel {
        &self.objects[i]
    }
    pub fn objects(&self) -> &[ObjectModel] {
        &self.objects
    }
    pub fn table(&self) -> &TableGeometry {
        &self.table
    }
    /// The locked joint-4 angle of every scene (rad).
    pub fn q4(&self) -> f64 {
        self.q4
    }

    /// The compiled scene of object `i` (compiled on first use).
    pub fn scene(&self, i: usize) -> Result<Arc<CompiledScene>> {
        let r = self.scenes[i].get_or_init(|| {
            CompiledScene::compile(&self.objects[i], &self.table, self.q4)
                .map(Arc::new)
                .map_err(|e| match e {
                    Error::Model { msg, .. } => msg,
                    other => other.to_string(),
                })
        });
        r.clone().map_err(|msg| Error::Model {
            name: self.objects[i].id.clone(),
            msg,
        })
    }

    /// Compile every scene now (e.g. before timing), in parallel.
    pub fn compile_all(&self) -> Result<()> {
        use rayon::prelude::*;
        (0..self.len())
            .into_par_iter()
            .try_for_each(|i| self.scene(i).map(|_| ()))
    }
}
