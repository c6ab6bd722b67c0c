//! The one clarabel set-up of the crate: a conic program
//!
//! ```text
//! minimize   1/2 x^T P x + q^T x
//! subject to A x + s = b,   s in K = K_1 x K_2 x ...
//! ```
//!
//! with `K_i` zero cones (equalities `a . x = b`), nonnegative orthants
//! (inequalities `a . x <= b`) and second-order cones
//! (`||b_u - A_u x|| <= b_t - a_t . x`), clarabel's standard form
//! (Goulart & Chen, "Clarabel: An interior-point solver for conic programs
//! with quadratic objectives", arXiv:2405.12762, 2024, eq. 1). The SQP
//! subproblems (`optimize::qp`) and the trim programs
//! (`trim::conic`) are both built and solved here; each keeps its own
//! active-set polish of the answer.
//!
//! Rows are added in order; consecutive rows of the same kind share one
//! cone (clarabel needs the cones in row order). The solve tries tight
//! tolerances first (1e-11: the SQP stops at KKT residuals of 1e-8, so its
//! QP multipliers must be better than that) and clarabel's defaults (1e-8)
//! when that stalls on an ill-conditioned program.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

/// The kind of a linear row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Row {
    /// `a . x = b` (zero cone).
    Equal,
    /// `a . x <= b` (nonnegative orthant).
    AtMost,
}

/// How a solve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum ConicOutcome {
    /// Primal `x`, dual `z` and slack `s` (one entry of `z` and `s` per row).
    Solved {
        x: Vec<f64>,
        z: Vec<f64>,
        s: Vec<f64>,
        /// `false` when clarabel reached only its reduced ("almost") accuracy.
        accurate: bool,
    },
    PrimalInfeasible,
    /// Dual infeasible: the objective is unbounded below on the feasible set.
    Unbounded,
    Failed(String),
}

/// A conic program under construction (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct ConicProgram {
    n: usize,
    p: (Vec<usize>, Vec<usize>, Vec<f64>),
    q: Vec<f64>,
    a: (Vec<usize>, Vec<usize>, Vec<f64>),
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    bounded: bool,
}

impl ConicProgram {
    /// A program in `n` variables with a zero objective and no rows.
    pub fn new(n: usize) -> Self {
        ConicProgram {
            n,
            q: vec![0.0; n],
            ..Default::default()
        }
    }

    /// Number of variables.
    pub fn variables(&self) -> usize {
        self.n
    }

    /// Number of rows so far.
    pub fn rows(&self) -> usize {
        self.b.len()
    }

    /// The quadratic term: the symmetric part `(P + P^T) / 2` of `p` (square,
    /// at most `n x n`: it fills the leading block; the rest is zero).
    pub fn quadratic(&mut self, p: &DMatrix<f64>) {
        let (mut pi, mut pj, mut pv) = (vec![], vec![], vec![]);
        for j in 0..p.ncols().min(self.n) {
            for i in 0..=j {
                let h = 0.5 * (p[(i, j)] + p[(j, i)]);
                if h != 0.0 {
                    pi.push(i);
                    pj.push(j);
                    pv.push(h);
                }
            }
        }
        self.p = (pi, pj, pv);
    }

    /// The linear term `q` (length `n`).
    pub fn linear(&mut self, q: Vec<f64>) {
        self.q = q;
    }

    /// The linear term.
    pub fn linear_term(&self) -> &[f64] {
        &self.q
    }

    /// The right-hand sides `b`, one per row.
    pub fn rhs(&self) -> &[f64] {
        &self.b
    }

    /// Declares the objective bounded below on the feasible set (e.g. a
    /// positive definite `P`): a dual-infeasibility verdict is then
    /// numerical trouble, and the looser tolerance is tried rather than
    /// reporting [`ConicOutcome::Unbounded`].
    pub fn known_bounded(&mut self) {
        self.bounded = true;
    }

    fn push(&mut self, coeffs: impl IntoIterator<Item = (usize, f64)>, rhs: f64) {
        let r = self.b.len();
        for (j, a) in coeffs {
            if a != 0.0 {
                self.a.0.push(r);
                self.a.1.push(j);
                self.a.2.push(a);
            }
        }
        self.b.push(rhs);
    }

    /// Appends one linear row `sum_j a_j x_j (= or <=) rhs` from its
    /// `(j, a_j)` entries (zeros are skipped).
    pub fn row(&mut self, kind: Row, coeffs: impl IntoIterator<Item = (usize, f64)>, rhs: f64) {
        self.push(coeffs, rhs);
        match (kind, self.cones.last_mut()) {
            (Row::Equal, Some(SupportedConeT::ZeroConeT(k)))
            | (Row::AtMost, Some(SupportedConeT::NonnegativeConeT(k))) => *k += 1,
            (Row::Equal, _) => self.cones.push(SupportedConeT::ZeroConeT(1)),
            (Row::AtMost, _) => self.cones.push(SupportedConeT::NonnegativeConeT(1)),
        }
    }

    /// Appends one dense row (`coeffs` of length `n`).
    pub fn dense_row(&mut self, kind: Row, coeffs: &[f64], rhs: f64) {
        self.row(kind, coeffs.iter().copied().enumerate(), rhs);
    }

    /// Appends one second-order cone `||b_u - A_u x|| <= b_t - a_t . x`
    /// from the dense rows `(a_t, b_t)` and `(A_u, b_u)`.
    pub fn second_order_cone(&mut self, a_t: &[f64], b_t: f64, a_u: &DMatrix<f64>, b_u: &[f64]) {
        self.push(a_t.iter().copied().enumerate(), b_t);
        for (k, &b) in b_u.iter().enumerate() {
            self.push(a_u.row(k).iter().copied().enumerate(), b);
        }
        self.cones
            .push(SupportedConeT::SecondOrderConeT(1 + b_u.len()));
    }

    /// The constraint matrix `A` as a dense `rows x n` matrix.
    pub fn dense_constraints(&self) -> DMatrix<f64> {
        let mut a = DMatrix::zeros(self.b.len(), self.n);
        for ((&r, &c), &v) in self.a.0.iter().zip(&self.a.1).zip(&self.a.2) {
            a[(r, c)] += v;
        }
        a
    }

    /// Solves the program by clarabel. Never panics: set-up trouble and
    /// numerical failure are [`ConicOutcome::Failed`].
    pub fn solve(&self) -> ConicOutcome {
        let (n, m) = (self.n, self.b.len());
        // Triplet lengths agree and indices are in range by construction, so
        // clarabel's dimension assertions cannot fire.
        let p = CscMatrix::new_from_triplets(
            n,
            n,
            self.p.0.clone(),
            self.p.1.clone(),
            self.p.2.clone(),
        );
        let a = CscMatrix::new_from_triplets(
            m,
            n,
            self.a.0.clone(),
            self.a.1.clone(),
            self.a.2.clone(),
        );
        let mut last = String::new();
        for tol in [1e-11_f64, 1e-8] {
            let settings = DefaultSettings {
                verbose: false,
                max_iter: 200,
                tol_gap_abs: tol,
                tol_gap_rel: tol,
                tol_feas: tol,
                tol_ktratio: (tol * 1e3).min(1e-6),
                ..DefaultSettings::default()
            };
            let mut solver =
                match DefaultSolver::new(&p, &self.q, &a, &self.b, &self.cones, settings) {
                    Ok(s) => s,
                    Err(e) => return ConicOutcome::Failed(format!("clarabel setup: {e}")),
                };
            solver.solve();
            let accurate = match solver.solution.status {
                SolverStatus::Solved => true,
                SolverStatus::AlmostSolved => false,
                SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                    return ConicOutcome::PrimalInfeasible
                }
                SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible
                    if !self.bounded =>
                {
                    return ConicOutcome::Unbounded
                }
                other => {
                    last = format!("clarabel status {other:?}");
                    continue;
                }
            };
            let sol = solver.solution;
            if sol.x.iter().any(|v| !v.is_finite()) {
                return ConicOutcome::Failed("clarabel returned a non-finite solution".into());
            }
            return ConicOutcome::Solved {
                x: sol.x,
                z: sol.z,
                s: sol.s,
                accurate,
            };
        }
        ConicOutcome::Failed(last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min x0^2 + x1^2 - 2 x0 s.t. x0 + x1 = 1, x1 <= 0.25, x0 >= 0, by
    /// hand: on the line x1 = 1 - x0 the objective is 2 x0^2 - 4 x0 + 1,
    /// least at x0 = 1, where x1 = 0 satisfies the inequalities: x = (1, 0).
    #[test]
    fn equality_and_inequality_rows_share_cones_in_order() {
        let mut c = ConicProgram::new(2);
        c.quadratic(&DMatrix::from_diagonal_element(2, 2, 2.0));
        c.linear(vec![-2.0, 0.0]);
        c.dense_row(Row::Equal, &[1.0, 1.0], 1.0);
        c.dense_row(Row::AtMost, &[0.0, 1.0], 0.25);
        c.dense_row(Row::AtMost, &[-1.0, 0.0], 0.0);
        assert_eq!(c.cones.len(), 2);
        let ConicOutcome::Solved { x, accurate, .. } = c.solve() else {
            panic!("not solved")
        };
        assert!(accurate);
        assert!((x[0] - 1.0).abs() < 1e-7 && x[1].abs() < 1e-7, "{x:?}");
        // min x0 with no lower limit: unbounded unless declared bounded
        let mut u = ConicProgram::new(1);
        u.linear(vec![1.0]);
        u.dense_row(Row::AtMost, &[1.0], 1.0);
        assert_eq!(u.solve(), ConicOutcome::Unbounded);
        u.known_bounded();
        assert!(matches!(u.solve(), ConicOutcome::Failed(_)));
    }
}
