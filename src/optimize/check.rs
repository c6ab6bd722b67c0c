//! Derivative check: the problem's gradient and Jacobian rows (and, when
//! supplied, its Lagrangian Hessian) against central finite differences at
//! one point, reported per function. The study runner prints this before
//! iterating.
//!
//! Step `h_j = eps^(1/3) max(1, |x_j|)` (about 6e-6 relative; the optimal
//! central-difference step, truncation and rounding errors both
//! `O(eps^(2/3))`, so agreement to about 1e-8 relative is expected of a
//! correct derivative). The error of entry `j` of function `i` is
//! `|analytic - fd| / max(|analytic_i|_inf, |fd_i|_inf, 1e-12)`, relative to
//! the largest entry of that function's row, so near-zero entries do not
//! inflate it.

use super::problem::{check_derivatives, check_hessian, check_values, EvalError, NlpProblem};
use nalgebra::DMatrix;
use serde::Serialize;

/// The check of one function (the objective, a constraint, or the Hessian).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FunctionCheck {
    pub name: String,
    /// Largest error relative to the row's largest entry.
    pub max_relative_error: f64,
    pub max_absolute_error: f64,
    /// Variable where the largest relative error occurs.
    pub worst_variable: String,
    pub analytic: f64,
    pub finite_difference: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DerivativeCheck {
    pub functions: Vec<FunctionCheck>,
    /// Largest `max_relative_error` over all functions.
    pub max_relative_error: f64,
    /// Problem evaluations used.
    pub evaluations: usize,
}

fn row_check(name: String, analytic: &[f64], fd: &[f64], var_names: &[String]) -> FunctionCheck {
    let scale = analytic
        .iter()
        .chain(fd)
        .fold(1e-12_f64, |a, v| a.max(v.abs()));
    let mut worst = FunctionCheck {
        name,
        max_relative_error: 0.0,
        max_absolute_error: 0.0,
        worst_variable: var_names.first().cloned().unwrap_or_default(),
        analytic: analytic.first().copied().unwrap_or(0.0),
        finite_difference: fd.first().copied().unwrap_or(0.0),
    };
    for (j, (a, f)) in analytic.iter().zip(fd).enumerate() {
        let abs = (a - f).abs();
        worst.max_absolute_error = worst.max_absolute_error.max(abs);
        if abs / scale > worst.max_relative_error {
            worst.max_relative_error = abs / scale;
            worst.worst_variable = var_names[j].clone();
            worst.analytic = *a;
            worst.finite_difference = *f;
        }
    }
    worst
}

/// Checks first derivatives at `x`, and the Lagrangian Hessian (with
/// `sigma = 1` and the given multipliers, or all ones) when the problem
/// supplies one.
pub fn check_derivatives_fd<P: NlpProblem>(
    problem: &P,
    x: &[f64],
    lambda: Option<&[f64]>,
) -> Result<DerivativeCheck, EvalError> {
    let vars = problem.variables();
    let cons = problem.constraints();
    let (n, m) = (vars.len(), cons.len());
    if x.len() != n {
        return Err(EvalError::Shape {
            what: "check point".into(),
            expected: n,
            got: x.len(),
        });
    }
    let names: Vec<String> = vars.iter().map(|v| v.name.clone()).collect();
    let d0 = problem.derivatives(x)?;
    check_derivatives(&d0, n, m)?;
    let mut evaluations = 1;
    let mut fd_grad = vec![0.0; n];
    let mut fd_jac = DMatrix::zeros(m, n);
    let step = |v: f64| f64::EPSILON.cbrt() * v.abs().max(1.0);
    for j in 0..n {
        let h = step(x[j]);
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[j] += h;
        xm[j] -= h;
        let vp = problem.values(&xp)?;
        let vm = problem.values(&xm)?;
        check_values(&vp, m)?;
        check_values(&vm, m)?;
        evaluations += 2;
        let width = xp[j] - xm[j];
        fd_grad[j] = (vp.objective - vm.objective) / width;
        for i in 0..m {
            fd_jac[(i, j)] = (vp.constraints[i] - vm.constraints[i]) / width;
        }
    }
    let mut functions = vec![row_check(
        problem.objective_name(),
        &d0.gradient,
        &fd_grad,
        &names,
    )];
    for (i, k) in cons.iter().enumerate() {
        let a: Vec<f64> = d0.jacobian.row(i).iter().copied().collect();
        let f: Vec<f64> = fd_jac.row(i).iter().copied().collect();
        functions.push(row_check(k.name.clone(), &a, &f, &names));
    }
    let ones = vec![1.0; m];
    let lam = lambda.unwrap_or(&ones);
    if let Some(h) = problem.lagrangian_hessian(x, 1.0, lam)? {
        check_hessian(&h, n)?;
        // Central differences of grad L = g + J^T lambda, column by column.
        let grad_l = |x: &[f64]| -> Result<Vec<f64>, EvalError> {
            let d = problem.derivatives(x)?;
            check_derivatives(&d, n, m)?;
            Ok((0..n)
                .map(|j| d.gradient[j] + (0..m).map(|i| d.jacobian[(i, j)] * lam[i]).sum::<f64>())
                .collect())
        };
        let mut a = Vec::with_capacity(n * n);
        let mut f = Vec::with_capacity(n * n);
        let mut hnames = Vec::with_capacity(n * n);
        for j in 0..n {
            let hj = step(x[j]);
            let mut xp = x.to_vec();
            let mut xm = x.to_vec();
            xp[j] += hj;
            xm[j] -= hj;
            let gp = grad_l(&xp)?;
            let gm = grad_l(&xm)?;
            evaluations += 2;
            for i in 0..n {
                a.push(h[(i, j)]);
                f.push((gp[i] - gm[i]) / (xp[j] - xm[j]));
                hnames.push(format!("({}, {})", names[i], names[j]));
            }
        }
        functions.push(row_check("Lagrangian Hessian".into(), &a, &f, &hnames));
    }
    let max_relative_error = functions
        .iter()
        .fold(0.0_f64, |a, c| a.max(c.max_relative_error));
    Ok(DerivativeCheck {
        functions,
        max_relative_error,
        evaluations,
    })
}
