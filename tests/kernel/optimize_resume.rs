//! Checkpoint/resume, failure statuses and the serialized report of the SQP
//! optimizer.

use argmin::core::observers::Observe;
use argmin::core::KV;
use flexdyn::optimize::test_problems::{Kind, TestProblem};
use flexdyn::optimize::{
    minimize_sqp, CheckpointOptions, Constraint, Derivatives, EvalError, NlpProblem, OptimizeError,
    SqpOptions, SqpState, Status, Values, Variable,
};

/// Fails the run at one iteration, as a crash or Ctrl-C would.
struct CrashAt(u64);
impl Observe<SqpState> for CrashAt {
    fn observe_iter(&mut self, st: &SqpState, _kv: &KV) -> Result<(), argmin::core::Error> {
        if st.iter == self.0 {
            return Err(argmin::core::Error::msg("simulated interruption"));
        }
        Ok(())
    }
}

/// An interrupted run resumes from its argmin checkpoint to the same
/// optimum as an uninterrupted one: same iterate (to the JSON round trip of
/// floats, 1e-12), same iteration and evaluation counts.
#[test]
fn interrupted_run_resumes_to_the_same_optimum() {
    let p = TestProblem::new(Kind::Hs71);
    let dir = std::env::temp_dir().join(format!("flexdyn-optim-resume-{}", std::process::id()));
    let path = dir.join("hs71.json");
    let _ = std::fs::remove_file(&path);
    let with_cp = |resume: bool| {
        SqpOptions::default().with_checkpoint(CheckpointOptions::new(&path).with_resume(resume))
    };
    let reference = minimize_sqp(&p, &p.x0, &SqpOptions::default(), vec![]).unwrap();
    assert_eq!(reference.status, Status::Converged);
    assert!(reference.iterations > 4);

    let crashed = minimize_sqp(&p, &p.x0, &with_cp(false), vec![Box::new(CrashAt(3))]);
    assert!(matches!(crashed, Err(OptimizeError::Solver(ref m)) if m.contains("simulated")));
    assert!(path.exists(), "checkpoint written before the interruption");

    // A deliberately wrong start point: the resumed run must ignore it.
    let resumed = minimize_sqp(&p, &[3.0; 4], &with_cp(true), vec![]).unwrap();
    assert_eq!(resumed.status, Status::Converged);
    assert_eq!(resumed.iterations, reference.iterations);
    assert_eq!(resumed.evaluations, reference.evaluations);
    assert_eq!(resumed.history.len(), reference.history.len());
    for (a, b) in resumed.x.iter().zip(&reference.x) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    assert_eq!(resumed.variables[0].initial, p.x0[0]);

    // A checkpoint of another problem is refused with a clear error.
    let other = TestProblem::new(Kind::Hs76);
    let err = minimize_sqp(&other, &other.x0, &with_cp(true), vec![]).unwrap_err();
    assert!(err.to_string().contains("other variables"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// min (x - 3)^2 whose derivatives exist only at the start point (as at a
/// repeated eigenvalue everywhere else): the run ends with the typed status,
/// keeps the start as best feasible point, and reports no NaN.
struct NoDerivatives;
impl NlpProblem for NoDerivatives {
    fn variables(&self) -> Vec<Variable> {
        vec![Variable::new("x", -10.0, 10.0)]
    }
    fn constraints(&self) -> Vec<Constraint> {
        vec![Constraint::at_most("x", 5.0)]
    }
    fn values(&self, x: &[f64]) -> Result<Values, EvalError> {
        Ok(Values {
            objective: (x[0] - 3.0).powi(2),
            constraints: vec![x[0]],
        })
    }
    fn derivatives(&self, x: &[f64]) -> Result<Derivatives, EvalError> {
        if x[0] != 0.0 {
            return Err(EvalError::DerivativeUnavailable {
                reason: "repeated eigenvalue".into(),
            });
        }
        Ok(Derivatives {
            values: self.values(x)?,
            gradient: vec![2.0 * (x[0] - 3.0)],
            jacobian: nalgebra::DMatrix::from_element(1, 1, 1.0),
        })
    }
}

#[test]
fn missing_derivative_is_a_status_with_the_best_point_kept() {
    let s = minimize_sqp(NoDerivatives, &[0.0], &SqpOptions::default(), vec![]).unwrap();
    assert_eq!(s.status, Status::DerivativeUnavailable, "{}", s.message);
    assert!(s.message.contains("repeated eigenvalue"));
    assert_eq!(s.x, vec![0.0]);
    assert_eq!(
        s.best_feasible.as_ref().map(|b| b.x.clone()),
        Some(vec![0.0])
    );
    let json = serde_json::to_string(&s).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"));
}

/// Bad problem definitions are setup errors, not panics.
#[test]
fn setup_errors_are_typed() {
    let p = TestProblem::new(Kind::Hs71);
    let e = minimize_sqp(&p, &[1.0, 2.0], &SqpOptions::default(), vec![]).unwrap_err();
    assert!(matches!(
        e,
        OptimizeError::StartLength {
            expected: 4,
            got: 2
        }
    ));
    let e = minimize_sqp(
        &p,
        &[1.0, f64::NAN, 1.0, 1.0],
        &SqpOptions::default(),
        vec![],
    )
    .unwrap_err();
    assert!(
        matches!(e, OptimizeError::StartNotFinite { index: 1, .. }),
        "{e}"
    );
    let mut bad = p.clone();
    bad.variables[2].lower = 6.0;
    let e = minimize_sqp(&bad, &p.x0, &SqpOptions::default(), vec![]).unwrap_err();
    assert!(e.to_string().contains("x3"), "{e}");
    let mut opts = SqpOptions::default();
    opts.settings.tolerance = 0.0;
    let e = minimize_sqp(&p, &p.x0, &opts, vec![]).unwrap_err();
    assert!(matches!(e, OptimizeError::Setting { ref name, .. } if name == "tolerance"));
}

/// The JSON report carries the fields the study runner prints, with
/// infinite bounds as null and the history of every iteration.
#[test]
fn solution_serializes_for_reports() {
    let p = TestProblem::new(Kind::Hs76);
    let s = minimize_sqp(&p, &p.x0, &SqpOptions::default(), vec![]).unwrap();
    let v: serde_json::Value = serde_json::to_value(&s).unwrap();
    assert_eq!(v["status"], "converged");
    assert_eq!(
        v["objective"]["final"].as_f64(),
        Some(s.objective.final_value)
    );
    assert!(v["variables"][0]["upper"].is_null());
    assert_eq!(v["variables"][0]["lower"].as_f64(), Some(0.0));
    assert_eq!(v["constraints"].as_array().map(|a| a.len()), Some(3));
    assert_eq!(
        v["history"].as_array().map(|a| a.len() as u64),
        Some(s.iterations)
    );
    // History: objective of row 0 is the start, the last row is converged.
    assert_eq!(s.history[0].objective, s.objective.initial);
    assert!(s.history.last().unwrap().kkt <= 1e-8);
}
