//! The SQP solver under argmin's `Executor` (observers, checkpointing,
//! resume), its final state turned into a [`Solution`]; reached through
//! [`crate::optimize::minimize`] or the older [`minimize_sqp`].

use super::checkpoint::JsonCheckpoint;
use super::minimize::Options;
use super::problem::{NlpProblem, OptimizeError};
use super::solution::{
    opt_bound, ConstraintReport, ObjectiveReport, Solution, Status, VariableReport,
};
use super::sqp::{Sqp, SqpSettings, SqpState};
use argmin::core::checkpointing::CheckpointingFrequency;
use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{Executor, State, KV};
use std::path::PathBuf;

/// Where and how often to checkpoint, and whether to resume.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CheckpointOptions {
    pub path: PathBuf,
    /// Save every this many iterations (1 = every iteration).
    pub every: u64,
    /// Continue from the file if it exists (settings and the iteration
    /// limit come from this call, everything else from the file).
    pub resume: bool,
}

impl CheckpointOptions {
    /// Checkpoint to `path` every iteration, without resuming.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        CheckpointOptions {
            path: path.into(),
            every: 1,
            resume: false,
        }
    }
    pub fn with_every(mut self, every: u64) -> Self {
        self.every = every;
        self
    }
    pub fn with_resume(mut self, resume: bool) -> Self {
        self.resume = resume;
        self
    }
}

/// The options of [`minimize_sqp`] (the one [`Options`] of
/// [`crate::optimize::minimize`] converts from them).
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct SqpOptions {
    pub settings: SqpSettings,
    pub max_iterations: u64,
    pub checkpoint: Option<CheckpointOptions>,
}

impl Default for SqpOptions {
    fn default() -> Self {
        SqpOptions {
            settings: SqpSettings::default(),
            max_iterations: 100,
            checkpoint: None,
        }
    }
}

/// An observer given as a trait object (e.g. a progress bar in the CLI).
pub type SqpObserver = Box<dyn Observe<SqpState>>;

struct Boxed(SqpObserver);

impl Observe<SqpState> for Boxed {
    fn observe_init(
        &mut self,
        name: &str,
        state: &SqpState,
        kv: &KV,
    ) -> Result<(), argmin::core::Error> {
        self.0.observe_init(name, state, kv)
    }
    fn observe_iter(&mut self, state: &SqpState, kv: &KV) -> Result<(), argmin::core::Error> {
        self.0.observe_iter(state, kv)
    }
    fn observe_final(&mut self, state: &SqpState) -> Result<(), argmin::core::Error> {
        self.0.observe_final(state)
    }
}

impl SqpOptions {
    /// The defaults with `settings`.
    pub fn new(settings: SqpSettings) -> Self {
        SqpOptions {
            settings,
            ..Default::default()
        }
    }
    pub fn with_max_iterations(mut self, max_iterations: u64) -> Self {
        self.max_iterations = max_iterations;
        self
    }
    pub fn with_checkpoint(mut self, checkpoint: CheckpointOptions) -> Self {
        self.checkpoint = Some(checkpoint);
        self
    }
}

/// Minimizes `problem` from `x0` by SQP. Setup errors (bad bounds, start
/// point, settings, unreadable checkpoint, an error raised by an observer)
/// are `Err`; everything that happens while iterating is a [`Status`].
/// The same as [`crate::optimize::minimize_with`] with `Options::from(options)`.
pub fn minimize_sqp<P: NlpProblem>(
    problem: P,
    x0: &[f64],
    options: &SqpOptions,
    observers: Vec<SqpObserver>,
) -> Result<Solution, OptimizeError> {
    run_sqp(problem, x0, &Options::from(options), observers)
}

/// The SQP run of [`crate::optimize::minimize`].
pub(super) fn run_sqp<P: NlpProblem>(
    problem: P,
    x0: &[f64],
    options: &Options,
    observers: Vec<SqpObserver>,
) -> Result<Solution, OptimizeError> {
    let settings = options.sqp_settings();
    let solver = Sqp::new(settings.clone())?;
    let mut resumed = None;
    if let Some(cp) = options.checkpoint.as_ref().filter(|c| c.resume) {
        let read = JsonCheckpoint::read::<Sqp, SqpState>(&cp.path).map_err(|message| {
            OptimizeError::Checkpoint {
                path: cp.path.display().to_string(),
                message,
            }
        })?;
        if let Some((_, st)) = read {
            let (vars, cons) = (problem.variables(), problem.constraints());
            let same = st.variables.len() == vars.len()
                && st.constraints.len() == cons.len()
                && st
                    .variables
                    .iter()
                    .zip(&vars)
                    .all(|(a, b)| a.name == b.name)
                && st
                    .constraints
                    .iter()
                    .zip(&cons)
                    .all(|(a, b)| a.name == b.name);
            if !same {
                return Err(OptimizeError::Checkpoint {
                    path: cp.path.display().to_string(),
                    message: "it belongs to a problem with other variables or constraints".into(),
                });
            }
            resumed = Some(st);
        }
    }
    let objective_name = problem.objective_name();
    let max_iters = options.iteration_limit();
    let start = x0.to_vec();
    let mut exec = Executor::new(problem, solver)
        .ctrlc(false)
        .configure(move |s: SqpState| match resumed {
            Some(st) => st.max_iters(max_iters),
            None => s.param(start).max_iters(max_iters),
        });
    if let Some(cp) = &options.checkpoint {
        let freq = CheckpointingFrequency::Every(cp.every.max(1));
        exec = exec.checkpointing(JsonCheckpoint::new(cp.path.clone(), freq, false));
    }
    for o in observers {
        exec = exec.add_observer(Boxed(o), ObserverMode::Always);
    }
    let result = exec
        .run()
        .map_err(|e| match e.downcast::<OptimizeError>() {
            Ok(oe) => oe,
            Err(e) => OptimizeError::Solver(e.to_string()),
        })?;
    let mut sol = sqp_solution(&result.state, &settings);
    sol.objective.name = objective_name;
    Ok(sol)
}

/// The report of a finished (or stopped) SQP state.
pub fn sqp_solution(st: &SqpState, settings: &SqpSettings) -> Solution {
    // The solver's own verdict when it stopped itself, argmin's otherwise.
    let (status, message) = match st.status {
        Some(s) => (s, st.message.clone()),
        None => Status::from_termination(st.get_termination_reason(), || {
            format!("{} iterations without convergence", st.iter)
        }),
    };
    let ftol = settings.feasibility_tolerance;
    let near = |v: f64, b: f64| b.is_finite() && (v - b).abs() <= ftol * b.abs().max(1.0);
    let variables = st
        .variables
        .iter()
        .enumerate()
        .map(|(j, v)| VariableReport {
            name: v.name.clone(),
            initial: st.x0[j],
            value: st.x[j],
            lower: opt_bound(v.lower),
            upper: opt_bound(v.upper),
            multiplier: st.nu[j],
            active: near(st.x[j], v.lower) || near(st.x[j], v.upper),
        })
        .collect();
    let constraints = st
        .constraints
        .iter()
        .enumerate()
        .map(|(i, k)| {
            let c = st.constraint_values[i];
            ConstraintReport {
                name: k.name.clone(),
                value: c,
                lower: opt_bound(k.lower),
                upper: opt_bound(k.upper),
                multiplier: st.lambda[i],
                active: k.is_equality() || near(c, k.lower) || near(c, k.upper),
            }
        })
        .collect();
    Solution {
        method: format!(
            "sqp ({})",
            match settings.hessian {
                super::sqp::HessianMode::Bfgs => "damped BFGS",
                super::sqp::HessianMode::Exact => "exact Hessian",
            }
        ),
        status,
        message,
        iterations: st.iter,
        objective: ObjectiveReport {
            name: "objective".into(),
            initial: st.objective_initial,
            final_value: st.objective,
        },
        x: st.x.clone(),
        variables,
        constraints,
        kkt: st.kkt,
        kkt_residual: st.kkt.max,
        max_violation: st.violation,
        evaluations: st.evaluations,
        best_feasible: st.best.clone(),
        history: st.history.clone(),
        fit: None,
    }
}
