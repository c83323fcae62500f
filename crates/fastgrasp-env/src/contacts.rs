//! Contact classification of one MuJoCo state: unintended collisions (paper §III: reset on
//! unintended collision), hand–object / object–table contact, and the 9 binary touch bits.

use fastgrasp_sim::{Part, RobotLayout};

/// What the current contacts say.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactSummary {
    /// A contact that ends the episode: robot–table, robot–floor (except the base),
    /// robot–self (base–arm/hand, arm–arm, arm–hand), base–anything but the floor.
    pub unintended: Option<(Part, Part)>,
    /// The geoms (MuJoCo ids) of that contact, in the same order.
    pub unintended_geoms: Option<(usize, usize)>,
    /// Number of hand geoms touching the object.
    pub hand_object: u32,
    /// Number of hand–table contacts (whether or not the rule lets them through).
    pub hand_table: u32,
    /// The object touches the table or the floor.
    pub object_support: bool,
    /// The object touches the floor.
    pub object_floor: bool,
}

/// Is a contact between parts `a` and `b` unintended (ends the episode)? Hand–table counts
/// only while `hand_table_terminates` (`episode.hand_table_terminates`, default true).
pub fn is_unintended(a: Part, b: Part, hand_table_terminates: bool) -> bool {
    use Part::*;
    let (a, b) = if (a as u8) <= (b as u8) {
        (a, b)
    } else {
        (b, a)
    };
    match (a, b) {
        (Floor, Base) => false,
        (_, Base) | (Base, _) => true,
        (Table, Hand) => hand_table_terminates,
        (Floor | Table, Arm | Hand) => true,
        (Arm, Arm) | (Arm, Hand) => true,
        _ => false,
    }
}

/// Which hand–table contacts end an episode (`episode.hand_table_terminates`,
/// `episode.finger_table_allowed`; docs/decisions.md "hand–table contact").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandTableRule {
    /// Any hand–table contact is unintended (the default).
    Terminates,
    /// Finger–table contacts are allowed (fingertips brushing the table under a top-down
    /// grasp of a thin object); palm–table still ends the episode.
    FingersAllowed,
    /// Every hand–table contact is allowed.
    Allowed,
}

impl HandTableRule {
    /// The rule of an episode config.
    pub fn of(hand_table_terminates: bool, finger_table_allowed: bool) -> Self {
        match (hand_table_terminates, finger_table_allowed) {
            (false, _) => HandTableRule::Allowed,
            (true, true) => HandTableRule::FingersAllowed,
            (true, false) => HandTableRule::Terminates,
        }
    }
}

/// Classify every active contact of `data` (geom pairs from `mjData.contact`) under the
/// hand–table `rule`.
pub fn summarize(
    contacts: &[(usize, usize)],
    layout: &RobotLayout,
    rule: HandTableRule,
) -> ContactSummary {
    let mut s = ContactSummary::default();
    for &(g1, g2) in contacts {
        let (a, b) = (layout.geom_part[g1], layout.geom_part[g2]);
        let finger_table = rule == HandTableRule::FingersAllowed
            && matches!(
                (a, b),
                (Part::Hand, Part::Table) | (Part::Table, Part::Hand)
            )
            && !layout.geom_on_palm[g1]
            && !layout.geom_on_palm[g2];
        if s.unintended.is_none()
            && !finger_table
            && is_unintended(a, b, rule != HandTableRule::Allowed)
        {
            s.unintended = Some((a, b));
            s.unintended_geoms = Some((g1, g2));
        }
        match (a, b) {
            (Part::Object, Part::Hand) | (Part::Hand, Part::Object) => s.hand_object += 1,
            (Part::Table, Part::Hand) | (Part::Hand, Part::Table) => s.hand_table += 1,
            (Part::Object, Part::Table) | (Part::Table, Part::Object) => s.object_support = true,
            (Part::Object, Part::Floor) | (Part::Floor, Part::Object) => {
                s.object_support = true;
                s.object_floor = true;
            }
            _ => {}
        }
    }
    s
}

/// Binary touch bits: sensor value (N) above `threshold` (paper §IV-D c_t; threshold in config).
pub fn touch_bits(sensordata: &[f64], layout: &RobotLayout, threshold: f64) -> [bool; 9] {
    let mut bits = [false; 9];
    for (i, &adr) in layout.touch_adr.iter().enumerate() {
        bits[i] = sensordata[adr] > threshold;
    }
    bits
}

#[cfg(test)]
mod tests {
    use super::*;
    use Part::*;

    #[test]
    fn hand_table_rule_of_the_episode_switches() {
        assert_eq!(HandTableRule::of(true, false), HandTableRule::Terminates);
        assert_eq!(HandTableRule::of(true, true), HandTableRule::FingersAllowed);
        assert_eq!(HandTableRule::of(false, false), HandTableRule::Allowed);
        assert_eq!(HandTableRule::of(false, true), HandTableRule::Allowed);
    }

    #[test]
    fn unintended_pairs() {
        assert!(!is_unintended(Base, Floor, true));
        assert!(is_unintended(Base, Table, true));
        assert!(is_unintended(Object, Base, true));
        assert!(is_unintended(Hand, Table, true));
        assert!(is_unintended(Arm, Hand, true));
        assert!(is_unintended(Floor, Arm, true));
        assert!(!is_unintended(Hand, Object, true));
        assert!(!is_unintended(Object, Table, true));
        assert!(!is_unintended(Arm, Object, true));
        // `episode.hand_table_terminates = false`: only hand–table is let through.
        assert!(!is_unintended(Hand, Table, false));
        assert!(!is_unintended(Table, Hand, false));
        assert!(is_unintended(Arm, Table, false));
        assert!(is_unintended(Base, Table, false));
    }
}
