//! Episode terminations and success (paper §V-A: a grasp succeeds when the object is lifted and
//! held; §III: a collision of the robot with the table ends the attempt): each check a named
//! pure function, the per-tick ones in one ordered table ([`TICK_TERMINATIONS`]) beside the
//! reward table (`rewards.rs`); docs/env.md "Terminations and success".

use crate::config::EpisodeConfig;
use crate::contacts::ContactSummary;
use crate::env::EndReason;

/// What the checks of one physics tick see (world frame, m, s).
#[derive(Debug, Clone, Copy)]
pub struct TickState<'a> {
    /// This tick's contact summary.
    pub contacts: &'a ContactSummary,
    /// Object centre-of-mass height (m).
    pub object_z: f64,
    /// The object's centre-of-mass height at rest after reset (m).
    pub rest_z: f64,
    /// Table-top height (m).
    pub table_top: f64,
    /// How long the object has been held without a break (s; updated before the
    /// [`Phase::AfterHold`] checks).
    pub hold_time: f64,
    /// Whether the object has been held at some tick of the episode.
    pub ever_held: bool,
}

/// When in a tick a check runs: before or after the hold time is updated from the tick's
/// contacts (a collision ends the tick before the object counts as touched or held).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    BeforeHold,
    AfterHold,
}

/// One row of the termination table.
pub struct Termination {
    /// Name in docs and logs.
    pub name: &'static str,
    /// The end reason it gives.
    pub reason: EndReason,
    /// When in the tick it is checked.
    pub phase: Phase,
    /// The check.
    pub check: fn(&TickState, &EpisodeConfig) -> bool,
}

/// The per-tick checks in the order they are evaluated; the first that holds ends the
/// episode. (Divergence is checked before them, from MuJoCo's warnings; the ejection,
/// non-finite and time-limit checks after the tick loop: [`ejected`], [`time_limit`].)
pub const TICK_TERMINATIONS: [Termination; 3] = [
    Termination {
        name: "collision",
        reason: EndReason::Collision,
        phase: Phase::BeforeHold,
        check: collision,
    },
    Termination {
        name: "drop",
        reason: EndReason::Drop,
        phase: Phase::AfterHold,
        check: dropped,
    },
    Termination {
        name: "success",
        reason: EndReason::Success,
        phase: Phase::AfterHold,
        check: held_long_enough,
    },
];

/// An unintended contact (robot–table, arm/hand–floor, robot–self, base–anything but the
/// floor; hand–table only while `hand_table_terminates`): `contacts::summarize`'s rule.
pub fn collision(s: &TickState, _: &EpisodeConfig) -> bool {
    s.contacts.unintended.is_some()
}

/// The object is `lift_height` (m) above its resting height.
pub fn lifted(object_z: f64, rest_z: f64, ep: &EpisodeConfig) -> bool {
    object_z > rest_z + ep.lift_height
}

/// The object is held this tick: at least `min_hold_contacts` hand geoms touch it, it touches
/// neither table nor floor, and it is lifted.
pub fn held(contacts: &ContactSummary, lifted: bool, ep: &EpisodeConfig) -> bool {
    contacts.hand_object >= ep.min_hold_contacts && !contacts.object_support && lifted
}

/// The object fell: below the table top by `drop_margin` (m), on the floor, or back on the
/// table after having been held.
pub fn dropped(s: &TickState, ep: &EpisodeConfig) -> bool {
    s.object_z < s.table_top - ep.drop_margin
        || s.contacts.object_floor
        || (s.ever_held && s.contacts.object_support)
}

/// Success that ends the episode: held for `hold_s` (s) while `end_on_success`.
pub fn held_long_enough(s: &TickState, ep: &EpisodeConfig) -> bool {
    ep.end_on_success && s.hold_time >= ep.hold_s - 1e-9
}

/// The object moves faster than `max_object_speed` (m/s): ejected by a contact instability,
/// counted as diverged.
pub fn ejected(object_speed: f64, ep: &EpisodeConfig) -> bool {
    object_speed > ep.max_object_speed
}

/// `steps` policy steps of `policy_dt` (s) reach the time limit.
pub fn time_limit(steps: u32, policy_dt: f64, ep: &EpisodeConfig) -> bool {
    steps as f64 * policy_dt >= ep.time_limit_s - 1e-9
}

/// At the time limit without `end_on_success`: success iff the object is still held and has
/// been for `hold_s`.
pub fn success_at_time_limit(hold_time: f64, ep: &EpisodeConfig) -> bool {
    !ep.end_on_success && hold_time >= ep.hold_s - 1e-9
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(cs: &ContactSummary, z: f64, hold: f64, ever: bool) -> TickState<'_> {
        TickState {
            contacts: cs,
            object_z: z,
            rest_z: 0.70,
            table_top: 0.65,
            hold_time: hold,
            ever_held: ever,
        }
    }

    #[test]
    fn each_check_states_its_physical_condition() {
        let ep = EpisodeConfig::default();
        let free = ContactSummary::default();
        // Lifted: > 3 cm (the default lift height) above the resting height.
        assert!(lifted(0.70 + ep.lift_height + 1e-6, 0.70, &ep));
        assert!(!lifted(0.70 + ep.lift_height - 1e-6, 0.70, &ep));
        // Held: enough hand contacts, off the table, lifted.
        let touching = ContactSummary {
            hand_object: ep.min_hold_contacts,
            ..Default::default()
        };
        assert!(held(&touching, true, &ep));
        assert!(!held(&touching, false, &ep));
        let on_table = ContactSummary {
            object_support: true,
            ..touching
        };
        assert!(!held(&on_table, true, &ep));
        // Drop: 1 mm past the drop margin below the table top; back on the table once held.
        let s = state(&free, 0.65 - ep.drop_margin - 1e-3, 0.0, false);
        assert!(dropped(&s, &ep));
        assert!(!dropped(&state(&on_table, 0.70, 0.0, false), &ep));
        assert!(dropped(&state(&on_table, 0.70, 0.0, true), &ep));
        // Success after the hold time only.
        let mut ep_end = ep.clone();
        ep_end.end_on_success = true;
        assert!(held_long_enough(
            &state(&free, 0.8, ep.hold_s, true),
            &ep_end
        ));
        assert!(!held_long_enough(
            &state(&free, 0.8, ep.hold_s - 0.01, true),
            &ep_end
        ));
        assert!(success_at_time_limit(ep.hold_s, &{
            let mut e = ep.clone();
            e.end_on_success = false;
            e
        }));
        // Ejection and time limit.
        assert!(ejected(ep.max_object_speed + 0.1, &ep));
        assert!(!ejected(ep.max_object_speed - 0.1, &ep));
        let n = (ep.time_limit_s / 0.1).round() as u32;
        assert!(time_limit(n, 0.1, &ep) && !time_limit(n - 1, 0.1, &ep));
        // The table: collision first, then drop, then success.
        let names: Vec<_> = TICK_TERMINATIONS.iter().map(|t| t.name).collect();
        assert_eq!(names, ["collision", "drop", "success"]);
    }
}
