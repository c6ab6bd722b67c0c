//! argmin's L-BFGS and Gauss-Newton behind flexdyn's problem abstraction,
//! and the least-squares statistics.

use flexdyn::optimize::{
    least_squares, minimize, minimize_lbfgs, minimize_sqp, Derivatives, EvalError, LbfgsOptions,
    LeastSquaresOptions, LeastSquaresProblem, Method, NlpProblem, OptimizeError, Options, Problem,
    SqpOptions, Status, Values, Variable,
};
use nalgebra::DMatrix;

/// Straight-line regression y = a + b t on 10 points with deterministic
/// scatter. Closed form (any statistics text): b = Sty / Stt, a = ybar - b tbar,
/// sigma^2 = RSS / (m - 2), se(b) = sqrt(sigma^2 / Stt),
/// se(a) = sqrt(sigma^2 (1/m + tbar^2 / Stt)), corr(a, b) = -tbar / sqrt(Stt/m + tbar^2).
struct Line {
    t: Vec<f64>,
    y: Vec<f64>,
}

impl LeastSquaresProblem for Line {
    fn variables(&self) -> Vec<Variable> {
        vec![Variable::free("a"), Variable::free("b")]
    }
    fn residual_names(&self) -> Vec<String> {
        (0..self.t.len()).map(|i| format!("point {i}")).collect()
    }
    fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, EvalError> {
        Ok(self
            .t
            .iter()
            .zip(&self.y)
            .map(|(t, y)| x[0] + x[1] * t - y)
            .collect())
    }
    fn jacobian(&self, _x: &[f64]) -> Result<DMatrix<f64>, EvalError> {
        Ok(DMatrix::from_fn(self.t.len(), 2, |i, j| {
            if j == 0 {
                1.0
            } else {
                self.t[i]
            }
        }))
    }
}

#[test]
fn linear_regression_matches_closed_form() {
    let t: Vec<f64> = (0..10).map(|i| 1.0 + 0.5 * i as f64).collect();
    let y: Vec<f64> = t
        .iter()
        .enumerate()
        .map(|(i, t)| 2.0 - 0.7 * t + 0.1 * ((i * 7 % 5) as f64 - 2.0))
        .collect();
    let m = t.len() as f64;
    let tbar = t.iter().sum::<f64>() / m;
    let ybar = y.iter().sum::<f64>() / m;
    let stt: f64 = t.iter().map(|t| (t - tbar).powi(2)).sum();
    let sty: f64 = t.iter().zip(&y).map(|(t, y)| (t - tbar) * (y - ybar)).sum();
    let b = sty / stt;
    let a = ybar - b * tbar;
    let rss: f64 = t.iter().zip(&y).map(|(t, y)| (a + b * t - y).powi(2)).sum();
    let s2 = rss / (m - 2.0);
    let se_a = (s2 * (1.0 / m + tbar * tbar / stt)).sqrt();
    let se_b = (s2 / stt).sqrt();
    let corr = -tbar / (stt / m + tbar * tbar).sqrt();

    let fit = least_squares(&Line { t, y }, &[0.0, 0.0], &LeastSquaresOptions::default()).unwrap();
    assert_eq!(
        fit.solution.status,
        Status::Converged,
        "{}",
        fit.solution.message
    );
    // One Gauss-Newton step solves a linear problem exactly; what is left is
    // rounding (condition of J ~ 10): 1e-12 relative.
    let rel = |x: f64, r: f64| (x - r).abs() / r.abs();
    assert!(rel(fit.solution.x[0], a) < 1e-12 && rel(fit.solution.x[1], b) < 1e-12);
    let st = &fit.statistics;
    assert_eq!(st.degrees_of_freedom, 8);
    assert!(rel(st.sum_of_squares, rss) < 1e-10);
    assert!(rel(st.sigma2.unwrap(), s2) < 1e-10);
    let se = st.standard_errors.as_ref().unwrap();
    assert!(
        rel(se[0], se_a) < 1e-10 && rel(se[1], se_b) < 1e-10,
        "{se:?} vs {se_a} {se_b}"
    );
    let c = st.correlation.as_ref().unwrap();
    assert!(rel(c[0][1], corr) < 1e-10 && c[0][1] == c[1][0] && (c[0][0] - 1.0).abs() < 1e-14);
    assert_eq!(fit.residuals.len(), 10);
}

/// NIST StRD nonlinear regression "Misra1a" (Misra 1978; certified values
/// from NIST's Statistical Reference Datasets): y = b1 (1 - exp(-b2 x)).
struct Misra1a;
const X: [f64; 14] = [
    77.6, 114.9, 141.1, 190.8, 239.9, 289.0, 332.8, 378.4, 434.8, 477.3, 536.8, 593.1, 689.1, 760.0,
];
const Y: [f64; 14] = [
    10.07, 14.73, 17.94, 23.93, 29.61, 35.18, 40.02, 44.82, 50.76, 55.05, 61.01, 66.40, 75.47,
    81.78,
];

impl LeastSquaresProblem for Misra1a {
    fn variables(&self) -> Vec<Variable> {
        vec![Variable::free("b1"), Variable::free("b2")]
    }
    fn residual_names(&self) -> Vec<String> {
        (1..=14).map(|i| format!("y{i}")).collect()
    }
    fn residuals(&self, b: &[f64]) -> Result<Vec<f64>, EvalError> {
        Ok(X.iter()
            .zip(Y)
            .map(|(x, y)| b[0] * (1.0 - (-b[1] * x).exp()) - y)
            .collect())
    }
    fn jacobian(&self, b: &[f64]) -> Result<DMatrix<f64>, EvalError> {
        Ok(DMatrix::from_fn(14, 2, |i, j| {
            let e = (-b[1] * X[i]).exp();
            if j == 0 {
                1.0 - e
            } else {
                b[0] * X[i] * e
            }
        }))
    }
}

/// Both NIST start points reach the certified parameters (11 digits
/// published; 1e-7 relative, well inside what the KKT stop leaves) and the
/// certified standard deviations (same sigma^2 (J^T J)^-1 definition,
/// evaluated at our optimum: 1e-6 relative) and residual sum of squares.
#[test]
fn misra1a_matches_nist_certified_values() {
    for start in [[500.0, 1e-4], [250.0, 5e-4]] {
        let fit = least_squares(&Misra1a, &start, &LeastSquaresOptions::default()).unwrap();
        let s = &fit.solution;
        assert_eq!(s.status, Status::Converged, "{}", s.message);
        let rel = |x: f64, r: f64| (x - r).abs() / r.abs();
        assert!(rel(s.x[0], 2.3894212918e2) < 1e-7, "{:?}", s.x);
        assert!(rel(s.x[1], 5.5015643181e-4) < 1e-7, "{:?}", s.x);
        let se = fit.statistics.standard_errors.as_ref().unwrap();
        assert!(rel(se[0], 2.7070075241) < 1e-6, "{se:?}");
        assert!(rel(se[1], 7.2668688436e-6) < 1e-6, "{se:?}");
        assert!(rel(fit.statistics.sum_of_squares, 1.2455138894e-1) < 1e-8);
        assert!(rel(fit.statistics.sigma2.unwrap().sqrt(), 1.0187876330e-1) < 1e-8);
        println!(
            "Misra1a from {start:?}: {} Gauss-Newton iterations",
            s.iterations
        );
    }
}

#[test]
fn least_squares_rejects_what_it_cannot_do() {
    struct Bounded;
    impl LeastSquaresProblem for Bounded {
        fn variables(&self) -> Vec<Variable> {
            vec![Variable::new("p", 0.0, 1.0)]
        }
        fn residual_names(&self) -> Vec<String> {
            vec!["r".into()]
        }
        fn residuals(&self, x: &[f64]) -> Result<Vec<f64>, EvalError> {
            Ok(vec![x[0]])
        }
        fn jacobian(&self, _x: &[f64]) -> Result<DMatrix<f64>, EvalError> {
            Ok(DMatrix::from_element(1, 1, 1.0))
        }
    }
    let e = least_squares(&Bounded, &[0.5], &LeastSquaresOptions::default()).unwrap_err();
    assert!(matches!(e, OptimizeError::Unsupported { .. }), "{e}");
}

/// Rosenbrock's function from (-1.2, 1); minimum (1, 1), f = 0.
struct Rosenbrock;
impl NlpProblem for Rosenbrock {
    fn variables(&self) -> Vec<Variable> {
        vec![Variable::free("x1"), Variable::free("x2")]
    }
    fn values(&self, x: &[f64]) -> Result<Values, EvalError> {
        Ok(Values {
            objective: 100.0 * (x[1] - x[0] * x[0]).powi(2) + (1.0 - x[0]).powi(2),
            constraints: vec![],
        })
    }
    fn derivatives(&self, x: &[f64]) -> Result<Derivatives, EvalError> {
        let u = x[1] - x[0] * x[0];
        Ok(Derivatives {
            values: self.values(x)?,
            gradient: vec![-400.0 * u * x[0] - 2.0 * (1.0 - x[0]), 200.0 * u],
            jacobian: DMatrix::zeros(0, 2),
        })
    }
}

/// The gradient tolerance 1e-10 puts x within ~1e-10 / lambda_min(H) ~ 3e-10
/// of (1, 1) (H's smallest eigenvalue at the minimum is 0.4): 1e-6 holds.
#[test]
fn lbfgs_solves_rosenbrock() {
    let s = minimize_lbfgs(&Rosenbrock, &[-1.2, 1.0], &LbfgsOptions::default()).unwrap();
    assert_eq!(s.status, Status::Converged, "{}", s.message);
    assert!(
        (s.x[0] - 1.0).abs() < 1e-6 && (s.x[1] - 1.0).abs() < 1e-6,
        "{:?}",
        s.x
    );
    assert!(s.objective.final_value < 1e-12);
    assert!(s.objective.initial > 24.0);
    assert!(s.history.len() as u64 == s.iterations && s.iterations > 10);
    println!(
        "L-BFGS on Rosenbrock: {} iterations, {:?}",
        s.iterations, s.evaluations
    );
    // Constrained problems are refused (use SQP).
    let hs = flexdyn::optimize::test_problems::TestProblem::new(
        flexdyn::optimize::test_problems::Kind::Hs6,
    );
    assert!(matches!(
        minimize_lbfgs(&hs, &hs.x0, &LbfgsOptions::default()),
        Err(OptimizeError::Unsupported { .. })
    ));
}

/// The one entry `minimize` runs the same three solvers as the older
/// functions, to the bit, with the one tolerance vocabulary
/// (`tolerance` is SQP's KKT bound, L-BFGS's gradient bound and
/// Gauss-Newton's residual-change bound), and refuses a method that does
/// not take the problem's form.
#[test]
fn one_entry_runs_each_method_as_its_own_function() {
    let hs = flexdyn::optimize::test_problems::TestProblem::new(
        flexdyn::optimize::test_problems::Kind::Hs71,
    );
    let mut sqp = SqpOptions::default();
    sqp.settings.tolerance = 1e-10;
    let old = minimize_sqp(&hs, &hs.x0, &sqp, vec![]).unwrap();
    let new = minimize(
        &hs,
        &hs.x0,
        &Options::new(Method::Sqp).with_tolerance(1e-10),
    )
    .unwrap();
    assert_eq!(old, new);
    assert_eq!(new.status, Status::Converged);

    let mut lbfgs = LbfgsOptions::default();
    lbfgs.tolerance_grad = 1e-6;
    let old = minimize_lbfgs(&Rosenbrock, &[-1.2, 1.0], &lbfgs).unwrap();
    let o = Options::new(Method::Lbfgs).with_tolerance(1e-6);
    let new = minimize(&Rosenbrock, &[-1.2, 1.0], &o).unwrap();
    assert_eq!(old, new);
    assert!(new.iterations > 10);

    let t: Vec<f64> = (0..8).map(|i| 0.5 * i as f64).collect();
    let y: Vec<f64> = t.iter().map(|t| 1.0 + 0.3 * t + 0.01 * t * t).collect();
    let line = Line { t, y };
    let old = least_squares(&line, &[0.0, 0.0], &LeastSquaresOptions::default()).unwrap();
    let o = Options::new(Method::GaussNewton);
    let new = minimize(Problem::least_squares(&line), &[0.0, 0.0], &o).unwrap();
    let fit = new
        .fit
        .clone()
        .expect("a Gauss-Newton solution carries its fit");
    assert_eq!(fit.statistics, old.statistics);
    assert_eq!(fit.residuals, old.residuals);
    assert_eq!(
        (&new.x, new.iterations),
        (&old.solution.x, old.solution.iterations)
    );
    assert_eq!(new.history, old.solution.history);

    let e = minimize(&Rosenbrock, &[0.0, 0.0], &o).unwrap_err();
    assert!(matches!(e, OptimizeError::ProblemForm { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "method gauss-newton takes a least-squares problem, not a nonlinear program"
    );
    let e = minimize(
        Problem::least_squares(&line),
        &[0.0, 0.0],
        &Options::default(),
    );
    assert!(matches!(e, Err(OptimizeError::ProblemForm { .. })));
}
