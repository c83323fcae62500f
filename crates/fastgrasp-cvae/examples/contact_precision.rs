//! How precise must a generated grasp be to pass validation? Valid dataset grasps of held-out
//! objects perturbed by Gaussian noise — the palm position (σ mm, isotropic), the palm
//! rotation (σ deg about a random axis) or the 16 joints (σ rad each), one at a time — and
//! validated with the same 6-direction MuJoCo test `cvae eval` uses. The CVAE's own errors
//! (validation loss) are centimetres and tenths of a radian: this table says what that costs.
//! `cargo run --release -p fastgrasp-cvae --example contact_precision -- DATASET [PER_OBJECT]`
//! (default `data/grasps/test-table`, 3 grasps per object).
use fastgrasp_core::{SeedStream, seeded_rng};
use fastgrasp_cvae::dataset::GraspDataset;
use fastgrasp_grasp::{Grasp, ObjectFrame};
use fastgrasp_synth::{ValidationParams, Validator};
use nalgebra::{Rotation3, Unit, Vector3};
use rand::RngExt;

fn gauss<R: rand::Rng>(rng: &mut R) -> f64 {
    // Box–Muller.
    let u: f64 = rng.random_range(1e-12..1.0);
    let v: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .cloned()
        .unwrap_or_else(|| "data/grasps/test-table".into());
    let per: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let ds = GraspDataset::load(std::path::Path::new(&dir)).unwrap();
    let models = fastgrasp_objects::default_set(0).unwrap();
    // (label, position σ m, rotation σ rad, joint σ rad)
    let conds: Vec<(String, f64, f64, f64)> = [0.0, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0]
        .iter()
        .map(|&mm| (format!("position σ {mm} mm"), mm * 1e-3, 0.0, 0.0))
        .chain(
            [2.0, 5.0, 10.0, 20.0]
                .iter()
                .map(|&d: &f64| (format!("rotation σ {d}°"), 0.0, d.to_radians(), 0.0)),
        )
        .chain(
            [0.02, 0.05, 0.1, 0.2]
                .iter()
                .map(|&q| (format!("joints σ {q} rad"), 0.0, 0.0, q)),
        )
        .collect();
    let mut valid = vec![0usize; conds.len()];
    let mut pen_fail = vec![0usize; conds.len()];
    let mut total = 0usize;
    for o in &ds.objects {
        let Some(model) = models.iter().find(|m| m.id == o.id) else {
            continue;
        };
        let mut v = Validator::new(model, &ValidationParams::default()).unwrap();
        let mut rng = seeded_rng(0, SeedStream::Misc, o.index as u64);
        for i in 0..o.len().min(per) {
            let g =
                Grasp::<ObjectFrame>::from_rot6d(Vector3::from(o.pos[i]), o.rot6d[i], o.qpos[i]);
            total += 1;
            for (c, (_, sp, sr, sq)) in conds.iter().enumerate() {
                let dp = Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)) * *sp;
                let axis = Unit::new_normalize(Vector3::new(
                    gauss(&mut rng),
                    gauss(&mut rng),
                    gauss(&mut rng),
                ));
                let dr = Rotation3::from_axis_angle(&axis, gauss(&mut rng) * sr);
                let mut q = g.qpos;
                for x in q.iter_mut() {
                    *x += gauss(&mut rng) * sq;
                }
                let rot = dr.into_inner() * g.rotation_matrix();
                let h = Grasp::<ObjectFrame>::from_matrix(g.pos + dp, &rot, q);
                let r = v.validate(&h);
                valid[c] += r.valid as usize;
                pen_fail[c] += (r.fail_reason
                    == fastgrasp_synth::validation::FailReason::Penetration)
                    as usize;
            }
        }
        eprint!(".");
    }
    eprintln!();
    println!(
        "{total} valid dataset grasps of {} objects ({dir}), {per} per object\n",
        ds.objects.len()
    );
    println!("| perturbation | still valid | failed on penetration (> 2 mm) |\n|---|---|---|");
    for (c, (label, ..)) in conds.iter().enumerate() {
        println!(
            "| {label} | {:.1} % | {:.1} % |",
            100.0 * valid[c] as f64 / total as f64,
            100.0 * pen_fail[c] as f64 / total as f64
        );
    }
}
