//! The SQP subproblems, solved by clarabel (an interior-point conic solver).
//!
//! At an iterate `x` with gradient `g`, constraint values `c`, Jacobian `J`
//! and Hessian model `B` (positive definite), the QP in the step `d` is
//!
//! ```text
//! minimize   g^T d + 1/2 d^T B d
//! subject to c_lower - c <= J d <= c_upper - c    (linearized constraints)
//!            x_lower - x <= d   <= x_upper - x    (variable bounds)
//! ```
//!
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., eq. 18.11). When the
//! linearization is inconsistent, the *elastic* QP relaxes every general
//! constraint by a slack `t_i >= 0` priced at `rho t_i` (the l1 penalty
//! subproblem of Fletcher's Sl1QP; N&W eq. 18.50), and the *feasibility* LP
//! minimizes `sum t_i` alone inside a box `|d|_inf <= radius` to measure how
//! much the linearized violation can be reduced at all. Bounds stay hard.
//!
//! Multipliers follow the problem convention `L = f + lambda^T c`: from
//! clarabel's `P x + q + A^T z = 0`, an upper-side row contributes `+z` and a
//! lower-side row `-z` to `lambda_i`.

use super::conic::{ConicOutcome, ConicProgram, Row};
use nalgebra::DMatrix;

/// Numbers at or beyond this magnitude are treated as infinite bounds.
const BIG: f64 = 1e20;

/// The data of one subproblem (all residuals relative to the current point).
pub(crate) struct QpData<'a> {
    pub hessian: &'a DMatrix<f64>,
    pub gradient: &'a [f64],
    pub jacobian: &'a DMatrix<f64>,
    /// `c_lower - c` per constraint (may be `-inf`).
    pub lower: Vec<f64>,
    /// `c_upper - c` per constraint (may be `+inf`).
    pub upper: Vec<f64>,
    /// Constraint is an equality.
    pub equality: &'a [bool],
    /// `x_lower - x` and `x_upper - x`.
    pub step_lower: Vec<f64>,
    pub step_upper: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Mode {
    /// The plain QP.
    Plain,
    /// Constraints relaxed by slacks priced at `penalty`.
    Elastic { penalty: f64 },
    /// Minimize the linearized l1 violation inside `|d|_inf <= radius` (an LP).
    Feasibility { radius: f64 },
    /// Minimize `sum t_i + 1/2 d^T B d`: the violation reduction a step
    /// with the model's curvature can reach (penalty steering target).
    MinViolation,
}

#[derive(Debug, Clone)]
pub(crate) struct QpSolution {
    pub d: Vec<f64>,
    /// Constraint multipliers (length m).
    pub lambda: Vec<f64>,
    /// Bound multipliers (length n).
    pub nu: Vec<f64>,
    /// Linearized l1 violation left after the step: `sum t_i` (0 in plain mode).
    pub slack_sum: f64,
}

#[derive(Debug, Clone)]
pub(crate) enum QpOutcome {
    Solved(QpSolution),
    Infeasible,
    Failed(String),
}

/// What a row of the conic program stands for (to read the multipliers).
#[derive(Clone, Copy)]
enum Meaning {
    Equal(usize),
    ConUpper(usize),
    ConLower(usize),
    BoundUpper(usize),
    BoundLower(usize),
    Slack,
}

fn finite(v: f64) -> bool {
    v.abs() < BIG
}

/// The subproblem as a conic program (the shared clarabel builder), with
/// what each row stands for and the number of leading equality rows.
fn program(data: &QpData, mode: Mode) -> (ConicProgram, Vec<Meaning>, usize) {
    let n = data.gradient.len();
    let m = data.lower.len();
    let slacks = !matches!(mode, Mode::Plain);
    let nt = if slacks { m } else { 0 };
    let mut c = ConicProgram::new(n + nt);
    c.known_bounded();

    // Step bounds, intersected with the box in feasibility mode.
    let (mut lo, mut hi) = (data.step_lower.clone(), data.step_upper.clone());
    if let Mode::Feasibility { radius } = mode {
        for j in 0..n {
            lo[j] = lo[j].max(-radius);
            hi[j] = hi[j].min(radius);
        }
    }

    let mut rows = Vec::new();
    let mut push = |c: &mut ConicProgram,
                    kind: Row,
                    coeffs: &mut dyn Iterator<Item = (usize, f64)>,
                    rhs: f64,
                    meaning: Meaning| {
        c.row(kind, coeffs, rhs);
        rows.push(meaning);
    };
    let jrow = |i: usize, sign: f64| (0..n).map(move |j| (j, sign * data.jacobian[(i, j)]));
    // Zero-cone rows first (plain-mode equalities).
    let mut n_zero = 0;
    if !slacks {
        for i in 0..m {
            if data.equality[i] {
                push(
                    &mut c,
                    Row::Equal,
                    &mut jrow(i, 1.0),
                    data.upper[i],
                    Meaning::Equal(i),
                );
                n_zero += 1;
            }
        }
    }
    for i in 0..m {
        if !slacks && data.equality[i] {
            continue;
        }
        let t = |s: f64| std::iter::once((n + i, s)).filter(move |_| slacks);
        if finite(data.upper[i]) {
            push(
                &mut c,
                Row::AtMost,
                &mut jrow(i, 1.0).chain(t(-1.0)),
                data.upper[i],
                Meaning::ConUpper(i),
            );
        }
        if finite(data.lower[i]) {
            push(
                &mut c,
                Row::AtMost,
                &mut jrow(i, -1.0).chain(t(-1.0)),
                -data.lower[i],
                Meaning::ConLower(i),
            );
        }
    }
    for j in 0..n {
        if finite(hi[j]) {
            push(
                &mut c,
                Row::AtMost,
                &mut std::iter::once((j, 1.0)),
                hi[j],
                Meaning::BoundUpper(j),
            );
        }
        if finite(lo[j]) {
            push(
                &mut c,
                Row::AtMost,
                &mut std::iter::once((j, -1.0)),
                -lo[j],
                Meaning::BoundLower(j),
            );
        }
    }
    for i in 0..nt {
        push(
            &mut c,
            Row::AtMost,
            &mut std::iter::once((n + i, -1.0)),
            0.0,
            Meaning::Slack,
        );
    }

    // Objective.
    let feas = matches!(mode, Mode::Feasibility { .. });
    let no_gradient = feas || mode == Mode::MinViolation;
    if !feas {
        c.quadratic(data.hessian);
    }
    let mut q: Vec<f64> = if no_gradient {
        vec![0.0; n]
    } else {
        data.gradient.to_vec()
    };
    let price = match mode {
        Mode::Plain => 0.0,
        Mode::Elastic { penalty } => penalty,
        Mode::Feasibility { .. } | Mode::MinViolation => 1.0,
    };
    q.extend(std::iter::repeat_n(price, nt));
    c.linear(q);
    (c, rows, n_zero)
}

/// Solves one subproblem. Never panics: dimension errors and numerical
/// trouble come back as [`QpOutcome::Failed`].
pub(crate) fn solve(data: &QpData, mode: Mode) -> QpOutcome {
    let n = data.gradient.len();
    let m = data.lower.len();
    let (program, rows, n_zero) = program(data, mode);
    if program.rows() == 0 {
        return unconstrained(data);
    }
    // The Hessian model is positive definite (and the slacks are priced and
    // bounded), so the subproblem is bounded: clarabel's dual-infeasibility
    // verdicts are numerical trouble (the builder retries them).
    let (x, z, s) = match program.solve() {
        ConicOutcome::Solved { x, z, s, .. } => (x, z, s),
        ConicOutcome::PrimalInfeasible => return QpOutcome::Infeasible,
        ConicOutcome::Unbounded => return QpOutcome::Failed("clarabel: unbounded QP".into()),
        ConicOutcome::Failed(e) => return QpOutcome::Failed(e),
    };
    if z.iter().any(|v| !v.is_finite()) {
        return QpOutcome::Failed("clarabel returned a non-finite solution".into());
    }
    let (x, z) = if mode == Mode::Plain {
        let pd = (data.hessian + data.hessian.transpose()) * 0.5;
        let a_dense = program.dense_constraints();
        polish(
            &pd,
            program.linear_term(),
            &a_dense,
            program.rhs(),
            n_zero,
            &x,
            &z,
            &s,
        )
        .unwrap_or((x, z))
    } else {
        (x, z)
    };
    let mut lambda = vec![0.0; m];
    let mut nu = vec![0.0; n];
    for (r, meaning) in rows.iter().enumerate() {
        let z = z[r];
        match *meaning {
            Meaning::Equal(i) | Meaning::ConUpper(i) => lambda[i] += z,
            Meaning::ConLower(i) => lambda[i] -= z,
            Meaning::BoundUpper(j) => nu[j] += z,
            Meaning::BoundLower(j) => nu[j] -= z,
            Meaning::Slack => {}
        }
    }
    QpOutcome::Solved(QpSolution {
        d: x[..n].to_vec(),
        lambda,
        nu,
        slack_sum: x[n..].iter().map(|t| t.max(0.0)).sum(),
    })
}

/// Active-set polish of an interior-point QP solution (as OSQP's solution
/// polishing): with the rows that the interior point found active (`z > s`,
/// and all equalities), solve the equality-constrained KKT system
/// `[P A_a^T; A_a 0] [x; z_a] = [-q; b_a]` directly. Interior-point
/// solutions carry errors of the order of the solver tolerance *in
/// absolute terms*, which near an SQP solution (steps of 1e-9 and less)
/// swamp the step itself; the polished solution is exact to rounding.
/// Accepted only if it is consistent (multiplier signs, inactive rows
/// satisfied, small residual); otherwise `None` and the interior-point
/// solution stands (e.g. linearly dependent active rows).
#[allow(clippy::too_many_arguments)]
fn polish(
    p: &DMatrix<f64>,
    q: &[f64],
    a: &DMatrix<f64>,
    b: &[f64],
    n_zero: usize,
    x: &[f64],
    z: &[f64],
    s: &[f64],
) -> Option<(Vec<f64>, Vec<f64>)> {
    let nv = q.len();
    let active: Vec<usize> = (0..b.len())
        .filter(|&r| r < n_zero || z[r] > s[r])
        .collect();
    let na = active.len();
    if na > nv {
        return None;
    }
    let mut k = DMatrix::zeros(nv + na, nv + na);
    k.view_mut((0, 0), (nv, nv)).copy_from(p);
    let mut rhs = nalgebra::DVector::zeros(nv + na);
    for j in 0..nv {
        rhs[j] = -q[j];
    }
    for (t, &r) in active.iter().enumerate() {
        for j in 0..nv {
            k[(nv + t, j)] = a[(r, j)];
            k[(j, nv + t)] = a[(r, j)];
        }
        rhs[nv + t] = b[r];
    }
    let sol = k.clone().lu().solve(&rhs)?;
    let res = (&k * &sol - &rhs).amax();
    if res.is_nan() || res > 1e-10 * rhs.amax().max(1.0) || sol.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let zmax = z.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    let mut zn = vec![0.0; b.len()];
    for (t, &r) in active.iter().enumerate() {
        let zr = sol[nv + t];
        if r >= n_zero && zr < -1e-9 * zmax {
            return None;
        }
        zn[r] = if r >= n_zero { zr.max(0.0) } else { zr };
    }
    let xn: Vec<f64> = sol.iter().take(nv).copied().collect();
    let ax = a * nalgebra::DVector::from_column_slice(&xn);
    for r in 0..b.len() {
        if ax[r] > b[r] + 1e-9 * b[r].abs().max(1.0) {
            return None;
        }
    }
    // The polished point should not move far from the interior-point one.
    let dx = xn
        .iter()
        .zip(x)
        .fold(0.0_f64, |m, (u, v)| m.max((u - v).abs()));
    let xs = x.iter().fold(1e-8_f64, |m, v| m.max(v.abs()));
    if dx > 1e-3 * xs.max(1.0) {
        return None;
    }
    Some((xn, zn))
}

/// No rows at all: `B d = -g` by Cholesky (B is positive definite).
fn unconstrained(data: &QpData) -> QpOutcome {
    let n = data.gradient.len();
    match data.hessian.clone().cholesky() {
        Some(ch) => {
            let g = nalgebra::DVector::from_column_slice(data.gradient);
            let d = ch.solve(&(-g));
            QpOutcome::Solved(QpSolution {
                d: d.iter().copied().collect(),
                lambda: vec![0.0; data.lower.len()],
                nu: vec![0.0; n],
                slack_sum: 0.0,
            })
        }
        None => QpOutcome::Failed("Hessian model is not positive definite".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min (d1-1)^2 + (d2-2)^2 s.t. d1 + d2 <= 1, d1 >= 0, by hand: the KKT
    /// point is d = (0, 1); stationarity 2 (d - (1, 2)) + lambda (1, 1) +
    /// nu e1 = 0 gives lambda = 2 and nu_1 = 0 (d1 = 0 is weakly active).
    #[test]
    fn small_qp_matches_hand_solution() {
        let h = DMatrix::from_diagonal_element(2, 2, 2.0);
        let g = [-2.0, -4.0];
        let j = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        let data = QpData {
            hessian: &h,
            gradient: &g,
            jacobian: &j,
            lower: vec![f64::NEG_INFINITY],
            upper: vec![1.0],
            equality: &[false],
            step_lower: vec![0.0, f64::NEG_INFINITY],
            step_upper: vec![f64::INFINITY; 2],
        };
        let QpOutcome::Solved(s) = solve(&data, Mode::Plain) else {
            panic!("QP not solved")
        };
        // Interior-point accuracy ~1e-9 on these O(1) numbers.
        assert!(
            (s.d[0] - 0.0).abs() < 1e-7 && (s.d[1] - 1.0).abs() < 1e-7,
            "{:?}",
            s.d
        );
        assert!((s.lambda[0] - 2.0).abs() < 1e-6, "{:?}", s.lambda);
        assert!(s.nu[0].abs() < 1e-6);
        // Inconsistent: d1 + d2 <= 1 with d >= 0 and d1 + d2 = 3 on a second row.
        let j2 = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let data2 = QpData {
            jacobian: &j2,
            lower: vec![f64::NEG_INFINITY, 3.0],
            upper: vec![1.0, 3.0],
            equality: &[false, true],
            ..data
        };
        assert!(matches!(solve(&data2, Mode::Plain), QpOutcome::Infeasible));
        // Feasibility LP: the least l1 violation is 2 (any d1 + d2 in [1, 3]).
        let QpOutcome::Solved(f) = solve(&data2, Mode::Feasibility { radius: 10.0 }) else {
            panic!("LP not solved")
        };
        assert!((f.slack_sum - 2.0).abs() < 1e-7, "{}", f.slack_sum);
    }
}
