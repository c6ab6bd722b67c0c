//! The search direction of one SQP iteration: the plain QP, or, when its
//! linearization is inconsistent, the feasibility LP (infeasibility test)
//! followed by the elastic QP with a steered penalty (Byrd, Nocedal & Waltz,
//! "Steering exact penalty methods for nonlinear programming", Optim. Methods
//! Softw. 23, 2008: the step must achieve a fixed fraction of the best
//! achievable reduction of the linearized violation).

use super::state::SqpState;
use crate::optimize::kkt::l1_violation;
use crate::optimize::qp::{self, Mode, QpData, QpOutcome, QpSolution};
use nalgebra::DMatrix;

pub(crate) struct Step {
    pub qp: QpSolution,
    pub elastic: bool,
    /// Elastic-mode penalty (0 for a plain step).
    pub penalty: f64,
}

pub(crate) enum StepOutcome {
    Step(Step),
    /// A stationary point of the constraint violation that is infeasible.
    Infeasible(String),
    Failed(String),
}

/// QP data at the state's iterate, linearizing around constraint values `c`.
pub(crate) fn qp_data<'a>(
    st: &'a SqpState,
    b: &'a DMatrix<f64>,
    jac: &'a DMatrix<f64>,
    c: &[f64],
    equality: &'a [bool],
) -> QpData<'a> {
    QpData {
        hessian: b,
        gradient: &st.gradient,
        jacobian: jac,
        lower: st
            .constraints
            .iter()
            .zip(c)
            .map(|(k, c)| k.lower - c)
            .collect(),
        upper: st
            .constraints
            .iter()
            .zip(c)
            .map(|(k, c)| k.upper - c)
            .collect(),
        equality,
        step_lower: st
            .variables
            .iter()
            .zip(&st.x)
            .map(|(v, x)| v.lower - x)
            .collect(),
        step_upper: st
            .variables
            .iter()
            .zip(&st.x)
            .map(|(v, x)| v.upper - x)
            .collect(),
    }
}

/// Computes the step; returns it with the number of QP/LP solves.
pub(crate) fn compute(
    st: &SqpState,
    b: &DMatrix<f64>,
    jac: &DMatrix<f64>,
    tolerance: f64,
    max_penalty: f64,
) -> (StepOutcome, u64) {
    let equality: Vec<bool> = st.constraints.iter().map(|k| k.is_equality()).collect();
    let data = qp_data(st, b, jac, &st.constraint_values, &equality);
    let mut solves = 1;
    let plain_error = match qp::solve(&data, Mode::Plain) {
        QpOutcome::Solved(qp) => {
            return (
                StepOutcome::Step(Step {
                    qp,
                    elastic: false,
                    penalty: 0.0,
                }),
                solves,
            )
        }
        QpOutcome::Infeasible => None,
        QpOutcome::Failed(msg) => Some(msg),
    };
    // How far can the linearized violation be reduced at all?
    let theta = l1_violation(&st.constraint_values, &st.constraints);
    let xmax = st.x.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
    solves += 1;
    let best = match qp::solve(
        &data,
        Mode::Feasibility {
            radius: 10.0 * xmax,
        },
    ) {
        QpOutcome::Solved(f) => f.slack_sum,
        QpOutcome::Infeasible | QpOutcome::Failed(_) => {
            let why = plain_error.unwrap_or_else(|| "feasibility LP failed".into());
            return (StepOutcome::Failed(why), solves);
        }
    };
    let achievable = theta - best;
    if achievable <= tolerance * theta.max(1.0) {
        if theta > 0.0 {
            return (
                StepOutcome::Infeasible(format!(
                    "no first-order reduction of the l1 constraint violation {theta:.6e} is possible \
                     (linearized minimum {best:.6e}): a stationary point of the infeasibility"
                )),
                solves,
            );
        }
        // Feasible but the plain QP failed numerically.
        let why =
            plain_error.unwrap_or_else(|| "QP reported infeasible at a feasible point".into());
        return (StepOutcome::Failed(why), solves);
    }
    // Steering target: the reduction of the least-violation QP (same
    // curvature B, no objective), which any large enough penalty attains.
    solves += 1;
    let target = match qp::solve(&data, Mode::MinViolation) {
        QpOutcome::Solved(f) => (theta - f.slack_sum).max(0.0),
        QpOutcome::Infeasible | QpOutcome::Failed(_) => achievable,
    };
    // Start from the merit penalty (>= 1.1 |lambda| of the last plain
    // step); elastic multipliers are capped by rho itself, so they must not
    // feed back into it.
    let mut rho = st.penalty.max(10.0).min(max_penalty);
    let mut last = None;
    while rho <= max_penalty {
        solves += 1;
        match qp::solve(&data, Mode::Elastic { penalty: rho }) {
            QpOutcome::Solved(qp) => {
                let reduction = theta - qp.slack_sum;
                if reduction >= 0.1 * target {
                    return (
                        StepOutcome::Step(Step {
                            qp,
                            elastic: true,
                            penalty: rho,
                        }),
                        solves,
                    );
                }
                last = Some(qp);
            }
            QpOutcome::Infeasible | QpOutcome::Failed(_) => {}
        }
        rho *= 10.0;
    }
    match last {
        Some(qp) => (
            StepOutcome::Step(Step {
                qp,
                elastic: true,
                penalty: max_penalty,
            }),
            solves,
        ),
        None => (
            StepOutcome::Failed("elastic QP could not be solved".into()),
            solves,
        ),
    }
}

/// Second-order correction (N&W eq. 18.51 in SQP form): re-solve the QP
/// with the constraints linearized as `c(x + d) + J (d_hat - d)`, which
/// removes the curvature error of the linearization that makes the l1
/// merit function reject good steps (Maratos effect). Returns `d_hat`.
pub(crate) fn second_order_correction(
    st: &SqpState,
    b: &DMatrix<f64>,
    jac: &DMatrix<f64>,
    c_trial: &[f64],
    d: &[f64],
) -> Option<Vec<f64>> {
    let jd = jac * nalgebra::DVector::from_column_slice(d);
    let shifted: Vec<f64> = c_trial.iter().zip(jd.iter()).map(|(c, j)| c - j).collect();
    let equality: Vec<bool> = st.constraints.iter().map(|k| k.is_equality()).collect();
    let data = qp_data(st, b, jac, &shifted, &equality);
    match qp::solve(&data, Mode::Plain) {
        QpOutcome::Solved(s) => Some(s.d),
        _ => None,
    }
}
