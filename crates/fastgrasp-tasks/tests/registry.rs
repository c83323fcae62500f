//! Every registered task resets and steps without NaNs, reports its episodes, and gives
//! bitwise identical results whatever the rayon thread count; env state round-trips exactly.

use fastgrasp_core::{SeedStream, StepOut, VecEnv, seeded_rng};
use fastgrasp_tasks::{make, tasks};
use rand::RngExt;

/// Roll `steps` random-action steps; returns all observations and rewards, flattened.
fn rollout(env: &mut dyn VecEnv, seed: u64, steps: usize) -> (Vec<f32>, Vec<f32>, usize) {
    let (n, d, a) = (env.num_envs(), env.obs_dim(), env.act_dim());
    let mut obs = vec![0.0; n * d];
    env.reset(seed, &mut obs, &mut []);
    let mut out = StepOut::new(n, d, 0);
    let mut rng = seeded_rng(seed, SeedStream::Policy, 0);
    let (mut all_obs, mut all_rew, mut episodes) = (obs.clone(), Vec::new(), 0);
    for _ in 0..steps {
        let act: Vec<f32> = (0..n * a)
            .map(|_| rng.random_range(-1.0f32..=1.0))
            .collect();
        env.step(&act, &mut out);
        all_obs.extend_from_slice(&out.obs);
        all_obs.extend_from_slice(&out.terminal_obs);
        all_rew.extend_from_slice(&out.reward);
        for e in &out.episodes {
            assert!(e.ret.is_finite());
            assert_eq!(e.term_sums.len(), env.reward_term_names().len());
            let sum: f64 = e.term_sums.iter().sum();
            assert!(
                (sum - e.ret).abs() < 1e-6 * (1.0 + e.ret.abs()),
                "terms sum to the return"
            );
        }
        episodes += out.episodes.len();
    }
    (all_obs, all_rew, episodes)
}

#[test]
fn every_task_resets_and_steps_without_nan() {
    for t in tasks() {
        let mut env = make(t.name, 8).unwrap();
        assert_eq!((env.obs_dim(), env.act_dim()), (t.obs_dim, t.act_dim));
        let steps = t.max_steps as usize + 10;
        let (obs, rew, episodes) = rollout(env.as_mut(), 3, steps);
        assert!(
            obs.iter().chain(&rew).all(|x| x.is_finite()),
            "{}: NaN in obs or reward",
            t.name
        );
        assert!(
            episodes >= 8,
            "{}: every env ends an episode within max_steps+10 steps",
            t.name
        );
        // NaN and out-of-range actions are sanitised, not handed to MuJoCo.
        let mut out = StepOut::new(8, t.obs_dim, 0);
        env.step(&vec![f32::NAN; 8 * t.act_dim], &mut out);
        env.step(&vec![1e9; 8 * t.act_dim], &mut out);
        assert!(out.obs.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    for t in tasks() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut env = make(t.name, 16).unwrap();
                rollout(env.as_mut(), 11, 120)
            })
        };
        let (o1, r1, _) = run(1);
        let (o2, r2, _) = run(3);
        assert!(
            o1.iter().zip(&o2).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{}",
            t.name
        );
        assert!(
            r1.iter().zip(&r2).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{}",
            t.name
        );
    }
}

#[test]
fn saved_state_continues_bit_for_bit() {
    for t in tasks() {
        let (n, d) = (6, t.obs_dim);
        let mut a = make(t.name, n).unwrap();
        rollout(a.as_mut(), 5, t.max_steps as usize - 3);
        let state = a.save_state().expect("tasks support save_state");
        let mut b = make(t.name, n).unwrap();
        b.load_state(&state).unwrap();
        let act = vec![0.7; n * t.act_dim];
        let (mut oa, mut ob) = (StepOut::new(n, d, 0), StepOut::new(n, d, 0));
        for _ in 0..10 {
            a.step(&act, &mut oa);
            b.step(&act, &mut ob);
            assert_eq!(oa.obs, ob.obs, "{}", t.name);
            assert_eq!(oa.reward, ob.reward);
            assert_eq!(oa.episodes, ob.episodes);
        }
        assert!(
            make(t.name, n + 1).unwrap().load_state(&state).is_err(),
            "size mismatch is refused"
        );
        assert!(
            b.load_state(&state[..state.len() - 1]).is_err(),
            "truncated state is refused"
        );
    }
}

#[test]
fn training_envs_start_out_of_lockstep_and_eval_envs_run_full_episodes() {
    let info = fastgrasp_tasks::task_info("cartpole-swingup").unwrap();
    let first_lengths = |mut env: Box<dyn VecEnv>| {
        let (n, d) = (env.num_envs(), env.obs_dim());
        let mut obs = vec![0.0; n * d];
        env.reset(2, &mut obs, &mut []);
        let mut out = StepOut::new(n, d, 0);
        let mut lengths = vec![0u32; n];
        for _ in 0..info.max_steps {
            env.step(&vec![0.0; n], &mut out);
            for e in &out.episodes {
                if lengths[e.env] == 0 {
                    lengths[e.env] = e.length;
                }
            }
        }
        lengths
    };
    let train = first_lengths(make("cartpole-swingup", 16).unwrap());
    let distinct: std::collections::BTreeSet<u32> = train.iter().copied().collect();
    assert!(
        distinct.len() >= 12,
        "first episodes end at spread-out steps: {train:?}"
    );
    assert!(train.iter().all(|&l| (1..=info.max_steps).contains(&l)));
    let eval = first_lengths(fastgrasp_tasks::make_eval("cartpole-swingup", 4).unwrap());
    assert_eq!(
        eval,
        vec![info.max_steps; 4],
        "evaluation episodes run the full 10 s"
    );
}
