//! Properties of the safety decorators over arbitrary command streams (proptest): the eq. (6)
//! low-pass output always lies between its previous output and the raw command (so inside the
//! range of everything sent, and equal to the first command); the rate limit moves no channel
//! more than `max_rate·Δt` between sends, for any timestamps; the clamp output stays inside its
//! bounds; NaN and infinite commands never reach the robot through the stack.

use fastgrasp_deploy::clamp::Clamp;
use fastgrasp_deploy::command::{CommandSink, DummySink};
use fastgrasp_deploy::lowpass::LowPass;
use fastgrasp_deploy::nan_guard::NanGuard;
use fastgrasp_deploy::rate_limit::RateLimit;
use proptest::prelude::*;

fn commands() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(prop::array::uniform3(-10.0f64..10.0), 1..60)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn low_pass_stays_between_its_last_output_and_the_command(
        cmds in commands(),
        alpha in 0.0f64..0.99,
    ) {
        let mut f = LowPass::new(DummySink::<3>::default(), alpha);
        let mut prev: Option<[f64; 3]> = None;
        for (k, c) in cmds.iter().enumerate() {
            let out = f.send(k as f64 / 15.0, *c);
            match prev {
                None => prop_assert_eq!(out, *c),
                Some(p) => {
                    for i in 0..3 {
                        let (lo, hi) = (p[i].min(c[i]), p[i].max(c[i]));
                        prop_assert!(out[i] >= lo - 1e-12 && out[i] <= hi + 1e-12,
                            "channel {i}: {} outside [{lo}, {hi}]", out[i]);
                    }
                }
            }
            prev = Some(out);
        }
    }

    #[test]
    fn rate_limit_bounds_every_step(
        cmds in commands(),
        dts in prop::collection::vec(0.0f64..0.5, 60),
        rate in prop::array::uniform3(0.01f64..5.0),
    ) {
        let mut r = RateLimit::new(DummySink::<3>::default(), rate);
        let mut t = 0.0;
        let mut last: Option<(f64, [f64; 3])> = None;
        for (c, dt) in cmds.iter().zip(&dts) {
            t += dt;
            let out = r.send(t, *c);
            if let Some((t0, p)) = last {
                for i in 0..3 {
                    prop_assert!((out[i] - p[i]).abs() <= rate[i] * (t - t0) + 1e-9,
                        "channel {i} moved {} in {} s at {} /s", out[i] - p[i], t - t0, rate[i]);
                }
            }
            last = Some((t, out));
        }
    }

    #[test]
    fn clamp_output_stays_inside_the_bounds(cmds in commands(), half in 0.1f64..5.0) {
        let lo = [-half; 3];
        let hi = [half; 3];
        let mut c = Clamp::new(DummySink::<3>::default(), lo, hi);
        for (k, cmd) in cmds.iter().enumerate() {
            let out = c.send(k as f64, *cmd);
            for i in 0..3 {
                prop_assert!(out[i] >= lo[i] && out[i] <= hi[i]);
            }
        }
    }

    #[test]
    fn non_finite_commands_never_reach_the_robot(
        cmds in prop::collection::vec(prop::array::uniform3(prop_oneof![
            4 => -10.0f64..10.0,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
        ]), 1..60),
    ) {
        let sink = DummySink::<3>::default();
        let mut stack = NanGuard::new(LowPass::new(sink, 0.3), [0.0; 3]);
        for (k, c) in cmds.iter().enumerate() {
            let out = stack.send(k as f64 / 15.0, *c);
            prop_assert!(out.iter().all(|v| v.is_finite()), "sent {out:?} for {c:?}");
        }
    }
}
