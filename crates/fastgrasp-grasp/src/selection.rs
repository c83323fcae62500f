//! Grasp guidance selection (§IV-C): filter, score and pick the argmax among candidates, in one of
//! the modes compared by the paper (ES = ours, GDC/GWC ablations of Table II, random, FS of Table I).
//!
//! Pipeline per call: executability (rotation only) → keypoints by MuJoCo FK → collision → score.
//! A candidate that fails a filter is not scored unless `score_rejected`. Ties go to the lowest
//! index. When no candidate passes and `fallback_unfiltered` is set, the best of *all* candidates
//! is chosen and `fell_back` is reported. [`Selector`] reuses every buffer: in every mode
//! a call allocates nothing once it has seen a cloud and candidate list of the same size.

use nalgebra::Vector3;
use serde::Serialize;

use crate::filters::{self, CollisionCheck, ExecutabilityCheck, FilterParams};
use crate::force_closure::{ForceClosure, ForceClosureParams};
use crate::grasp::{Frame, Grasp};
use crate::hand_kinematics::{HandKinematics, KinematicsError};
use crate::point_cloud::{CloudError, PointCloud};
use crate::quality::{self, EnvelopmentScores};

/// How candidates are scored (and whether they are filtered).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SelectionMode {
    /// Ours: filters, then eq. (4) `(Σ GWC_k·GDC_k)·GDC_thumb`.
    Es,
    /// Ablation "w/o GWC": filters, then `(Σ GDC_k)·GDC_thumb` (eq. 4 with GWC_k = 1).
    GdcOnly,
    /// Ablation "w/o GDC": filters, then `Σ GWC_k` (eq. 4 with GDC_k = GDC_thumb = 1).
    GwcOnly,
    /// No filter, no score: a uniformly random candidate (seeded).
    Random,
    /// Baseline TS+FS: filters, then the Ferrari–Canny ε of [`crate::force_closure`].
    Fs,
}

impl SelectionMode {
    /// Parse the CLI spelling: `es`, `gdc`, `gwc`, `random`, `fs`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "es" => Some(Self::Es),
            "gdc" => Some(Self::GdcOnly),
            "gwc" => Some(Self::GwcOnly),
            "random" => Some(Self::Random),
            "fs" => Some(Self::Fs),
            _ => None,
        }
    }

    /// The CLI spelling.
    pub fn name(self) -> &'static str {
        match self {
            Self::Es => "es",
            Self::GdcOnly => "gdc",
            Self::GwcOnly => "gwc",
            Self::Random => "random",
            Self::Fs => "fs",
        }
    }

    /// Whether the filters decide eligibility in this mode.
    pub fn filters(self) -> bool {
        !matches!(self, Self::Random)
    }
}

/// Selection parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelectionParams {
    /// Executability and collision filter parameters.
    pub filters: FilterParams,
    /// FS baseline parameters.
    pub force_closure: ForceClosureParams,
    /// Score candidates that failed a filter too (for reports). Default false (faster).
    pub score_rejected: bool,
    /// When nothing passes the filters, pick the best executable (forward) candidate, or the
    /// best of all when none is executable. Default true.
    pub fallback_unfiltered: bool,
    /// In that fallback, take the forward candidate whose hand stays highest above the
    /// object's lowest point (the least table penetration) instead of the best-scoring one.
    /// Default false.
    pub fallback_by_clearance: bool,
    /// Seed of the random mode (the k-th call uses stream index k). Default 0.
    pub seed: u64,
}

impl Default for SelectionParams {
    fn default() -> Self {
        Self {
            filters: FilterParams::default(),
            force_closure: ForceClosureParams::default(),
            score_rejected: false,
            fallback_unfiltered: true,
            fallback_by_clearance: false,
            seed: 0,
        }
    }
}

/// Errors of [`Selector::select`].
#[derive(Debug, thiserror::Error)]
pub enum SelectError {
    /// Bad cloud.
    #[error(transparent)]
    Cloud(#[from] CloudError),
    /// Bad candidate (index given).
    #[error("candidate {index} is invalid")]
    Candidate {
        /// Candidate row.
        index: usize,
        /// What is wrong.
        source: KinematicsError,
    },
    /// No candidates.
    #[error("no grasp candidates were given; pass at least one (K ≥ 1)")]
    NoCandidates,
    /// `robot_dir` or `up` is zero or non-finite.
    #[error("{name} must be a finite non-zero 3-vector (got {value:?})")]
    BadDirection {
        /// Which vector.
        name: &'static str,
        /// Its value.
        value: [f64; 3],
    },
}

/// Per-candidate outcome.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CandidateResult {
    /// Executability filter.
    pub executability: ExecutabilityCheck,
    /// Collision filter (`None` when executability already failed and nothing else was needed).
    pub collision: Option<CollisionCheck>,
    /// Both filters passed.
    pub passed: bool,
    /// Envelopment scores (ES/GDC/GWC modes; `None` when not scored).
    pub envelopment: Option<EnvelopmentScores>,
    /// FS ε (FS mode; `None` when not scored).
    pub epsilon: Option<f64>,
    /// The mode's score used for the argmax (`None` when not scored).
    pub score: Option<f64>,
}

/// Result of one selection (borrows the selector's buffers).
#[derive(Debug, Serialize)]
pub struct Selection<'a> {
    /// Mode used.
    pub mode: SelectionMode,
    /// Chosen candidate index (`None` only when nothing passed and fallback is off).
    pub chosen: Option<usize>,
    /// True when the choice ignored the filters because none passed.
    pub fell_back: bool,
    /// Number of candidates that passed both filters.
    pub n_passed: usize,
    /// Per-candidate outcomes, candidate order.
    pub candidates: &'a [CandidateResult],
}

impl Selection<'_> {
    /// Indices of the `k` candidates the guidance refinement works on (§IV-C choice, then
    /// `[pipeline.select.refine] top_k`): the chosen one first, then the best-scoring
    /// candidates that passed the filters, then the best-scoring others (descending score,
    /// unscored last). Empty when nothing was chosen; at most `k.max(1)` long.
    pub fn top_k(&self, k: usize) -> Vec<usize> {
        let Some(chosen) = self.chosen else {
            return Vec::new();
        };
        let c = self.candidates;
        let mut rest: Vec<usize> = (0..c.len()).filter(|&i| i != chosen).collect();
        rest.sort_by(|&a, &b| {
            c[b].passed.cmp(&c[a].passed).then(
                c[b].score
                    .unwrap_or(f64::NEG_INFINITY)
                    .total_cmp(&c[a].score.unwrap_or(f64::NEG_INFINITY)),
            )
        });
        std::iter::once(chosen).chain(rest).take(k.max(1)).collect()
    }
}

/// Selects a guidance grasp; owns the kinematics and every buffer.
pub struct Selector {
    /// Parameters (change freely between calls).
    pub params: SelectionParams,
    kin: HandKinematics,
    cloud: PointCloud,
    results: Vec<CandidateResult>,
    fc: ForceClosure,
    calls: u64,
}

fn unit(name: &'static str, v: &Vector3<f64>) -> Result<Vector3<f64>, SelectError> {
    let bad = SelectError::BadDirection {
        name,
        value: [v.x, v.y, v.z],
    };
    if !v.iter().all(|x| x.is_finite()) {
        return Err(bad);
    }
    v.try_normalize(1e-12).ok_or(bad)
}

/// Score of a mode from envelopment scores.
fn mode_score(mode: SelectionMode, s: &EnvelopmentScores) -> f64 {
    match mode {
        SelectionMode::GdcOnly => quality::quality(&[1.0; 3], &s.gdc, s.gdc_thumb),
        SelectionMode::GwcOnly => quality::quality(&s.gwc, &[1.0; 3], 1.0),
        _ => s.quality,
    }
}

impl Selector {
    /// A selector on the project's LEAP MJCF.
    pub fn new(params: SelectionParams) -> Result<Self, KinematicsError> {
        Ok(Self {
            params,
            kin: HandKinematics::new()?,
            cloud: PointCloud::default(),
            results: Vec::new(),
            fc: ForceClosure::new(params.force_closure),
            calls: 0,
        })
    }

    /// Select among `candidates` for object cloud `points` (N×3, m), all in frame `F`, with
    /// `robot_dir` the object→robot normal in `F` (any length).
    pub fn select<F: Frame>(
        &mut self,
        points: &[[f64; 3]],
        candidates: &[Grasp<F>],
        mode: SelectionMode,
        robot_dir: Vector3<f64>,
    ) -> Result<Selection<'_>, SelectError> {
        if candidates.is_empty() {
            return Err(SelectError::NoCandidates);
        }
        self.cloud.set_rows(points);
        self.cloud.validate()?;
        for (index, g) in candidates.iter().enumerate() {
            g.validate().map_err(|e| SelectError::Candidate {
                index,
                source: e.into(),
            })?;
        }
        let p = self.params;
        let robot_dir = unit("robot_dir", &robot_dir)?;
        let up = unit("up", &p.filters.collision.up)?;
        let reference =
            filters::forward_reference(&robot_dir, &p.filters.executability.reference_thumb_dir);
        let object_lowest = filters::object_lowest(&self.cloud, &up).unwrap_or(0.0);
        if mode == SelectionMode::Fs {
            self.fc.params = p.force_closure;
            self.fc.prepare(&self.cloud);
        }
        let call = self.calls;
        self.calls += 1;

        self.results.clear();
        let mut n_passed = 0;
        for (index, g) in candidates.iter().enumerate() {
            let ex = filters::executability(
                &g.rotation_matrix(),
                &robot_dir,
                &reference,
                &p.filters.executability,
            );
            let need_kp = ex.pass || p.score_rejected || !mode.filters();
            let mut r = CandidateResult {
                executability: ex,
                collision: None,
                passed: false,
                envelopment: None,
                epsilon: None,
                score: None,
            };
            if need_kp {
                let kp = self
                    .kin
                    .keypoints(g)
                    .map_err(|source| SelectError::Candidate { index, source })?;
                let col = filters::collision(&kp, object_lowest, &up, &p.filters.collision);
                r.collision = Some(col);
                r.passed = ex.pass && col.pass;
                if (r.passed || p.score_rejected) && mode != SelectionMode::Random {
                    self.score_into(&mut r, &kp, mode);
                }
            }
            n_passed += r.passed as usize;
            self.results.push(r);
        }

        let (chosen, fell_back) = if mode == SelectionMode::Random {
            use rand::RngExt;
            let mut rng =
                fastgrasp_core::seeded_rng(p.seed, fastgrasp_core::SeedStream::Policy, call);
            (Some(rng.random_range(0..candidates.len())), false)
        } else {
            match argmax(&self.results, true) {
                Some(i) => (Some(i), false),
                None if p.fallback_unfiltered && p.fallback_by_clearance => {
                    let mut best: Option<(usize, f64)> = None;
                    for (i, r) in self.results.iter().enumerate() {
                        if let (true, Some(c)) = (r.executability.pass, r.collision) {
                            let clearance = c.hand_lowest_m - c.object_lowest_m;
                            if best.is_none_or(|(_, b)| clearance > b) {
                                best = Some((i, clearance));
                            }
                        }
                    }
                    match best {
                        Some((i, _)) => (Some(i), true),
                        None => (argmax_where(&self.results, |_| true), true),
                    }
                }
                None if p.fallback_unfiltered => {
                    // Score every candidate (keypoints again: the batch is rare and small).
                    for (index, g) in candidates.iter().enumerate() {
                        if self.results[index].score.is_none() {
                            let kp = self
                                .kin
                                .keypoints(g)
                                .map_err(|source| SelectError::Candidate { index, source })?;
                            let mut r = self.results[index];
                            self.score_into(&mut r, &kp, mode);
                            self.results[index] = r;
                        }
                    }
                    // Prefer a forward (executable) grasp that only failed the collision
                    // filter over one the arm cannot reach at all.
                    let forward = argmax_where(&self.results, |r| r.executability.pass);
                    (forward.or(argmax(&self.results, false)), true)
                }
                None => (None, false),
            }
        };
        Ok(Selection {
            mode,
            chosen,
            fell_back,
            n_passed,
            candidates: &self.results,
        })
    }

    fn score_into<F: Frame>(
        &mut self,
        r: &mut CandidateResult,
        kp: &crate::HandKeypoints<F>,
        mode: SelectionMode,
    ) {
        if mode == SelectionMode::Fs {
            let e = self.fc.score(&self.cloud, &kp.tips()).epsilon;
            r.epsilon = Some(e);
            r.score = Some(e);
        } else {
            let s = quality::envelopment(&self.cloud, kp);
            r.envelopment = Some(s);
            r.score = Some(mode_score(mode, &s));
        }
    }
}

/// Index of the highest score (first on ties) among candidates that passed (or all, when
/// `passed_only` is false) and were scored.
fn argmax(results: &[CandidateResult], passed_only: bool) -> Option<usize> {
    argmax_where(results, |r| !passed_only || r.passed)
}

/// Index of the highest score (first on ties) among scored candidates that satisfy `keep`.
fn argmax_where(
    results: &[CandidateResult],
    keep: impl Fn(&CandidateResult) -> bool,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, r) in results.iter().enumerate() {
        if !keep(r) {
            continue;
        }
        if let Some(s) = r.score
            && best.is_none_or(|(_, b)| s > b)
        {
            best = Some((i, s));
        }
    }
    best.map(|b| b.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::{HAND_DOF, WorldFrame};

    /// A 5 × 5 × 12 cm box (a bottle) standing on a table at z = 0.75, centred at x = 0,
    /// y = 0.5 (world, m), sampled on a 6 × 6 × 13 lattice.
    fn bottle() -> Vec<[f64; 3]> {
        let mut v = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..13 {
                    let f = |a: usize| -0.025 + 0.01 * a as f64;
                    v.push([f(i), 0.5 + f(j), 0.75 + 0.01 * k as f64]);
                }
            }
        }
        v
    }

    /// Palm orientation with palm normal `normal`, thumb `thumb` (unit, orthogonal) as columns.
    fn palm(normal: Vector3<f64>, thumb: Vector3<f64>) -> nalgebra::Matrix3<f64> {
        let z = -normal;
        nalgebra::Matrix3::from_columns(&[thumb.cross(&z), thumb, z])
    }

    /// A grasp whose palm centre site sits at `centre` (world, m).
    fn grasp_at(
        r: nalgebra::Matrix3<f64>,
        centre: Vector3<f64>,
        qpos: [f64; HAND_DOF],
    ) -> Grasp<WorldFrame> {
        let local = Vector3::new(-0.049, -0.0355, -0.035);
        Grasp::from_matrix(centre - r * local, &r, qpos)
    }

    fn closed() -> [f64; HAND_DOF] {
        let mut q = [0.0; HAND_DOF];
        for f in 0..3 {
            q[4 * f] = 0.8;
            q[4 * f + 2] = 0.6;
        }
        q[12] = 1.2;
        q[14] = 0.6;
        q
    }

    #[test]
    fn es_prefers_the_enveloping_grasp_and_rejects_rear_and_low_ones() {
        let mut sel = Selector::new(SelectionParams {
            score_rejected: true,
            ..Default::default()
        })
        .unwrap();
        let side = palm(Vector3::y(), Vector3::z()); // from the robot side, thumb up
        let far = grasp_at(side, Vector3::new(0.0, 0.40, 0.83), [0.0; HAND_DOF]);
        let near = grasp_at(side, Vector3::new(0.0, 0.47, 0.83), closed());
        // Rear: on the far side of the bottle, palm normal −y (toward the robot).
        let rear = grasp_at(
            palm(-Vector3::y(), Vector3::z()),
            Vector3::new(0.0, 0.53, 0.83),
            closed(),
        );
        // Low: the enveloping pose 6 cm lower, ring finger below the table top.
        let low = grasp_at(side, Vector3::new(0.0, 0.47, 0.77), closed());
        let cands = [far, rear, near, low];
        let s = sel
            .select(
                &bottle(),
                &cands,
                SelectionMode::Es,
                Vector3::new(0.0, -1.0, 0.0),
            )
            .unwrap();
        let c = s.candidates;
        assert!(
            c[0].passed && c[2].passed,
            "forward grasps must pass: {:?}",
            [c[0], c[2]]
        );
        assert!(
            !c[1].executability.pass
                && (c[1].executability.approach_angle_rad - std::f64::consts::PI).abs() < 1e-9,
            "rear grasp: {:?}",
            c[1]
        );
        assert!(
            c[3].executability.pass && !c[3].collision.unwrap().pass,
            "low grasp: {:?}",
            c[3]
        );
        let (q_far, q_near) = (c[0].score.unwrap(), c[2].score.unwrap());
        assert!(
            q_near > q_far + 0.5,
            "enveloping grasp quality {q_near} should clearly beat the far one {q_far}"
        );
        assert_eq!((s.chosen, s.n_passed), (Some(2), 2));
        // FS on the same scene scores every passing candidate with a finite ε ≥ 0.
        let s = sel
            .select(
                &bottle(),
                &cands,
                SelectionMode::Fs,
                Vector3::new(0.0, -1.0, 0.0),
            )
            .unwrap();
        assert!(
            s.candidates
                .iter()
                .all(|r| r.epsilon.is_some_and(|e| e.is_finite() && e >= 0.0))
        );
    }

    #[test]
    fn fallback_random_and_errors() {
        let mut sel = Selector::new(SelectionParams::default()).unwrap();
        let rear = grasp_at(
            palm(-Vector3::y(), Vector3::z()),
            Vector3::new(0.0, 0.53, 0.83),
            closed(),
        );
        let s = sel
            .select(
                &bottle(),
                &[rear, rear],
                SelectionMode::Es,
                Vector3::new(0.0, -1.0, 0.0),
            )
            .unwrap();
        assert!(s.fell_back && s.chosen == Some(0) && s.n_passed == 0);
        // Nothing passes, but a forward grasp that only fails the collision filter (its hand
        // 1 m below the table) is preferred over the rear one with a better score.
        let low_forward = grasp_at(
            palm(Vector3::y(), Vector3::z()),
            Vector3::new(0.0, 0.47, -1.0),
            closed(),
        );
        let s = sel
            .select(
                &bottle(),
                &[rear, low_forward],
                SelectionMode::Es,
                Vector3::new(0.0, -1.0, 0.0),
            )
            .unwrap();
        assert!(s.fell_back && s.n_passed == 0);
        assert!(s.candidates[1].executability.pass && !s.candidates[1].passed);
        assert_eq!(s.chosen, Some(1));
        sel.params.fallback_unfiltered = false;
        let s = sel
            .select(
                &bottle(),
                &[rear],
                SelectionMode::Es,
                Vector3::new(0.0, -1.0, 0.0),
            )
            .unwrap();
        assert_eq!(s.chosen, None);
        let s = sel
            .select(
                &bottle(),
                &[rear; 5],
                SelectionMode::Random,
                Vector3::new(0.0, -1.0, 0.0),
            )
            .unwrap();
        assert!(s.chosen.unwrap() < 5);
        assert!(matches!(
            sel.select(&[], &[rear], SelectionMode::Es, Vector3::y()),
            Err(SelectError::Cloud(_))
        ));
        assert!(matches!(
            sel.select(&bottle(), &[rear], SelectionMode::Es, Vector3::zeros()),
            Err(SelectError::BadDirection { .. })
        ));
        let mut nan = rear;
        nan.qpos[2] = f64::NAN;
        assert!(matches!(
            sel.select(&bottle(), &[rear, nan], SelectionMode::Es, Vector3::y()),
            Err(SelectError::Candidate { index: 1, .. })
        ));
    }

    #[test]
    fn ablation_scores_follow_eq4_with_factors_set_to_one() {
        let s = EnvelopmentScores {
            gwc: [0.5, 0.2, 0.0],
            gdc: [1.0, 0.5, 0.25],
            gdc_thumb: 0.8,
            quality: 0.0,
        };
        assert!((mode_score(SelectionMode::GwcOnly, &s) - 0.7).abs() < 1e-12);
        assert!((mode_score(SelectionMode::GdcOnly, &s) - 1.75 * 0.8).abs() < 1e-12);
        assert_eq!(SelectionMode::parse("GDC"), Some(SelectionMode::GdcOnly));
        assert_eq!(SelectionMode::parse("x"), None);
    }

    /// With `fallback_by_clearance`, of two forward grasps that both fail the collision filter
    /// (hands 1.0 m and 0.3 m below the bottle's base) the one 0.3 m below is chosen.
    #[test]
    fn clearance_fallback_takes_the_highest_hand() {
        let params = SelectionParams {
            fallback_by_clearance: true,
            ..Default::default()
        };
        let mut sel = Selector::new(params).unwrap();
        let at = |z: f64| {
            grasp_at(
                palm(Vector3::y(), Vector3::z()),
                Vector3::new(0.0, 0.47, z),
                closed(),
            )
        };
        for order in [[at(-1.0), at(-0.3)], [at(-0.3), at(-1.0)]] {
            let s = sel
                .select(
                    &bottle(),
                    &order,
                    SelectionMode::Es,
                    Vector3::new(0.0, -1.0, 0.0),
                )
                .unwrap();
            assert!(s.fell_back && s.n_passed == 0);
            let chosen = s.chosen.unwrap();
            assert_eq!(order[chosen].pos, at(-0.3).pos, "chose the hand 1 m below");
        }
    }

    /// The refinement's ranking: the choice first, then passed candidates by descending score,
    /// then failed ones by score, unscored last; nothing without a choice.
    #[test]
    fn top_k_puts_the_choice_first_then_passed_by_score() {
        let r = |passed: bool, score: Option<f64>| CandidateResult {
            executability: ExecutabilityCheck {
                approach_angle_rad: 0.0,
                rotation_angle_rad: 0.0,
                pass: passed,
            },
            collision: None,
            passed,
            envelopment: None,
            epsilon: None,
            score,
        };
        let c = [
            r(false, Some(9.0)),
            r(true, Some(1.0)),
            r(true, Some(3.0)),
            r(false, None),
            r(true, Some(2.0)),
        ];
        let s = Selection {
            mode: SelectionMode::Es,
            chosen: Some(4),
            fell_back: false,
            n_passed: 3,
            candidates: &c,
        };
        assert_eq!(s.top_k(1), vec![4]);
        assert_eq!(s.top_k(0), vec![4], "k = 0 still gives the choice");
        assert_eq!(s.top_k(3), vec![4, 2, 1]);
        assert_eq!(s.top_k(9), vec![4, 2, 1, 0, 3]);
        let none = Selection { chosen: None, ..s };
        assert!(none.top_k(3).is_empty());
    }
}
