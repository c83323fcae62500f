//! The bodies a recording draws: every robot body (the subtree of the mobile base) and the
//! table, each with its primitive geoms in the body frame, read once from the compiled MuJoCo
//! model; their world poses are read from `xpos` / `xquat` after every step.

use fastgrasp_sim::RobotLayout;
use fastgrasp_sim::mujoco_rs::prelude::*;

/// A world pose: position (m) and unit quaternion (w, x, y, z), MuJoCo's convention.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Pose {
    pub pos: [f64; 3],
    pub quat: [f64; 4],
}

impl Pose {
    /// Rotate `v` (body frame) into the world frame.
    pub fn rotate(&self, v: [f64; 3]) -> [f64; 3] {
        let [w, x, y, z] = self.quat;
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        (q * nalgebra::Vector3::from(v)).into()
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.pos
            .iter()
            .chain(self.quat.iter())
            .all(|v| v.is_finite())
    }
}

/// A geom's primitive shape (MuJoCo sizes: half extents, radii, half lengths; m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub enum Shape {
    Box {
        half: [f64; 3],
    },
    Sphere {
        radius: f64,
    },
    /// Along the geom's z axis, centred.
    Cylinder {
        radius: f64,
        half_length: f64,
    },
    /// Along the geom's z axis, centred (cap centres at ±half_length).
    Capsule {
        radius: f64,
        half_length: f64,
    },
    Ellipsoid {
        half: [f64; 3],
    },
}

/// One geom of a body, posed in the body frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GeomInfo {
    /// MuJoCo geom id.
    pub id: usize,
    pub shape: Shape,
    /// Pose in the body frame.
    pub local: Pose,
    pub rgba: [f32; 4],
}

/// Which part of the scene a drawn body belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum BodyGroup {
    /// The mobile manipulator (base, arm, hand): `world/robot/<name>`.
    Robot,
    /// The table: `world/scene/<name>`.
    Scene,
}

/// One drawn body.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BodyInfo {
    /// MuJoCo body id.
    pub id: usize,
    /// MuJoCo body name (`body<id>` when unnamed), made safe for an entity path.
    pub name: String,
    pub group: BodyGroup,
    /// Primitive geoms (meshes, planes and height fields are not drawn).
    pub geoms: Vec<GeomInfo>,
    /// Geoms of the body that are not primitives (counted, not drawn).
    pub skipped_geoms: usize,
}

impl BodyInfo {
    /// The rerun entity path of the body.
    pub fn entity_path(&self) -> String {
        match self.group {
            BodyGroup::Robot => format!("world/robot/{}", self.name),
            BodyGroup::Scene => format!("world/scene/{}", self.name),
        }
    }
}

/// The drawn bodies of a scene model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SceneBodies {
    /// Robot bodies first (in MuJoCo body order), then the table.
    pub bodies: Vec<BodyInfo>,
}

/// Keep `[A-Za-z0-9_-]`, replace anything else by `_`.
fn entity_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn shape_of(ty: MjtGeomBase, s: [f64; 3]) -> Option<Shape> {
    Some(match ty {
        MjtGeomBase::mjGEOM_BOX => Shape::Box { half: s },
        MjtGeomBase::mjGEOM_SPHERE => Shape::Sphere { radius: s[0] },
        MjtGeomBase::mjGEOM_CYLINDER => Shape::Cylinder {
            radius: s[0],
            half_length: s[1],
        },
        MjtGeomBase::mjGEOM_CAPSULE => Shape::Capsule {
            radius: s[0],
            half_length: s[1],
        },
        MjtGeomBase::mjGEOM_ELLIPSOID => Shape::Ellipsoid { half: s },
        _ => return None,
    })
}

impl SceneBodies {
    /// The robot subtree (rooted at the mobile base) and the table of a compiled scene.
    pub fn new(model: &MjModel, layout: &RobotLayout) -> Self {
        let parent = model.body_parentid();
        let nbody = parent.len();
        let in_robot = |mut b: usize| loop {
            if b == layout.body_base {
                return true;
            }
            if b == 0 {
                return false;
            }
            b = parent[b] as usize;
        };
        let mut bodies: Vec<BodyInfo> = Vec::new();
        let mut push = |b: usize, group: BodyGroup| {
            let name = model
                .id_to_name(MjtObjBase::mjOBJ_BODY, b)
                .filter(|n| !n.is_empty())
                .map(entity_safe)
                .unwrap_or_else(|| format!("body{b}"));
            bodies.push(BodyInfo {
                id: b,
                name,
                group,
                geoms: Vec::new(),
                skipped_geoms: 0,
            });
        };
        for b in 1..nbody {
            if in_robot(b) {
                push(b, BodyGroup::Robot);
            }
        }
        push(layout.body_table, BodyGroup::Scene);
        let (ty, size, pos, quat, rgba, body) = (
            model.geom_type(),
            model.geom_size(),
            model.geom_pos(),
            model.geom_quat(),
            model.geom_rgba(),
            model.geom_bodyid(),
        );
        for g in 0..ty.len() {
            let Some(info) = bodies.iter_mut().find(|i| i.id == body[g] as usize) else {
                continue;
            };
            match shape_of(ty[g], size[g]) {
                Some(shape) => info.geoms.push(GeomInfo {
                    id: g,
                    shape,
                    local: Pose {
                        pos: pos[g],
                        quat: quat[g],
                    },
                    rgba: rgba[g],
                }),
                None => info.skipped_geoms += 1,
            }
        }
        SceneBodies { bodies }
    }

    /// The world pose of every drawn body (same order as [`SceneBodies::bodies`]).
    pub fn poses(&self, data: &MjData<Box<MjModel>>) -> Vec<Pose> {
        let (xpos, xquat) = (data.xpos(), data.xquat());
        self.bodies
            .iter()
            .map(|b| Pose {
                pos: xpos[b.id],
                quat: xquat[b.id],
            })
            .collect()
    }

    /// Number of robot bodies.
    pub fn robot_count(&self) -> usize {
        self.bodies
            .iter()
            .filter(|b| b.group == BodyGroup::Robot)
            .count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entity_names_keep_only_safe_characters() {
        assert_eq!(entity_safe("if_md-2"), "if_md-2");
        assert_eq!(entity_safe("a b/c"), "a_b_c");
    }

    #[test]
    fn rotate_by_a_quarter_turn_about_z() {
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let p = Pose {
            pos: [0.0; 3],
            quat: [h, 0.0, 0.0, h],
        };
        let v = p.rotate([1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-12 && (v[1] - 1.0).abs() < 1e-12 && v[2].abs() < 1e-12);
    }
}
