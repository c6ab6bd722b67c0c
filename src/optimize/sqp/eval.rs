//! Counted, checked problem evaluations for the SQP solver: every value that
//! enters the iteration is finite and of the declared size.

use super::state::SqpState;
use crate::optimize::problem::{
    check_derivatives, check_values, Derivatives, EvalError, NlpProblem, Values,
};
use argmin::core::Problem;

fn flatten<T>(r: Result<Result<T, EvalError>, argmin::core::Error>) -> Result<T, EvalError> {
    r.unwrap_or_else(|e| {
        Err(EvalError::Failed {
            reason: e.to_string(),
        })
    })
}

pub(crate) fn eval_values<O: NlpProblem>(
    problem: &mut Problem<O>,
    st: &mut SqpState,
    x: &[f64],
) -> Result<Values, EvalError> {
    st.evaluations.values += 1;
    st.count("values_count");
    let m = st.m();
    flatten(problem.problem("values_count", |p| {
        Ok(p.values(x).and_then(|v| check_values(&v, m).map(|_| v)))
    }))
}

pub(crate) fn eval_derivatives<O: NlpProblem>(
    problem: &mut Problem<O>,
    st: &mut SqpState,
    x: &[f64],
) -> Result<Derivatives, EvalError> {
    st.evaluations.derivatives += 1;
    st.count("derivatives_count");
    let (n, m) = (x.len(), st.m());
    flatten(problem.problem("derivatives_count", |p| {
        Ok(p.derivatives(x)
            .and_then(|d| check_derivatives(&d, n, m).map(|_| d)))
    }))
}
