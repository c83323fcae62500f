//! Small MuJoCo scenes of this crate: objects resting on a table (stability checks, the
//! `objects pointcloud --mode partial` demo) and a camera placed to look at the object.
//!
//! The physics options copy the robot model's (`assets/robot/fastgrasp_robot.xml`): 480 Hz
//! steps, `implicit`, elliptic friction cones, `impratio` 1.

use fastgrasp_core::ObjectModel;
use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtObjBase;
use rand::Rng;

use crate::error::ObjectError;
use crate::geometry::{M3, V3, rot_z};
use crate::mesh::Mesh;
use crate::mjcf::{num, nums};
use crate::partial_cloud::{CameraPose, DepthCamera, PartialCloud, PartialCloudConfig};

/// Table scene layout.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TableSceneConfig {
    /// Height of the table top above the floor (m).
    pub table_height_m: f64,
    /// Distance between neighbouring objects on the grid (m); more than the longest object.
    pub spacing_m: f64,
    /// Yaw of every object about z (rad).
    pub yaw_rad: f64,
    /// Enable MuJoCo's multi-point convex collision (`multiccd`). Off by default like the
    /// robot scene; the stability test passes with it on and off.
    pub multiccd: bool,
}

impl Default for TableSceneConfig {
    /// Table top at 0.75 m, 0.45 m spacing, zero yaw, multiccd off.
    fn default() -> Self {
        TableSceneConfig {
            table_height_m: 0.75,
            spacing_m: 0.45,
            yaw_rad: 0.0,
            multiccd: false,
        }
    }
}

/// A table scene: its MJCF, the object body names and their spawn positions (m).
#[derive(Debug, Clone)]
pub struct TableScene {
    pub xml: String,
    /// `object` for a single object (as in the simulator's scene), else `object_<k>`.
    pub bodies: Vec<String>,
    pub spawn: Vec<V3>,
    /// Spawn orientation of every object.
    pub rot: M3,
}

/// Reject objects MuJoCo could abort on: bad id, mass, surface mesh or missing geoms.
pub fn check_object(o: &ObjectModel) -> Result<(), ObjectError> {
    let bad = |msg: String| {
        Err(ObjectError::Config {
            key: format!("object `{}`", o.id),
            msg,
        })
    };
    if o.id.is_empty()
        || !o
            .id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return bad("id must be non-empty ASCII letters, digits, '_' or '-'".into());
    }
    if !(o.mass_kg.is_finite() && o.mass_kg > 0.0) {
        return bad(format!("mass_kg {} must be finite and > 0", o.mass_kg));
    }
    if !o.rest_z.is_finite()
        || o.rest_z < 0.0
        || o.dims_m.iter().any(|d| !(d.is_finite() && *d > 0.0))
    {
        return bad("dims_m and rest_z must be finite and positive".into());
    }
    if !o.geoms_xml.contains("<geom") || !o.geoms_xml.contains("name=\"obj_") {
        return bad("geoms_xml needs <geom> elements named obj_*".into());
    }
    Mesh::new(o.vertices.clone(), o.faces.clone())
        .validate()
        .map_err(|issue| ObjectError::Mesh {
            what: format!("object `{}` surface", o.id),
            issue,
        })
}

/// MJCF of `objects` resting on one table (a grid of spawn points), with a floor.
pub fn table_scene(
    objects: &[&ObjectModel],
    cfg: &TableSceneConfig,
) -> Result<TableScene, ObjectError> {
    for o in objects {
        check_object(o)?;
    }
    let n = objects.len().max(1);
    let cols = (n as f64).sqrt().ceil() as usize;
    let rows = n.div_ceil(cols);
    let half = [
        cols as f64 * cfg.spacing_m / 2.0 + 0.1,
        rows as f64 * cfg.spacing_m / 2.0 + 0.1,
    ];
    let top = cfg.table_height_m;
    let rot = rot_z(cfg.yaw_rad);
    let quat = crate::geometry::quat_from_mat(&rot);
    let mut assets = String::new();
    let mut bodies_xml = String::new();
    let (mut bodies, mut spawn) = (Vec::new(), Vec::new());
    for (k, o) in objects.iter().enumerate() {
        let (c, r) = (k % cols, k / cols);
        let p = [
            (c as f64 + 0.5) * cfg.spacing_m - half[0] + 0.1,
            (r as f64 + 0.5) * cfg.spacing_m - half[1] + 0.1,
            top + o.rest_z,
        ];
        let name = if objects.len() == 1 {
            "object".to_string()
        } else {
            format!("object_{k}")
        };
        let joint = if objects.len() == 1 {
            "object_free".to_string()
        } else {
            format!("object_free_{k}")
        };
        assets.push_str(&o.asset_xml);
        bodies_xml.push_str(&format!(
            "    <body name=\"{name}\" pos=\"{}\" quat=\"{}\">\n      <freejoint name=\"{joint}\"/>\n      {}\n    </body>\n",
            nums(&p),
            nums(&quat),
            o.geoms_xml.trim_end().replace('\n', "\n      ")
        ));
        bodies.push(name);
        spawn.push(p);
    }
    let flag = if cfg.multiccd {
        r#"<flag multiccd="enable"/>"#
    } else {
        ""
    };
    let xml = format!(
        r#"<mujoco model="fastgrasp_objects_table">
  <option timestep="0.00208333333333" integrator="implicit" cone="elliptic" impratio="1">{flag}</option>
  <size memory="{memory}M"/>
  <asset>
{assets}  </asset>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="0 0 0.1" contype="1" conaffinity="0"/>
    <geom name="table_top" type="box" size="{hx} {hy} {hz}" pos="0 0 {tz}" contype="1" conaffinity="0" condim="3" friction="0.6 0.005 0.0001" rgba="0.55 0.45 0.35 1"/>
{bodies_xml}  </worldbody>
</mujoco>
"#,
        // Arena: 8 MB plus 0.5 MB per object (contacts of a crowded table).
        memory = 8 + objects.len() / 2,
        hx = num(half[0]),
        hy = num(half[1]),
        hz = num(top / 2.0),
        tz = num(top / 2.0),
    );
    Ok(TableScene {
        xml,
        bodies,
        spawn,
        rot,
    })
}

/// Compile MJCF, mapping MuJoCo's message into an error naming `name`.
pub fn compile(xml: &str, name: &str) -> Result<MjModel, ObjectError> {
    MjModel::from_xml_string(xml).map_err(|e| ObjectError::Model {
        name: name.into(),
        msg: e.to_string(),
    })
}

/// Geom ids of body `body` (e.g. `object`).
pub fn body_geoms(m: &MjModel, body: &str) -> Result<Vec<usize>, ObjectError> {
    let b = m
        .name_to_id(MjtObjBase::mjOBJ_BODY, body)
        .ok_or_else(|| ObjectError::Other(format!("model has no body `{body}`")))?;
    Ok(m.geom_bodyid()
        .iter()
        .enumerate()
        .filter(|(_, id)| **id as usize == b)
        .map(|(g, _)| g)
        .collect())
}

/// Where the demo camera looks from, relative to the object's spawn point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DemoView {
    /// Distance from the camera to the object centre (m); 0.5–1 m is a wrist camera's approach.
    pub distance_m: f64,
    /// Elevation above the table plane (deg).
    pub elevation_deg: f64,
    /// Azimuth about world z, from +x (deg).
    pub azimuth_deg: f64,
    /// Offset of the look-at point from the object centre (m); a large one turns the object
    /// out of view.
    pub target_offset_m: V3,
}

impl Default for DemoView {
    /// 0.6 m away, 40° above the table, from azimuth 210°, looking at the object centre.
    fn default() -> Self {
        DemoView {
            distance_m: 0.6,
            elevation_deg: 40.0,
            azimuth_deg: 210.0,
            target_offset_m: [0.0; 3],
        }
    }
}

impl DemoView {
    /// Check the view before a camera is placed: a finite distance in (0, 10] m, a finite
    /// elevation in [−89, 89]° (straight up or down leaves no camera roll), a finite azimuth
    /// and offset. The error names the key and the range.
    pub fn validate(&self) -> Result<(), ObjectError> {
        let bad = |key: &str, msg: String| {
            Err(ObjectError::Config {
                key: key.into(),
                msg,
            })
        };
        let d = self.distance_m;
        if !(d.is_finite() && d > 0.0 && d <= 10.0) {
            return bad(
                "distance",
                format!("camera distance must be in (0, 10] m (default 0.6), got {d}"),
            );
        }
        let e = self.elevation_deg;
        if !(e.is_finite() && (-89.0..=89.0).contains(&e)) {
            return bad(
                "elevation",
                format!("camera elevation must be in [-89, 89] deg (default 40), got {e}"),
            );
        }
        let a = self.azimuth_deg;
        if !a.is_finite() {
            return bad(
                "azimuth",
                format!("camera azimuth must be a finite angle (deg; default 210), got {a}"),
            );
        }
        if self.target_offset_m.iter().any(|x| !x.is_finite()) {
            return bad(
                "target_offset_m",
                format!("must be finite (m), got {:?}", self.target_offset_m),
            );
        }
        Ok(())
    }

    /// The camera pose looking at `centre` (m, world).
    pub fn camera(&self, centre: V3) -> CameraPose {
        let (el, az) = (
            self.elevation_deg.to_radians(),
            self.azimuth_deg.to_radians(),
        );
        let eye = [
            centre[0] + self.distance_m * el.cos() * az.cos(),
            centre[1] + self.distance_m * el.cos() * az.sin(),
            centre[2] + self.distance_m * el.sin(),
        ];
        let target = crate::geometry::add(centre, self.target_offset_m);
        CameraPose::look_at(eye, target, [0.0, 0.0, 1.0])
            .expect("elevation below 90° keeps up and view apart")
    }
}

/// A captured demo cloud with the object's pose (world) for frame changes.
#[derive(Debug, Clone)]
pub struct DemoCapture {
    pub cloud: PartialCloud,
    pub camera: CameraPose,
    /// Object position (m) and orientation at capture time.
    pub object_pos: V3,
    pub object_rot: M3,
}

/// Put `object` alone on a table, let the kinematics settle (no stepping: the object is at its
/// spawn pose), and capture its partial cloud from `view`.
pub fn capture_demo<R: Rng>(
    object: &ObjectModel,
    view: &DemoView,
    cloud: &PartialCloudConfig,
    rng: &mut R,
) -> Result<DemoCapture, ObjectError> {
    view.validate()?;
    let scene = table_scene(&[object], &TableSceneConfig::default())?;
    let m = compile(&scene.xml, &object.id)?;
    let geoms = body_geoms(&m, "object")?;
    let mut d = MjData::new(&m);
    d.forward();
    let camera = view.camera(scene.spawn[0]);
    let cam = DepthCamera::new(*cloud)?;
    let pc = cam.capture(&mut d, &camera, &geoms, rng)?;
    Ok(DemoCapture {
        cloud: pc,
        camera,
        object_pos: scene.spawn[0],
        object_rot: scene.rot,
    })
}

#[cfg(test)]
mod view_tests {
    use super::*;

    #[test]
    fn bad_camera_views_are_refused_by_key() {
        DemoView::default().validate().unwrap();
        for (v, key) in [
            (
                DemoView {
                    distance_m: 0.0,
                    ..Default::default()
                },
                "distance",
            ),
            (
                DemoView {
                    elevation_deg: f64::NAN,
                    ..Default::default()
                },
                "elevation",
            ),
            (
                DemoView {
                    elevation_deg: 90.0,
                    ..Default::default()
                },
                "elevation",
            ),
            (
                DemoView {
                    azimuth_deg: f64::INFINITY,
                    ..Default::default()
                },
                "azimuth",
            ),
        ] {
            match v.validate() {
                Err(ObjectError::Config { key: k, .. }) => assert_eq!(k, key),
                other => panic!("{key}: {other:?}"),
            }
        }
    }
}
