//! The velocity-level QP of the Burgess et al. / NEO (Haviland 2022) controller, solved with
//! Clarabel (pure-Rust interior point). Decision vector x = (u, δ): u = (v_f, ω, q̇₁..q̇₅) the
//! base forward speed (m/s), base yaw rate (rad/s) and arm joint velocities (rad/s), δ ∈ ℝ⁶
//! the task slack. Problem:
//!
//! ```text
//! min  ½ Σ w_u,i u_i² + c_uᵀ u + ½ Σ w_δ,j δ_j²
//! s.t. J u + δ = ν                      (end-effector spatial velocity task, 6 rows)
//!      lo ≤ u ≤ hi                      (velocity limits and joint-limit velocity dampers)
//!      a_kᵀ u ≤ b_k                     (extra dampers, e.g. palm above the table)
//! ```

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Actuated variables: v_f, ω, 5 arm joint velocities.
pub const NU: usize = 7;
/// Task rows: linear (3) then angular (3) velocity of the end effector, world frame.
pub const NT: usize = 6;

/// One instance of the QP (all units SI: m/s, rad/s).
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityQp {
    /// Task Jacobian: row r, column i = ∂(ee velocity)_r/∂u_i.
    pub jac: [[f64; NU]; NT],
    /// Desired ee spatial velocity ν (m/s, rad/s).
    pub nu: [f64; NT],
    /// Quadratic weights of u.
    pub w_u: [f64; NU],
    /// Linear cost of u (e.g. −w·v_nominal, −λ_m ∇m).
    pub c_u: [f64; NU],
    /// Quadratic weights of the slack δ.
    pub w_slack: [f64; NT],
    /// Bounds of u.
    pub lo: [f64; NU],
    pub hi: [f64; NU],
    /// Extra inequality rows aᵀu ≤ b.
    pub ineq: Vec<([f64; NU], f64)>,
}

/// Why the QP gave no solution.
#[derive(Debug, Clone, PartialEq)]
pub struct QpFailure(pub String);

impl VelocityQp {
    /// Solve; returns u (the slack is dropped). Accepts Clarabel's `Solved` and
    /// `AlmostSolved` statuses.
    pub fn solve(&self) -> Result<[f64; NU], QpFailure> {
        let n = NU + NT;
        // P: diagonal, upper triangle in CSC.
        let mut pd = Vec::with_capacity(n);
        pd.extend_from_slice(&self.w_u);
        pd.extend_from_slice(&self.w_slack);
        if pd.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(QpFailure("weights must be finite and > 0".into()));
        }
        let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), pd);
        let mut q = vec![0.0; n];
        q[..NU].copy_from_slice(&self.c_u);
        // Rows: 6 equalities, then u ≤ hi (7), −u ≤ −lo (7), extra rows.
        let m = NT + 2 * NU + self.ineq.len();
        let (mut ri, mut ci, mut v) = (Vec::new(), Vec::new(), Vec::new());
        let mut b = vec![0.0; m];
        for (r, row) in self.jac.iter().enumerate() {
            for (c, &jrc) in row.iter().enumerate() {
                if jrc != 0.0 {
                    ri.push(r);
                    ci.push(c);
                    v.push(jrc);
                }
            }
            ri.push(r);
            ci.push(NU + r);
            v.push(1.0);
            b[r] = self.nu[r];
        }
        for i in 0..NU {
            let (r_hi, r_lo) = (NT + i, NT + NU + i);
            ri.extend([r_hi, r_lo]);
            ci.extend([i, i]);
            v.extend([1.0, -1.0]);
            b[r_hi] = self.hi[i];
            b[r_lo] = -self.lo[i];
        }
        for (k, (a, bk)) in self.ineq.iter().enumerate() {
            let r = NT + 2 * NU + k;
            for (c, &ac) in a.iter().enumerate() {
                if ac != 0.0 {
                    ri.push(r);
                    ci.push(c);
                    v.push(ac);
                }
            }
            b[r] = *bk;
        }
        if v.iter()
            .chain(b.iter())
            .chain(q.iter())
            .any(|x| !x.is_finite())
        {
            return Err(QpFailure("non-finite problem data".into()));
        }
        let a = CscMatrix::new_from_triplets(m, n, ri, ci, v);
        let cones = [
            SupportedConeT::ZeroConeT(NT),
            SupportedConeT::NonnegativeConeT(m - NT),
        ];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(100)
            .build()
            .map_err(|e| QpFailure(format!("settings: {e:?}")))?;
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings)
            .map_err(|e| QpFailure(format!("{e:?}")))?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let x = &solver.solution.x;
                let mut u = [0.0; NU];
                u.copy_from_slice(&x[..NU]);
                if u.iter().all(|x| x.is_finite()) {
                    Ok(u)
                } else {
                    Err(QpFailure("non-finite solution".into()))
                }
            }
            s => Err(QpFailure(format!("{s:?}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base_problem() -> VelocityQp {
        // Task: u_i drives task row i for i < 6 (identity), u_6 drives row 0 as well.
        let mut jac = [[0.0; NU]; NT];
        for (i, row) in jac.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        jac[0][6] = 1.0;
        VelocityQp {
            jac,
            nu: [0.3, -0.2, 0.1, 0.0, 0.05, 0.0],
            w_u: [1.0; NU],
            c_u: [0.0; NU],
            w_slack: [1e4; NT],
            lo: [-10.0; NU],
            hi: [10.0; NU],
            ineq: vec![],
        }
    }

    #[test]
    fn unconstrained_task_is_tracked_with_the_minimum_norm_split() {
        let u = base_problem().solve().unwrap();
        // Row 0: u0 + u6 = 0.3 shared equally (equal weights) → 0.15 each, up to the slack.
        assert!(
            (u[0] - 0.15).abs() < 1e-3 && (u[6] - 0.15).abs() < 1e-3,
            "{u:?}"
        );
        assert!(
            (u[1] + 0.2).abs() < 1e-3 && (u[2] - 0.1).abs() < 1e-3 && (u[4] - 0.05).abs() < 1e-3,
            "{u:?}"
        );
    }

    #[test]
    fn bounds_and_extra_rows_hold_and_the_slack_takes_the_rest() {
        let mut p = base_problem();
        p.hi[1] = 10.0;
        p.lo[1] = -0.05; // row 1 wants −0.2: bounded at −0.05
        p.ineq.push(([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0], 0.02)); // u2 ≤ 0.02 (wants 0.1)
        let u = p.solve().unwrap();
        assert!(
            u[1] >= -0.05 - 1e-6 && (u[1] + 0.05).abs() < 1e-3,
            "u1 = {} (bound −0.05)",
            u[1]
        );
        assert!(
            u[2] <= 0.02 + 1e-6 && (u[2] - 0.02).abs() < 1e-3,
            "u2 = {} (row bound 0.02)",
            u[2]
        );
    }

    #[test]
    fn linear_cost_pulls_the_redundant_variable() {
        // A nominal-speed term −w·v on u6 makes it carry row 0 beyond the even split.
        let mut p = base_problem();
        p.c_u[6] = -1.0;
        let u = p.solve().unwrap();
        assert!(
            u[6] > 0.15 + 0.1,
            "u6 = {} should exceed the even split 0.15",
            u[6]
        );
        assert!(
            (u[0] + u[6] - 0.3).abs() < 1e-3,
            "task row 0 still met: {}",
            u[0] + u[6]
        );
    }
}
