//! The deployment loop's per-tick work and its 15 Hz pacing (issue 9): observation assembly
//! (`observation_parts` + `assemble_observation`) + a policy of the trained size (actor
//! 58 → 512 → 256 → 128 → 23, ELU, burn flex) + action decoding + tactile adaptation + the
//! three safety stacks (NaN guard, eq. 6 LPF, clamp, rate limit, watchdog, e-stop). Prints the
//! per-tick p50/p99 over 3000 ticks, then paces that work at 15 Hz with the wall clock for
//! 150 ticks (10 s) and prints the start jitter. Run on one core:
//! `taskset -c 0 cargo bench -p fastgrasp-deploy --bench step`.

use std::time::Instant;

use criterion::{Criterion, criterion_group};
use fastgrasp_deploy::command::LatchSink;
use fastgrasp_deploy::timing::percentile;
use fastgrasp_deploy::*;
use fastgrasp_env::actions::decode_action;
use fastgrasp_env::observation::{ObsNoise, assemble_observation, observation_parts};
use fastgrasp_env::{ACT_DIM, EnvConfig, OBS_DIM};
use rand::SeedableRng;

struct Fixture {
    cfg: DeployConfig,
    model: RobotModel,
    policy: fastgrasp_rl::Policy,
    stacks: SafetyStacks,
    meas: fastgrasp_env::observation::Measurements,
    guidance: fastgrasp_env::Guidance,
    obs: [f32; OBS_DIM],
    t: f64,
}

impl Fixture {
    fn new() -> Self {
        let cfg = DeployConfig::default();
        let env_cfg = EnvConfig::default();
        let model = RobotModel::from_env_config(&env_cfg).unwrap();
        let sim = SimRobot::new(&cfg).unwrap();
        let meas = *sim.core().measurements();
        let guidance = sim.core().env_guidance();
        let device = fastgrasp_rl::default_device();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let ac = fastgrasp_rl::ActorCritic::new(
            OBS_DIM,
            OBS_DIM,
            ACT_DIM,
            &fastgrasp_rl::PolicyConfig::default(),
            &mut rng,
            &device,
        );
        let policy = fastgrasp_rl::Policy::from_parts(ac, None, OBS_DIM, ACT_DIM, device);
        let stacks = SafetyStacks::new(
            &cfg,
            &model,
            RobotSinks {
                base: Box::new(LatchSink::<2>::default()),
                arm: Box::new(LatchSink::<5>::default()),
                hand: Box::new(LatchSink::<{ fastgrasp_core::HAND_DOF }>::default()),
            },
        );
        Fixture {
            cfg,
            model,
            policy,
            stacks,
            meas,
            guidance,
            obs: [0.0; OBS_DIM],
            t: 0.0,
        }
    }

    /// One tick's work: observation → policy → decode → tactile → stacks.
    fn tick(&mut self) -> stack::Sent {
        self.t += self.cfg.control.period();
        let p = observation_parts(&self.meas, &self.guidance, ObsNoise::default(), |_| 0.0);
        let o = &self.model.observation;
        assemble_observation(&p, o.tactile, o.guidance, &mut self.obs);
        let a = self.policy.act(&self.obs).unwrap();
        let c = decode_action(&a, &self.model.robot, &self.model.layout);
        let mut hand = c.hand;
        tactile::tighten(
            &self.cfg.tactile,
            &mut hand,
            &self.meas.contacts,
            &self.model.hand_range(),
        );
        self.stacks.feed(self.t);
        self.stacks.send(self.t, [c.v_f, c.v_y], c.arm, hand)
    }
}

fn bench(c: &mut Criterion) {
    let mut f = Fixture::new();
    c.bench_function("deploy_tick_obs_policy_filters_clamp", |b| {
        b.iter(|| f.tick())
    });
}

criterion_group!(benches, bench);

fn percentiles() {
    let mut f = Fixture::new();
    for _ in 0..200 {
        f.tick();
    }
    let mut v = Vec::with_capacity(3000);
    for _ in 0..3000 {
        let t0 = Instant::now();
        std::hint::black_box(f.tick());
        v.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "tick (obs + policy + filters + clamp), 3000 ticks: p50 {:.4} ms, p99 {:.4} ms, max {:.4} ms",
        percentile(&v, 0.5),
        percentile(&v, 0.99),
        percentile(&v, 1.0)
    );
    // 15 Hz pacing with the same work.
    let mut clock = WallClock::default();
    let period = f.cfg.control.period();
    let mut next = clock.now() + period;
    let mut jitter = Vec::with_capacity(150);
    for _ in 0..150 {
        clock.wait_until(next);
        jitter.push((clock.now() - next).abs() * 1e3);
        std::hint::black_box(f.tick());
        next += period;
    }
    println!(
        "15 Hz loop, 150 ticks: start jitter p50 {:.4} ms, p99 {:.4} ms, max {:.4} ms",
        percentile(&jitter, 0.5),
        percentile(&jitter, 0.99),
        percentile(&jitter, 1.0)
    );
}

fn main() {
    percentiles();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
