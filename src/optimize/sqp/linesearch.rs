//! Backtracking line search on the l1 exact penalty (merit) function
//! `phi(x; mu) = f(x) + mu sum_i viol_i(x)` (Nocedal & Wright, eq. 15.24 and
//! Algorithm 18.3), with one second-order correction when the full step is
//! rejected. Armijo condition `phi(x + a d) <= phi(x) + eta a D`, with `D`
//! the directional derivative bound `g^T d - mu (theta - theta_lin)`
//! (N&W eq. 18.29, with the linearized violation `theta_lin` left by an
//! elastic step).

use super::eval::{eval_derivatives, eval_values};
use super::state::SqpState;
use super::step::second_order_correction;
use crate::optimize::kkt::l1_violation;
use crate::optimize::problem::{Derivatives, EvalError, NlpProblem};
use argmin::core::Problem;
use nalgebra::DMatrix;

pub(crate) struct Search<'a> {
    pub b: &'a DMatrix<f64>,
    pub jac: &'a DMatrix<f64>,
    pub d: &'a [f64],
    pub penalty: f64,
    /// Directional derivative bound `D < 0`.
    pub slope: f64,
    pub armijo: f64,
    pub max_backtracks: u32,
    pub second_order_correction: bool,
}

pub(crate) struct Accepted {
    pub x: Vec<f64>,
    pub derivatives: Derivatives,
    pub alpha: f64,
    pub soc: bool,
}

pub(crate) enum SearchOutcome {
    Accepted(Accepted),
    Failed {
        message: String,
        /// The last derivative failure, if that is why steps were rejected.
        derivative: Option<EvalError>,
    },
}

fn project(st: &SqpState, x: &[f64], d: &[f64], alpha: f64) -> Vec<f64> {
    x.iter()
        .zip(d)
        .zip(&st.variables)
        .map(|((x, d), v)| (x + alpha * d).clamp(v.lower, v.upper))
        .collect()
}

pub(crate) fn search<O: NlpProblem>(
    problem: &mut Problem<O>,
    st: &mut SqpState,
    s: &Search,
) -> SearchOutcome {
    let phi0 = st.objective + s.penalty * l1_violation(&st.constraint_values, &st.constraints);
    let x0 = st.x.clone();
    let mut alpha = 1.0_f64;
    let mut last_derivative = None;
    let mut last_message = String::from("merit function did not decrease");
    for k in 0..s.max_backtracks {
        let xt = project(st, &x0, s.d, alpha);
        let vt = match eval_values(problem, st, &xt) {
            Ok(v) => v,
            Err(e) => {
                // Outside the model's domain: shorten the step.
                last_message = format!("trial point not evaluable: {e}");
                alpha *= 0.25;
                continue;
            }
        };
        let phit = vt.objective + s.penalty * l1_violation(&vt.constraints, &st.constraints);
        let target = phi0 + s.armijo * alpha * s.slope;
        if phit <= target {
            match eval_derivatives(problem, st, &xt) {
                Ok(derivatives) => {
                    return SearchOutcome::Accepted(Accepted {
                        x: xt,
                        derivatives,
                        alpha,
                        soc: false,
                    })
                }
                Err(e) => {
                    last_message = format!("no derivatives at the accepted point: {e}");
                    last_derivative = Some(e);
                    alpha *= 0.5;
                    continue;
                }
            }
        }
        if k == 0 && s.second_order_correction {
            st.evaluations.qp_solves += 1;
            if let Some(dh) = second_order_correction(st, s.b, s.jac, &vt.constraints, s.d) {
                let xs = project(st, &x0, &dh, 1.0);
                if let Ok(vs) = eval_values(problem, st, &xs) {
                    let phis =
                        vs.objective + s.penalty * l1_violation(&vs.constraints, &st.constraints);
                    if phis <= phi0 + s.armijo * s.slope {
                        if let Ok(derivatives) = eval_derivatives(problem, st, &xs) {
                            return SearchOutcome::Accepted(Accepted {
                                x: xs,
                                derivatives,
                                alpha: 1.0,
                                soc: true,
                            });
                        }
                    }
                }
            }
        }
        // Quadratic interpolation of phi along d, safeguarded to [0.1, 0.5] alpha.
        let denom = 2.0 * (phit - phi0 - s.slope * alpha);
        let aq = if denom > 0.0 {
            -s.slope * alpha * alpha / denom
        } else {
            0.5 * alpha
        };
        alpha = aq.clamp(0.1 * alpha, 0.5 * alpha);
    }
    SearchOutcome::Failed {
        message: format!("{last_message} after {} trial steps", s.max_backtracks),
        derivative: last_derivative,
    }
}
