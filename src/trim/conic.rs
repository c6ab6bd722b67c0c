//! A small conic program, solved by clarabel through the crate's one
//! conic builder ([`crate::optimize::conic`]):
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

use crate::optimize::conic::{ConicOutcome, ConicProgram, Row};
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
        let nothing = |status: ConicStatus| ConicSolution {
            status,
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
            return nothing(ConicStatus::Failed(
                "inconsistent problem dimensions".into(),
            ));
        }
        let mut c = ConicProgram::new(n);
        c.quadratic(&self.p);
        c.linear(self.q.clone());
        for (a, rhs) in &self.eq {
            c.dense_row(Row::Equal, a, *rhs);
        }
        for (a, rhs) in &self.ineq {
            c.dense_row(Row::AtMost, a, *rhs);
        }
        for s in &self.soc {
            c.second_order_cone(&s.g_t, s.h_t, &s.g_u, &s.h_u);
        }
        let (x, status) = match c.solve() {
            ConicOutcome::Solved { x, accurate, .. } => (
                x,
                match accurate {
                    true => ConicStatus::Solved,
                    false => ConicStatus::Inaccurate,
                },
            ),
            ConicOutcome::PrimalInfeasible => return nothing(ConicStatus::Infeasible),
            ConicOutcome::Unbounded => return nothing(ConicStatus::Unbounded),
            ConicOutcome::Failed(m) => return nothing(ConicStatus::Failed(m)),
        };
        if self.soc.is_empty() {
            if let Some(xp) = self.polish(&x) {
                return ConicSolution {
                    status: ConicStatus::Solved,
                    x: xp,
                    polished: true,
                };
            }
        }
        ConicSolution {
            status,
            x,
            polished: false,
        }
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
