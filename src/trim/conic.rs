//! A small conic program, solved by clarabel directly:
//!
//! ```text
//! minimize   1/2 x^T P x + q^T x
//! subject to a_k . x  = b_k      (equalities)
//!            a_k . x <= b_k      (inequalities)
//!            ||h_u - G_u x|| <= h_t - g_t . x   (second-order cones)
//! ```
//!
//! clarabel's form is `A x + s = b`, `s` in a product of cones (zero cone
//! for equalities, nonnegative orthant, second-order cones). Without cones
//! the interior-point answer is polished on its active set (an exact KKT
//! solve, as OSQP's polishing), so equalities hold to round-off rather than
//! to the interior-point tolerance.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

/// One second-order cone `||h_u - G_u x|| <= h_t - g_t . x`.
#[derive(Debug, Clone)]
pub struct Soc {
    pub g_t: Vec<f64>,
    pub h_t: f64,
    pub g_u: DMatrix<f64>,
    pub h_u: Vec<f64>,
}

/// The program (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct Conic {
    pub p: DMatrix<f64>,
    pub q: Vec<f64>,
    pub eq: Vec<(Vec<f64>, f64)>,
    pub ineq: Vec<(Vec<f64>, f64)>,
    pub soc: Vec<Soc>,
}

/// How a solve ended.
#[derive(Debug, Clone, PartialEq)]
pub enum ConicStatus {
    Solved,
    /// Solved to clarabel's reduced ("almost") accuracy.
    Inaccurate,
    Infeasible,
    Unbounded,
    Failed(String),
}

#[derive(Debug, Clone)]
pub struct ConicSolution {
    pub status: ConicStatus,
    pub x: Vec<f64>,
    /// Whether the active-set polish replaced the interior-point answer.
    pub polished: bool,
}

impl Conic {
    pub fn new(n: usize) -> Self {
        Conic {
            p: DMatrix::zeros(n, n),
            q: vec![0.0; n],
            ..Default::default()
        }
    }

    /// Solve. Never panics: dimension trouble and numerical failure are
    /// statuses.
    pub fn solve(&self) -> ConicSolution {
        let n = self.q.len();
        let fail = |m: String| ConicSolution {
            status: ConicStatus::Failed(m),
            x: vec![0.0; n],
            polished: false,
        };
        if self.p.shape() != (n, n)
            || self.eq.iter().chain(&self.ineq).any(|(a, _)| a.len() != n)
            || self
                .soc
                .iter()
                .any(|c| c.g_t.len() != n || c.g_u.ncols() != n || c.g_u.nrows() != c.h_u.len())
        {
            return fail("inconsistent problem dimensions".into());
        }
        let (mut ri, mut ci, mut vv, mut b) = (vec![], vec![], vec![], vec![]);
        let mut row = |coeffs: &[f64], rhs: f64, b: &mut Vec<f64>| {
            let r = b.len();
            for (j, &a) in coeffs.iter().enumerate() {
                if a != 0.0 {
                    ri.push(r);
                    ci.push(j);
                    vv.push(a);
                }
            }
            b.push(rhs);
        };
        for (a, rhs) in &self.eq {
            row(a, *rhs, &mut b);
        }
        for (a, rhs) in &self.ineq {
            row(a, *rhs, &mut b);
        }
        for c in &self.soc {
            row(&c.g_t, c.h_t, &mut b);
            for k in 0..c.h_u.len() {
                let g: Vec<f64> = c.g_u.row(k).iter().copied().collect();
                row(&g, c.h_u[k], &mut b);
            }
        }
        let m = b.len();
        let mut cones = Vec::new();
        if !self.eq.is_empty() {
            cones.push(SupportedConeT::ZeroConeT(self.eq.len()));
        }
        if !self.ineq.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(self.ineq.len()));
        }
        for c in &self.soc {
            cones.push(SupportedConeT::SecondOrderConeT(1 + c.h_u.len()));
        }
        let (mut pi, mut pj, mut pv) = (vec![], vec![], vec![]);
        for j in 0..n {
            for i in 0..=j {
                let h = 0.5 * (self.p[(i, j)] + self.p[(j, i)]);
                if h != 0.0 {
                    pi.push(i);
                    pj.push(j);
                    pv.push(h);
                }
            }
        }
        // triplet lengths agree and indices are in range by construction
        let p = CscMatrix::new_from_triplets(n, n, pi, pj, pv);
        let a = CscMatrix::new_from_triplets(m, n, ri, ci, vv);
        let mut last = String::new();
        // tight tolerances first, clarabel's defaults if that stalls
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
            let mut solver = match DefaultSolver::new(&p, &self.q, &a, &b, &cones, settings) {
                Ok(s) => s,
                Err(e) => return fail(format!("clarabel setup: {e}")),
            };
            solver.solve();
            let sol = &solver.solution;
            let status = match sol.status {
                SolverStatus::Solved => ConicStatus::Solved,
                SolverStatus::AlmostSolved => ConicStatus::Inaccurate,
                SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                    return ConicSolution {
                        status: ConicStatus::Infeasible,
                        x: vec![0.0; n],
                        polished: false,
                    }
                }
                SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                    return ConicSolution {
                        status: ConicStatus::Unbounded,
                        x: vec![0.0; n],
                        polished: false,
                    }
                }
                other => {
                    last = format!("clarabel status {other:?}");
                    continue;
                }
            };
            if sol.x.iter().any(|v| !v.is_finite()) {
                return fail("clarabel returned a non-finite solution".into());
            }
            let x = sol.x.clone();
            if self.soc.is_empty() {
                if let Some(xp) = self.polish(&x) {
                    return ConicSolution {
                        status: ConicStatus::Solved,
                        x: xp,
                        polished: true,
                    };
                }
            }
            return ConicSolution {
                status,
                x,
                polished: false,
            };
        }
        fail(last)
    }

    /// Active-set polish of a QP solution: inequalities within `1e-7` of
    /// their bound are taken as equalities and the KKT system
    /// `[P A^T; A 0] [x; y] = [-q; b]` solved exactly. Accepted only when it
    /// is a KKT point: every inequality holds (to 1e-12 relative), active
    /// multipliers have the right sign, and the objective is not worse.
    fn polish(&self, x0: &[f64]) -> Option<Vec<f64>> {
        let n = x0.len();
        let slack = |a: &[f64], b: f64, x: &[f64]| b - super::linear::dot(a, x);
        let scale = |a: &[f64], b: f64| 1.0 + b.abs() + a.iter().map(|v| v.abs()).sum::<f64>();
        let active: Vec<usize> = (0..self.ineq.len())
            .filter(|&k| {
                let (a, b) = &self.ineq[k];
                slack(a, *b, x0) <= 1e-7 * scale(a, *b)
            })
            .collect();
        let rows: Vec<&(Vec<f64>, f64)> = self
            .eq
            .iter()
            .chain(active.iter().map(|&k| &self.ineq[k]))
            .collect();
        let m = rows.len();
        let mut kkt = DMatrix::zeros(n + m, n + m);
        let mut rhs = DVector::zeros(n + m);
        for i in 0..n {
            for j in 0..n {
                kkt[(i, j)] = 0.5 * (self.p[(i, j)] + self.p[(j, i)]);
            }
            rhs[i] = -self.q[i];
        }
        for (r, (a, b)) in rows.iter().enumerate() {
            for j in 0..n {
                kkt[(n + r, j)] = a[j];
                kkt[(j, n + r)] = a[j];
            }
            rhs[n + r] = *b;
        }
        let sol = kkt.lu().solve(&rhs)?;
        if sol.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let x: Vec<f64> = sol.rows(0, n).iter().copied().collect();
        // multipliers of the active inequalities (L = f + y (a x - b)): y >= 0
        for (r, _) in active.iter().enumerate() {
            if sol[n + self.eq.len() + r] < -1e-9 {
                return None;
            }
        }
        for (a, b) in &self.ineq {
            if slack(a, *b, &x) < -1e-12 * scale(a, *b) {
                return None;
            }
        }
        let f = |x: &[f64]| {
            let xv = DVector::from_column_slice(x);
            0.5 * (xv.transpose() * &self.p * &xv)[(0, 0)] + super::linear::dot(&self.q, x)
        };
        (f(&x) <= f(x0) + 1e-9 * (1.0 + f(x0).abs())).then_some(x)
    }
}
