//! Tactile adaptation (paper §V-D iv): when contacts appear, the touching fingers' flexion joint
//! targets are tightened by a configured amount to increase the contact area. Switchable for the
//! Table III ablation (`tactile.enabled`).

use crate::config::TactileConfig;
use fastgrasp_core::HAND_DOF;

/// For each finger (index, middle, ring, thumb): its touch bits (indices into the 9 bits:
/// palm, if md/ds, mf md/ds, rf md/ds, th px/ds) and its flexion joints (LEAP order; finger
/// joints are [mcp, abduction, pip, dip], the thumb's [cmc, axl, mcp, ipl]).
pub const FINGERS: [([usize; 2], &[usize]); 4] = [
    ([1, 2], &[0, 2, 3]),
    ([3, 4], &[4, 6, 7]),
    ([5, 6], &[8, 10, 11]),
    ([7, 8], &[14, 15]),
];

/// Tighten `hand` (joint targets, rad, LEAP order) in place: every flexion joint of a finger
/// with a firing touch bit moves `tighten_rad` towards closing (positive), then the target is
/// clamped to `range`. Returns the number of fingers tightened. Disabled: no change.
pub fn tighten(
    cfg: &TactileConfig,
    hand: &mut [f64; HAND_DOF],
    touch: &[bool; 9],
    range: &[[f64; 2]; HAND_DOF],
) -> usize {
    if !cfg.enabled || cfg.tighten_rad == 0.0 {
        return 0;
    }
    let mut n = 0;
    for (bits, joints) in FINGERS {
        if bits.iter().any(|&b| touch[b]) {
            n += 1;
            for &j in joints {
                hand[j] = (hand[j] + cfg.tighten_rad).clamp(range[j][0], range[j][1]);
            }
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_touching_fingers_tighten_and_stay_in_range() {
        let cfg = TactileConfig {
            enabled: true,
            tighten_rad: 0.1,
        };
        let range = [[-0.5, 1.0]; HAND_DOF];
        let mut hand = [0.0; HAND_DOF];
        hand[15] = 0.95;
        let mut touch = [false; 9];
        touch[2] = true; // index distal
        touch[8] = true; // thumb distal
        assert_eq!(tighten(&cfg, &mut hand, &touch, &range), 2);
        for j in [0, 2, 3, 14] {
            assert!((hand[j] - 0.1).abs() < 1e-12, "joint {j}: {}", hand[j]);
        }
        assert_eq!(hand[15], 1.0, "clamped to the joint range");
        assert_eq!(hand[1], 0.0, "abduction untouched");
        assert_eq!(hand[4], 0.0, "middle finger not touching");
        let off = TactileConfig {
            enabled: false,
            ..cfg
        };
        let mut h2 = [0.0; HAND_DOF];
        assert_eq!(tighten(&off, &mut h2, &touch, &range), 0);
        assert_eq!(h2, [0.0; HAND_DOF]);
    }
}
