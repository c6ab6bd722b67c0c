//! Standard test problems for the optimizers, with exact derivatives from
//! num-dual (first derivatives by `Dual64` passes, the Lagrangian Hessian by
//! `HyperDual64` passes): Hock-Schittkowski problems 6, 7, 21, 35, 71, 76
//! (W. Hock, K. Schittkowski, *Test Examples for Nonlinear Programming
//! Codes*, Lecture Notes in Economics and Mathematical Systems 187,
//! Springer, 1981; statements, start points and optima as published there),
//! a constrained Rosenbrock, a degenerate and an infeasible problem, and a
//! chained Rosenbrock with `n` variables for benchmarks.

use super::problem::{Constraint, Derivatives, EvalError, NlpProblem, Values, Variable};
use nalgebra::DMatrix;
use num_dual::{Dual64, DualNum, HyperDual64};

/// Which problem (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Hs6,
    Hs7,
    Hs21,
    Hs35,
    Hs71,
    Hs76,
    /// Rosenbrock's function on the unit disk `x1^2 + x2^2 <= 1`.
    RosenbrockDisk,
    /// Convex, optimum (1, 1), f = 1, where four constraints are active in
    /// two dimensions: a duplicated (scaled) row, so LICQ fails and the
    /// multipliers are not unique.
    Degenerate,
    /// `x1^2 + x2^2 <= 1` and `x1 + x2 >= 3` have no common point.
    Infeasible,
    /// `sum 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2` subject to
    /// `x_i^2 + x_{i+1}^2 <= 1.5` for every neighbouring pair.
    ChainedRosenbrock(usize),
}

/// A test problem with its start point and, where published, its optimum.
#[derive(Debug, Clone)]
pub struct TestProblem {
    pub kind: Kind,
    pub name: String,
    pub variables: Vec<Variable>,
    pub constraints: Vec<Constraint>,
    pub x0: Vec<f64>,
    /// Published optimum (Hock & Schittkowski 1981), or exact by hand.
    pub x_opt: Option<Vec<f64>>,
    pub f_opt: Option<f64>,
}

const INF: f64 = f64::INFINITY;

impl TestProblem {
    pub fn new(kind: Kind) -> Self {
        let free = |n: usize| {
            (1..=n)
                .map(|i| Variable::free(format!("x{i}")))
                .collect::<Vec<_>>()
        };
        let bounded = |b: &[(f64, f64)]| {
            b.iter()
                .enumerate()
                .map(|(i, &(l, u))| Variable::new(format!("x{}", i + 1), l, u))
                .collect()
        };
        let (name, variables, constraints, x0, x_opt, f_opt): (
            String,
            Vec<Variable>,
            Vec<Constraint>,
            _,
            _,
            _,
        ) = match kind {
            Kind::Hs6 => (
                "HS6".into(),
                free(2),
                vec![Constraint::equal("10(x2 - x1^2)", 0.0)],
                vec![-1.2, 1.0],
                Some(vec![1.0, 1.0]),
                Some(0.0),
            ),
            Kind::Hs7 => (
                "HS7".into(),
                free(2),
                vec![Constraint::equal("(1 + x1^2)^2 + x2^2 - 4", 0.0)],
                vec![2.0, 2.0],
                Some(vec![0.0, 3f64.sqrt()]),
                Some(-(3f64.sqrt())),
            ),
            Kind::Hs21 => (
                "HS21".into(),
                bounded(&[(2.0, 50.0), (-50.0, 50.0)]),
                vec![Constraint::at_least("10 x1 - x2 - 10", 0.0)],
                vec![-1.0, -1.0],
                Some(vec![2.0, 0.0]),
                Some(-99.96),
            ),
            Kind::Hs35 => (
                "HS35".into(),
                bounded(&[(0.0, INF); 3]),
                vec![Constraint::at_least("3 - x1 - x2 - 2 x3", 0.0)],
                vec![0.5, 0.5, 0.5],
                Some(vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0]),
                Some(1.0 / 9.0),
            ),
            Kind::Hs71 => (
                "HS71".into(),
                bounded(&[(1.0, 5.0); 4]),
                vec![
                    Constraint::at_least("x1 x2 x3 x4 - 25", 0.0),
                    Constraint::equal("sum x_i^2 - 40", 0.0),
                ],
                vec![1.0, 5.0, 5.0, 1.0],
                Some(vec![1.0, 4.7429994, 3.8211503, 1.3794082]),
                Some(17.0140173),
            ),
            Kind::Hs76 => (
                "HS76".into(),
                bounded(&[(0.0, INF); 4]),
                vec![
                    Constraint::at_least("5 - x1 - 2 x2 - x3 - x4", 0.0),
                    Constraint::at_least("4 - 3 x1 - x2 - 2 x3 + x4", 0.0),
                    Constraint::at_least("x2 + 4 x3 - 1.5", 0.0),
                ],
                vec![0.5; 4],
                // Published: (0.2727273, 2.090909, -0.26e-10, 0.5454545),
                // f = -4.681818181; exactly (3/11, 23/11, 0, 6/11), -103/22.
                Some(vec![3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0]),
                Some(-103.0 / 22.0),
            ),
            Kind::RosenbrockDisk => (
                "Rosenbrock on the unit disk".into(),
                free(2),
                vec![Constraint::at_most("x1^2 + x2^2", 1.0)],
                vec![-1.2, 1.0],
                None,
                None,
            ),
            Kind::Degenerate => (
                "degenerate (LICQ fails)".into(),
                bounded(&[(-INF, 1.0), (-INF, INF)]),
                vec![
                    Constraint::at_most("x1^2 - x2", 0.0),
                    Constraint::at_most("x1 + x2", 2.0),
                    Constraint::at_most("2 x1 + 2 x2", 4.0),
                ],
                vec![-1.0, 3.0],
                Some(vec![1.0, 1.0]),
                Some(1.0),
            ),
            Kind::Infeasible => (
                "infeasible".into(),
                free(2),
                vec![
                    Constraint::at_most("x1^2 + x2^2", 1.0),
                    Constraint::at_least("x1 + x2", 3.0),
                ],
                vec![2.0, 0.0],
                None,
                None,
            ),
            Kind::ChainedRosenbrock(n) => (
                format!("chained Rosenbrock, n = {n}"),
                free(n),
                (1..n.max(1))
                    .map(|i| Constraint::at_most(format!("x{i}^2 + x{}^2", i + 1), 1.5))
                    .collect(),
                (0..n)
                    .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
                    .collect(),
                None,
                None,
            ),
        };
        TestProblem {
            kind,
            name,
            variables,
            constraints,
            x0,
            x_opt,
            f_opt,
        }
    }

    /// The problems of the verification suite, in README order.
    pub fn suite() -> Vec<TestProblem> {
        [
            Kind::Hs6,
            Kind::Hs7,
            Kind::Hs21,
            Kind::Hs35,
            Kind::Hs71,
            Kind::Hs76,
            Kind::RosenbrockDisk,
            Kind::Degenerate,
            Kind::Infeasible,
        ]
        .into_iter()
        .map(TestProblem::new)
        .collect()
    }

    /// Objective and constraint functions, generic over the dual type.
    pub fn eval<T: DualNum<f64> + Copy>(&self, x: &[T]) -> (T, Vec<T>) {
        let c = |v: f64| T::from(v);
        match self.kind {
            Kind::Hs6 => {
                let f = (c(1.0) - x[0]).powi(2);
                (f, vec![(x[1] - x[0].powi(2)) * 10.0])
            }
            Kind::Hs7 => {
                let f = (x[0].powi(2) + 1.0).ln() - x[1];
                (f, vec![(x[0].powi(2) + 1.0).powi(2) + x[1].powi(2) - 4.0])
            }
            Kind::Hs21 => (
                x[0].powi(2) * 0.01 + x[1].powi(2) - 100.0,
                vec![x[0] * 10.0 - x[1] - 10.0],
            ),
            Kind::Hs35 => {
                let f = c(9.0) - x[0] * 8.0 - x[1] * 6.0 - x[2] * 4.0
                    + x[0].powi(2) * 2.0
                    + x[1].powi(2) * 2.0
                    + x[2].powi(2)
                    + x[0] * x[1] * 2.0
                    + x[0] * x[2] * 2.0;
                (f, vec![c(3.0) - x[0] - x[1] - x[2] * 2.0])
            }
            Kind::Hs71 => {
                let f = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
                let sq = x.iter().fold(c(0.0), |a, &v| a + v * v);
                (f, vec![x[0] * x[1] * x[2] * x[3] - 25.0, sq - 40.0])
            }
            Kind::Hs76 => {
                let f = x[0].powi(2) + x[1].powi(2) * 0.5 + x[2].powi(2) + x[3].powi(2) * 0.5
                    - x[0] * x[2]
                    + x[2] * x[3]
                    - x[0]
                    - x[1] * 3.0
                    + x[2]
                    - x[3];
                (
                    f,
                    vec![
                        c(5.0) - x[0] - x[1] * 2.0 - x[2] - x[3],
                        c(4.0) - x[0] * 3.0 - x[1] - x[2] * 2.0 + x[3],
                        x[1] + x[2] * 4.0 - 1.5,
                    ],
                )
            }
            Kind::RosenbrockDisk => (rosen(x[0], x[1]), vec![x[0].powi(2) + x[1].powi(2)]),
            Kind::Degenerate => (
                (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2),
                vec![x[0].powi(2) - x[1], x[0] + x[1], x[0] * 2.0 + x[1] * 2.0],
            ),
            Kind::Infeasible => (x[0] + x[1], vec![x[0].powi(2) + x[1].powi(2), x[0] + x[1]]),
            Kind::ChainedRosenbrock(_) => {
                let f = x.windows(2).fold(c(0.0), |a, w| a + rosen(w[0], w[1]));
                (
                    f,
                    x.windows(2).map(|w| w[0].powi(2) + w[1].powi(2)).collect(),
                )
            }
        }
    }
}

fn rosen<T: DualNum<f64> + Copy>(a: T, b: T) -> T {
    (b - a.powi(2)).powi(2) * 100.0 + (T::from(1.0) - a).powi(2)
}

impl NlpProblem for TestProblem {
    fn variables(&self) -> Vec<Variable> {
        self.variables.clone()
    }
    fn constraints(&self) -> Vec<Constraint> {
        self.constraints.clone()
    }
    fn objective_name(&self) -> String {
        format!("{} objective", self.name)
    }
    fn values(&self, x: &[f64]) -> Result<Values, EvalError> {
        let (objective, constraints) = self.eval(x);
        Ok(Values {
            objective,
            constraints,
        })
    }
    fn derivatives(&self, x: &[f64]) -> Result<Derivatives, EvalError> {
        let n = x.len();
        let m = self.constraints.len();
        let mut gradient = vec![0.0; n];
        let mut jacobian = DMatrix::zeros(m, n);
        for j in 0..n {
            let xd: Vec<Dual64> = x
                .iter()
                .enumerate()
                .map(|(k, &v)| Dual64::new(v, if k == j { 1.0 } else { 0.0 }))
                .collect();
            let (f, c) = self.eval(&xd);
            gradient[j] = f.eps;
            for (i, ci) in c.iter().enumerate() {
                jacobian[(i, j)] = ci.eps;
            }
        }
        Ok(Derivatives {
            values: self.values(x)?,
            gradient,
            jacobian,
        })
    }
    fn lagrangian_hessian(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
    ) -> Result<Option<DMatrix<f64>>, EvalError> {
        let n = x.len();
        let mut h = DMatrix::zeros(n, n);
        for a in 0..n {
            for b in a..n {
                let xd: Vec<HyperDual64> = x
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| {
                        HyperDual64::new(
                            v,
                            if k == a { 1.0 } else { 0.0 },
                            if k == b { 1.0 } else { 0.0 },
                            0.0,
                        )
                    })
                    .collect();
                let (f, c) = self.eval(&xd);
                let l = c
                    .iter()
                    .zip(lambda)
                    .fold(f * sigma, |acc, (ci, li)| acc + *ci * *li);
                h[(a, b)] = l.eps1eps2;
                h[(b, a)] = l.eps1eps2;
            }
        }
        Ok(Some(h))
    }
}
