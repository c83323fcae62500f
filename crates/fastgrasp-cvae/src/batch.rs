//! Training batches: `objects_per_batch` objects, each with one augmented cloud (one PointNet
//! pass) and `grasps_per_object` of its grasps rotated with that cloud (`augment.rs`).

use crate::augment::{normal, partial_view, yaw_and_jitter};
use crate::cloud::{CloudScratch, centroid, push_network_input, resample_into};
use crate::config::{CloudKind, CvaeConfig};
use crate::dataset::ObjectGrasps;
use crate::grasp_vec::{GRASP_DIM, JOINTS, POS, ROT, rotate_yaw};
use crate::stats::GraspStats;
use rand::RngExt;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// FPS subsets precomputed per object (different random starts) for full-cloud training.
pub const SUBSETS_PER_OBJECT: usize = 4;

/// One object ready for batching.
#[derive(Debug, Clone)]
pub struct PreparedObject {
    pub id: String,
    /// The dataset cloud (object frame, m).
    pub cloud: Vec<[f64; 3]>,
    /// N-point FPS subsets of `cloud`.
    pub subsets: Vec<Vec<[f64; 3]>>,
    /// g with the position in the object frame (not centred).
    pub grasps: Vec<[f64; GRASP_DIM]>,
}

impl PreparedObject {
    /// Prepare `o` for clouds of `n` points; FPS starts drawn from `rng`.
    pub fn new(o: &ObjectGrasps, n: usize, rng: &mut ChaCha8Rng) -> Self {
        let mut scratch = CloudScratch::default();
        let subsets = (0..SUBSETS_PER_OBJECT)
            .map(|_| {
                let start = rng.random_range(0..o.cloud.len());
                let mut out = Vec::new();
                resample_into(&o.cloud, n, start, &mut scratch, &mut out);
                out
            })
            .collect();
        let grasps = (0..o.len())
            .map(|i| {
                let mut v = [0.0; GRASP_DIM];
                v[POS].copy_from_slice(&o.pos[i]);
                v[ROT].copy_from_slice(&o.rot6d[i]);
                v[JOINTS].copy_from_slice(&o.qpos[i]);
                v
            })
            .collect();
        PreparedObject {
            id: o.id.clone(),
            cloud: o.cloud.clone(),
            subsets,
            grasps,
        }
    }
}

/// An augmented cloud: N points, the centroid before augmentation (the yaw centre), the
/// centroid after, and the yaw (rad).
pub struct AugmentedCloud {
    pub points: Vec<[f64; 3]>,
    pub centre: [f64; 3],
    pub centroid: [f64; 3],
    pub yaw: f64,
}

/// Draw one augmented cloud of `o` (see `augment.rs`).
pub fn augmented_cloud(
    o: &PreparedObject,
    cfg: &CvaeConfig,
    rng: &mut ChaCha8Rng,
    scratch: &mut CloudScratch,
) -> AugmentedCloud {
    let n = cfg.model.pointnet.points;
    let mut points = match cfg.augment.cloud {
        CloudKind::Full => o.subsets[rng.random_range(0..o.subsets.len())].clone(),
        CloudKind::Partial => {
            let vis = partial_view(&o.cloud, &cfg.augment, rng);
            let mut out = Vec::with_capacity(n);
            let start = rng.random_range(0..vis.len());
            resample_into(&vis, n, start, scratch, &mut out);
            out
        }
    };
    let centre = centroid(&points);
    let yaw = if cfg.augment.random_yaw {
        rng.random_range(0.0..std::f64::consts::TAU)
    } else {
        0.0
    };
    yaw_and_jitter(&mut points, &centre, yaw, cfg.augment.jitter_std_m, rng);
    let c = centroid(&points);
    AugmentedCloud {
        points,
        centre,
        centroid: c,
        yaw,
    }
}

/// g of an object-frame grasp for an augmented cloud: centred on the augmented centroid, rotated
/// by its yaw.
pub fn grasp_for_cloud(g: &[f64; GRASP_DIM], a: &AugmentedCloud) -> [f64; GRASP_DIM] {
    let mut v = *g;
    for (x, c) in v.iter_mut().zip(&a.centre) {
        *x -= c;
    }
    rotate_yaw(&mut v, a.yaw);
    for (x, (c, m)) in v.iter_mut().zip(a.centre.iter().zip(&a.centroid)) {
        *x += c - m;
    }
    v
}

/// Host-side batch tensors.
#[derive(Debug, Default, Clone)]
pub struct Batch {
    /// [O, N, 3] centred, scaled points.
    pub points: Vec<f32>,
    pub num_objects: usize,
    /// [M] cloud row of each grasp.
    pub object: Vec<i64>,
    /// [M, 25] normalised g.
    pub g: Vec<f32>,
    /// [M, L] standard normal draws.
    pub eps: Vec<f32>,
}

impl Batch {
    /// Number of grasps M.
    pub fn len(&self) -> usize {
        self.object.len()
    }

    /// No grasps.
    pub fn is_empty(&self) -> bool {
        self.object.is_empty()
    }
}

/// A batch of `objects` (indices into `prepared`), `per_object` grasps each (without
/// replacement while the object has enough, with replacement beyond; `None`: all its grasps).
pub fn make_batch(
    prepared: &[PreparedObject],
    objects: &[usize],
    per_object: Option<usize>,
    cfg: &CvaeConfig,
    stats: &GraspStats,
    rng: &mut ChaCha8Rng,
    scratch: &mut CloudScratch,
) -> Batch {
    let mut b = Batch {
        num_objects: objects.len(),
        ..Default::default()
    };
    let scale = cfg.model.pointnet.input_scale_m;
    let mut idx = Vec::new();
    for (row, &oi) in objects.iter().enumerate() {
        let o = &prepared[oi];
        let a = augmented_cloud(o, cfg, rng, scratch);
        push_network_input(&a.points, &a.centroid, scale, &mut b.points);
        idx.clear();
        idx.extend(0..o.grasps.len());
        idx.shuffle(rng);
        let k = per_object.unwrap_or(o.grasps.len());
        for j in 0..k {
            let gi = if j < idx.len() {
                idx[j]
            } else {
                rng.random_range(0..o.grasps.len())
            };
            let v = grasp_for_cloud(&o.grasps[gi], &a);
            b.g.extend_from_slice(&stats.normalise(&v));
            b.object.push(row as i64);
        }
    }
    let l = cfg.model.latent_dim;
    b.eps = (0..b.object.len() * l)
        .map(|_| normal(rng) as f32)
        .collect();
    b
}
