//! Constraint violation and the scaled KKT residuals used for convergence.
//!
//! For `L = f + lambda^T c + nu^T x` (bound multipliers `nu`), a KKT point
//! has (Nocedal & Wright, Theorem 12.1):
//! - stationarity `g + J^T lambda + nu = 0`,
//! - feasibility `c_lower <= c <= c_upper`, `x_lower <= x <= x_upper`,
//! - complementarity: a multiplier is non-zero only on an active side.
//!
//! Scaling: stationarity and complementarity are divided by
//! `s_d = max(1, |lambda|_inf, |nu|_inf)` (large multipliers make the
//! absolute residual large in proportion; SNOPT's `1 + |pi|` scaling), and
//! each constraint's violation and slack by `max(1, |bound|)`, so that a
//! constraint like "flutter speed >= 80 kt" is measured relative to 80.

use super::problem::{Constraint, Variable};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The three scaled residuals and their maximum (the convergence measure).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct KktResidual {
    pub stationarity: f64,
    pub feasibility: f64,
    pub complementarity: f64,
    /// `max` of the three.
    pub max: f64,
}

fn scale(b: f64) -> f64 {
    b.abs().max(1.0)
}

/// Violation of `lower <= v <= upper` (0 when satisfied).
pub(crate) fn violation_of(v: f64, lower: f64, upper: f64) -> f64 {
    (lower - v).max(v - upper).max(0.0)
}

/// The unscaled l1 violation `sum_i max(0, l_i - c_i, c_i - u_i)` (merit
/// function term).
pub(crate) fn l1_violation(c: &[f64], cons: &[Constraint]) -> f64 {
    c.iter()
        .zip(cons)
        .map(|(&v, k)| violation_of(v, k.lower, k.upper))
        .sum()
}

/// The largest violation, each scaled by `max(1, |bound|)`.
pub(crate) fn max_scaled_violation(c: &[f64], cons: &[Constraint]) -> f64 {
    c.iter()
        .zip(cons)
        .map(|(&v, k)| {
            if v < k.lower {
                (k.lower - v) / scale(k.lower)
            } else if v > k.upper {
                (v - k.upper) / scale(k.upper)
            } else {
                0.0
            }
        })
        .fold(0.0, f64::max)
}

/// Complementarity of one multiplier with its two sides.
fn comp(mult: f64, v: f64, lower: f64, upper: f64, equality: bool) -> f64 {
    if equality {
        return 0.0;
    }
    let up = mult.max(0.0);
    let lo = (-mult).max(0.0);
    let mut r: f64 = 0.0;
    if up > 0.0 {
        r = r.max(if upper.is_finite() {
            up * (upper - v).abs() / scale(upper)
        } else {
            up // a multiplier on a side that does not exist
        });
    }
    if lo > 0.0 {
        r = r.max(if lower.is_finite() {
            lo * (v - lower).abs() / scale(lower)
        } else {
            lo
        });
    }
    r
}

/// Everything the residual needs at one point.
pub(crate) struct KktPoint<'a> {
    pub x: &'a [f64],
    pub gradient: &'a [f64],
    pub jacobian: &'a DMatrix<f64>,
    pub constraints: &'a [f64],
    pub lambda: &'a [f64],
    pub nu: &'a [f64],
}

pub(crate) fn residual(p: &KktPoint, vars: &[Variable], cons: &[Constraint]) -> KktResidual {
    let n = p.x.len();
    let s_d = p
        .lambda
        .iter()
        .chain(p.nu)
        .fold(1.0_f64, |a, v| a.max(v.abs()));
    let mut stat: f64 = 0.0;
    for j in 0..n {
        let mut r = p.gradient[j] + p.nu[j];
        for (i, l) in p.lambda.iter().enumerate() {
            r += p.jacobian[(i, j)] * l;
        }
        stat = stat.max(r.abs());
    }
    let mut feas = max_scaled_violation(p.constraints, cons);
    for (x, v) in p.x.iter().zip(vars) {
        feas = feas.max(violation_of(*x, v.lower, v.upper) / scale(*x));
    }
    let mut cmp: f64 = 0.0;
    for ((&c, k), &l) in p.constraints.iter().zip(cons).zip(p.lambda) {
        cmp = cmp.max(comp(l, c, k.lower, k.upper, k.is_equality()));
    }
    for ((&x, v), &l) in p.x.iter().zip(vars).zip(p.nu) {
        cmp = cmp.max(comp(l, x, v.lower, v.upper, v.lower == v.upper));
    }
    let stationarity = stat / s_d;
    let complementarity = cmp / s_d;
    KktResidual {
        stationarity,
        feasibility: feas,
        complementarity,
        max: stationarity.max(feas).max(complementarity),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min x^2 s.t. x >= 1: KKT point x = 1, lambda = -2 (lower side).
    #[test]
    fn residuals_vanish_at_a_kkt_point_only() {
        let vars = [Variable::free("x")];
        let cons = [Constraint::at_least("c", 1.0)];
        let j = DMatrix::from_element(1, 1, 1.0);
        let at = |x: f64, l: f64| {
            residual(
                &KktPoint {
                    x: &[x],
                    gradient: &[2.0 * x],
                    jacobian: &j,
                    constraints: &[x],
                    lambda: &[l],
                    nu: &[0.0],
                },
                &vars,
                &cons,
            )
        };
        assert_eq!(at(1.0, -2.0).max, 0.0);
        // Wrong sign of the multiplier breaks stationarity (|2 + 2| / 2).
        assert_eq!(at(1.0, 2.0).stationarity, 2.0);
        // Infeasible point: violation 0.5 relative to max(1, 1).
        assert_eq!(at(0.5, -1.0).feasibility, 0.5);
        // Inactive constraint with a multiplier: complementarity |l| * slack / s_d.
        let r = at(2.0, -4.0);
        assert_eq!(r.complementarity, 4.0 * 1.0 / 4.0);
    }
}
