//! One compiled scene model per object, shared by every env that uses that object
//! (compiled lazily and once, thread-safe).

use std::sync::{Arc, OnceLock};

use fastgrasp_core::{Error, ObjectModel, Result};
use fastgrasp_sim::mujoco_rs::prelude::*;
use fastgrasp_sim::{RobotLayout, TableGeometry, scene_xml};

/// A compiled scene (robot + table + one object) and its resolved layout.
pub struct CompiledScene {
    pub model: MjModel,
    pub layout: RobotLayout,
}

/// The object set and its lazily compiled scenes.
pub struct ModelBank {
    objects: Vec<ObjectModel>,
    table: TableGeometry,
    scenes: Vec<OnceLock<std::result::Result<Arc<CompiledScene>, String>>>,
}

impl ModelBank {
    /// A bank over `objects`; nothing is compiled yet. Errors on an empty set.
    pub fn new(objects: Vec<ObjectModel>, table: TableGeometry) -> Result<Self> {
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

    /// The compiled scene of object `i` (compiled on first use).
    pub fn scene(&self, i: usize) -> Result<Arc<CompiledScene>> {
        let r = self.scenes[i].get_or_init(|| {
            let o = &self.objects[i];
            let xml = scene_xml(o, &self.table).map_err(|e| e.to_string())?;
            let model =
                MjModel::from_xml_string(&xml).map_err(|e| format!("object `{}`: {e:?}", o.id))?;
            let layout = RobotLayout::new(&model).map_err(|e| e.to_string())?;
            Ok(Arc::new(CompiledScene { model, layout }))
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
