//! The decorators stack in the documented order: a base command passes NaN rejection, the
//! eq. (6) low-pass filter (α = 0.3), the 1.3 m/s / 1.0 rad/s clamp, a rate limit and the
//! watchdog before it reaches the robot.

use fastgrasp_deploy::watchdog::SafeAction;
use fastgrasp_deploy::*;

#[test]
fn base_channel_stack() {
    let robot = DummySink::<2>::default();
    let wd = Watchdog::new(robot, 1.0 / 15.0, SafeAction::Command([0.0, 0.0]));
    let rl = RateLimit::new(wd, [1.3 / 0.7, 1.0 / 0.7]);
    let cl = Clamp::new(rl, [0.0, -1.0], [1.3, 1.0]);
    let lp = LowPass::new(cl, 0.3);
    let mut base = NanGuard::new(lp, [0.0, 0.0]);
    let dt = 1.0 / 15.0;
    // Start still, then a raw command beyond the limits, then a NaN.
    type Stack = NanGuard<LowPass<Clamp<RateLimit<Watchdog<DummySink<2>, 2>, 2>, 2>, 2>, 2>;
    let feed = |b: &mut Stack, t: f64| b.inner_mut().inner_mut().inner_mut().inner_mut().feed(t);
    feed(&mut base, 0.0);
    assert_eq!(base.send(0.0, [0.0, 0.0]), [0.0, 0.0]);
    feed(&mut base, dt);
    let out = base.send(dt, [5.0, 0.0]);
    // LPF: 0.3·0 + 0.7·5 = 3.5 → clamp 1.3 → rate limit 1.857 m/s² · (1/15 s) = 0.124 m/s.
    assert!((out[0] - 1.3 / 0.7 * dt).abs() < 1e-12, "{out:?}");
    feed(&mut base, 2.0 * dt);
    let out2 = base.send(2.0 * dt, [f64::NAN, 0.0]);
    assert!(out2.iter().all(|v| v.is_finite()));
    assert_eq!(base.rejected, 1);
}
