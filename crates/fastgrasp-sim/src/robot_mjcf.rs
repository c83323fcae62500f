//! Assembly of the whole-body robot MJCF: the hand blocks of `leap_right_hand.xml` spliced
//! into `fastgrasp_robot.xml`, then the scene (table, object) spliced in.
//!
//! Both files are embedded in the binary (`include_str!`), so `fastgrasp` needs no asset
//! folder at run time; the files in `assets/robot/` stay loadable by any MuJoCo viewer.

use fastgrasp_core::{Error, ObjectModel, Result};

/// The standalone LEAP hand MJCF (palm fixed in the world).
pub const LEAP_HAND_XML: &str = include_str!("../../../assets/robot/leap_right_hand.xml");
/// The whole-body robot template with `@hand-*` and `@scene-*` markers.
pub const ROBOT_TEMPLATE_XML: &str = include_str!("../../../assets/robot/fastgrasp_robot.xml");

/// Text between `<!-- @{name}-begin -->` and `<!-- @{name}-end -->` of the hand file.
fn hand_block(name: &str) -> Result<&'static str> {
    let begin = format!("<!-- @{name}-begin -->");
    let end = format!("<!-- @{name}-end -->");
    let s = LEAP_HAND_XML
        .find(&begin)
        .ok_or_else(|| Error::Other(format!("leap_right_hand.xml lacks marker {begin}")))?;
    let e = LEAP_HAND_XML
        .find(&end)
        .ok_or_else(|| Error::Other(format!("leap_right_hand.xml lacks marker {end}")))?;
    Ok(&LEAP_HAND_XML[s + begin.len()..e])
}

/// Replace the single marker `<!-- @{name} -->` in `xml` by `content`.
fn splice(xml: &str, name: &str, content: &str) -> Result<String> {
    let marker = format!("<!-- @{name} -->");
    if xml.matches(&marker).count() != 1 {
        return Err(Error::Other(format!(
            "robot template must contain marker {marker} exactly once"
        )));
    }
    Ok(xml.replacen(&marker, content, 1))
}

/// The Link4 element's opening text in the template, up to its `euler` value.
const LINK4_OPEN: &str = r#"<body name="link4" pos="-0.357 0.00034866 0.141" euler="0 0 "#;

/// The robot MJCF with the hand spliced in and the scene markers left in place, joint 4 locked
/// at the default (link 4 horizontal at the default home, [`crate::joint4`]).
pub fn robot_xml() -> Result<String> {
    robot_xml_with_q4(default_q4())
}

/// The default joint-4 lock (rad): link 4 horizontal at [`crate::joint4::DEFAULT_ARM_HOME`].
pub fn default_q4() -> f64 {
    crate::joint4::Joint4Lock::default().q4(&crate::joint4::DEFAULT_ARM_HOME)
}

/// [`robot_xml`] with joint 4 locked at `q4` (rad), compiled into Link4's frame.
pub fn robot_xml_with_q4(q4: f64) -> Result<String> {
    if !q4.is_finite() {
        return Err(Error::config(
            "robot.joint4_lock",
            format!("q4 must be finite, got {q4}"),
        ));
    }
    let mut xml = ROBOT_TEMPLATE_XML.to_string();
    let s = xml
        .find(LINK4_OPEN)
        .ok_or_else(|| Error::Other("fastgrasp_robot.xml lacks the link4 body".into()))?;
    let v0 = s + LINK4_OPEN.len();
    let v1 = v0
        + xml[v0..]
            .find('"')
            .ok_or_else(|| Error::Other("fastgrasp_robot.xml: unterminated link4 euler".into()))?;
    xml.replace_range(
        v0..v1,
        &format!("{:.17}", crate::joint4::link4_frame_yaw(q4)),
    );
    for block in [
        "hand-defaults",
        "hand-body",
        "hand-actuators",
        "hand-sensors",
    ] {
        xml = splice(&xml, block, hand_block(block)?)?;
    }
    Ok(xml)
}

/// Table geometry shared by the scene builder and the env (m).
///
/// The table is a mocap body whose top surface is at the body origin, so its height is
/// randomised per episode through `mocap_pos` without recompiling the model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TableGeometry {
    /// Half extent along world x (m).
    pub half_x: f64,
    /// Half extent along world y (m).
    pub half_y: f64,
    /// Depth of the table block below its top (m); it reaches below the floor on purpose.
    pub depth: f64,
}

impl Default for TableGeometry {
    fn default() -> Self {
        TableGeometry {
            half_x: 0.40,
            half_y: 0.25,
            depth: 1.5,
        }
    }
}

/// The full scene MJCF: robot + table + one free object, joint 4 at the default lock.
pub fn scene_xml(object: &ObjectModel, table: &TableGeometry) -> Result<String> {
    scene_xml_with_q4(object, table, default_q4())
}

/// [`scene_xml`] with joint 4 locked at `q4` (rad).
pub fn scene_xml_with_q4(object: &ObjectModel, table: &TableGeometry, q4: f64) -> Result<String> {
    validate_object(object)?;
    let robot = robot_xml_with_q4(q4)?;
    let assets = object.asset_xml.clone();
    let bodies = format!(
        r#"<body name="table" mocap="true" pos="2.2 0.7 0.65">
      <geom name="table_top" type="box" size="{hx} {hy} {hz}" pos="0 0 -{hz}" contype="1" conaffinity="0" material="table_mat" condim="3" friction="0.6 0.005 0.0001"/>
    </body>
    <body name="object" pos="2.2 0.6 0.8">
      <freejoint name="object_free"/>
      {geoms}
    </body>"#,
        hx = table.half_x,
        hy = table.half_y,
        hz = table.depth / 2.0,
        geoms = object.geoms_xml
    );
    let xml = splice(&robot, "scene-assets", &assets)?;
    splice(&xml, "scene-bodies", &bodies)
}

/// The `<option>…</option>` element of the robot template: the FastGrasp env's physics settings
/// (timestep 1/480 s, implicit integrator, elliptic cones, impratio 1, 20 iterations).
fn robot_option_xml() -> Result<&'static str> {
    let s = ROBOT_TEMPLATE_XML
        .find("<option")
        .ok_or_else(|| Error::Other("fastgrasp_robot.xml lacks <option>".into()))?;
    let e = ROBOT_TEMPLATE_XML[s..]
        .find("</option>")
        .ok_or_else(|| Error::Other("fastgrasp_robot.xml lacks </option>".into()))?;
    Ok(&ROBOT_TEMPLATE_XML[s..s + e + "</option>".len()])
}

/// A "fixed hand + free object" scene for grasp validation (DexGraspNet / DexGraspBench style):
/// the LEAP hand blocks of `leap_right_hand.xml` with the `palm` body welded at the world origin
/// (palm frame = world frame, no base joints), the object as a free body `object` (free joint
/// `object_free`) at the origin, and the env's `<option>` with gravity set to zero (the test
/// loads are applied as external forces on the object; the env's hand is gravity compensated).
pub fn fixed_hand_scene_xml(object: &ObjectModel) -> Result<String> {
    validate_object(object)?;
    let option = robot_option_xml()?.replacen("<option", r#"<option gravity="0 0 0""#, 1);
    Ok(format!(
        r#"<mujoco model="fixed_hand_{id}">
  <compiler angle="radian" autolimits="true" eulerseq="XYZ"/>
  {option}
  <default>{defaults}</default>
  <asset>{assets}</asset>
  <worldbody>{hand}
    <body name="object">
      <freejoint name="object_free"/>
      {geoms}
    </body>
  </worldbody>
  <actuator>{actuators}</actuator>
</mujoco>"#,
        id = object.id,
        defaults = hand_block("hand-defaults")?,
        assets = object.asset_xml,
        hand = hand_block("hand-body")?,
        geoms = object.geoms_xml,
        actuators = hand_block("hand-actuators")?,
    ))
}

/// Reject objects that would make MuJoCo abort or misbehave (names, mass, sizes).
pub fn validate_object(object: &ObjectModel) -> Result<()> {
    let bad = |msg: &str| {
        Err(Error::config(
            format!("object `{}`", object.id),
            msg.to_string(),
        ))
    };
    if object.id.is_empty()
        || !object
            .id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return bad("id must be non-empty ASCII letters, digits, '_' or '-'");
    }
    if !(object.mass_kg.is_finite() && object.mass_kg > 0.0) {
        return bad("mass_kg must be finite and > 0");
    }
    if object.dims_m.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return bad("dims_m must be finite and > 0");
    }
    if !object.rest_z.is_finite() || object.rest_z < 0.0 {
        return bad("rest_z must be finite and >= 0");
    }
    if !object.geoms_xml.contains("<geom") {
        return bad("geoms_xml holds no <geom>");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_xml_has_every_hand_block_spliced() {
        let xml = robot_xml().unwrap();
        assert!(!xml.contains("<!-- @hand-"));
        assert!(xml.contains("name=\"palm\""));
        assert!(xml.contains("touch name=\"t_th_ds\""));
        assert!(xml.contains("<!-- @scene-bodies -->"));
    }

    #[test]
    fn q4_is_written_into_link4_and_the_template_holds_the_default() {
        let xml = robot_xml_with_q4(crate::joint4::Q4_LEGACY_TILTED).unwrap();
        assert!(
            xml.contains(&format!("{LINK4_OPEN}-3.14159265358979")),
            "legacy yaw −π"
        );
        // The file on disk (for MuJoCo viewers) carries the default lock to 1e-12 rad.
        let s = ROBOT_TEMPLATE_XML.find(LINK4_OPEN).unwrap() + LINK4_OPEN.len();
        let v: f64 = ROBOT_TEMPLATE_XML[s..]
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((v - crate::joint4::link4_frame_yaw(default_q4())).abs() < 1e-12);
        assert!(robot_xml_with_q4(f64::NAN).is_err());
    }
}
