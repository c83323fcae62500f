//! Properties of the running observation normaliser over arbitrary observation streams
//! (proptest): statistics merged batch by batch equal the whole sample's (mean and population
//! variance, relative 1e-9), the variance never goes negative, the merged statistics pass the
//! checkpoint validation, and every normalised value is finite and inside ±clip.

use fastgrasp_rl::RunningNormalizer;
use proptest::prelude::*;

/// 1–6 features, 1–40 rows of observations in ±1e3 (with some constant features: zero
/// variance, the `eps` path), cut into 1–6 batches.
fn stream() -> impl Strategy<Value = (usize, Vec<f32>, Vec<usize>)> {
    (1usize..=6, 1usize..=40).prop_flat_map(|(d, rows)| {
        (
            Just(d),
            prop::collection::vec(
                prop_oneof![4 => -1e3f32..1e3f32, 1 => Just(7.5f32)],
                d * rows,
            ),
            prop::collection::vec(1usize..=rows, 0..5),
        )
    })
}

/// The whole sample's per-feature mean and population variance, in f64.
fn whole(d: usize, x: &[f32]) -> (Vec<f64>, Vec<f64>) {
    let n = (x.len() / d) as f64;
    let mean: Vec<f64> = (0..d)
        .map(|i| x.iter().skip(i).step_by(d).map(|&v| v as f64).sum::<f64>() / n)
        .collect();
    let var = (0..d)
        .map(|i| {
            x.iter()
                .skip(i)
                .step_by(d)
                .map(|&v| (v as f64 - mean[i]).powi(2))
                .sum::<f64>()
                / n
        })
        .collect();
    (mean, var)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn batched_updates_equal_the_whole_sample_and_stay_valid(
        (d, x, cuts) in stream(),
        clip in prop_oneof![Just(0.0f64), 0.5f64..10.0],
    ) {
        let rows = x.len() / d;
        let mut cut: Vec<usize> = cuts.into_iter().chain([0, rows]).collect();
        cut.sort_unstable();
        cut.dedup();
        let mut n = RunningNormalizer::new(d).with_clip(clip);
        for w in cut.windows(2) {
            n.update(&x[w[0] * d..w[1] * d]);
        }
        prop_assert_eq!(n.count as usize, rows);
        let (mean, var) = whole(d, &x);
        for i in 0..d {
            let scale = 1.0 + mean[i].abs();
            prop_assert!((n.mean[i] - mean[i]).abs() <= 1e-9 * scale, "mean[{}] {} vs {}", i, n.mean[i], mean[i]);
            prop_assert!(n.var[i] >= 0.0, "var[{}] = {} < 0", i, n.var[i]);
            prop_assert!((n.var[i] - var[i]).abs() <= 1e-9 * (1.0 + var[i]) * scale, "var[{}] {} vs {}", i, n.var[i], var[i]);
        }
        prop_assert!(n.validate(d).is_ok(), "{:?}", n.validate(d));
        let z = n.normalize(&x);
        prop_assert_eq!(z.len(), x.len());
        let bound = if clip > 0.0 { clip } else { f64::INFINITY };
        for &v in &z {
            prop_assert!(v.is_finite(), "normalised value {}", v);
            prop_assert!((v as f64).abs() <= bound + 1e-6, "normalised value {} outside ±{}", v, bound);
        }
    }
}
