//! Solving an `[optimize]` section and documenting the result: the
//! derivative check at the start point, the solve, physical values of the
//! variables, constraints (with multipliers) and outputs before and after,
//! the fit statistics of a least-squares section, and the final design.

use super::error::{OptimizeStudyError, Step};
use super::layout::LayoutDoc;
use super::spec::{Built, Method, OptimizeSpec};
use crate::evaluate::{Output, SpeedRange};
use crate::optimize::{
    check_derivatives_fd, minimize_with, CheckpointOptions, DerivativeCheck, DesignObjective,
    DesignProblem, DesignResiduals, EffortProblem, Evaluations, FitStatistics, IterationRecord,
    PhysicalPoint, Problem, Solution, SqpObserver,
};
use crate::study::flutter::{flutter_doc, FlutterDoc, SpeedUnit};
use crate::vehicle::Vehicle;
use crate::Error;
use serde::Serialize;

/// Largest relative disagreement with central differences that the report
/// calls agreement: sweep crossings carry the crossing solver's tolerance
/// into their finite differences (tests/optimize_design.rs measures
/// < 1e-4 on the flutter-margin problem; smooth outputs agree to ~1e-8).
pub const FD_AGREEMENT: f64 = 1e-4;
/// Absolute differences at or below this count as agreement too: a zero
/// gradient (`design_change` at the start) against its differences of
/// round-off size.
pub const FD_ABSOLUTE: f64 = 1e-10;

/// Whether one function's check is agreement (see [`FD_AGREEMENT`]).
pub fn agrees(f: &crate::optimize::FunctionCheck) -> bool {
    f.max_relative_error <= FD_AGREEMENT || f.max_absolute_error <= FD_ABSOLUTE
}

/// Options of one run (the CLI's progress bar and `--resume`).
#[derive(Default)]
pub struct RunOptions {
    pub checkpoint: Option<CheckpointOptions>,
    pub observers: Vec<SqpObserver>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ObjectiveDoc {
    pub name: String,
    pub initial: f64,
    #[serde(rename = "final")]
    pub final_value: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct VariableDoc {
    pub name: String,
    pub initial: f64,
    pub value: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct ConstraintDoc {
    pub output: String,
    pub value: f64,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    /// `lambda_i` of `L = f + lambda^T c` in objective units per output
    /// unit (of the minimized objective: `-objective` for `maximize`).
    pub multiplier: f64,
    pub active: bool,
}

/// The `--json` document of `flexdyn optimize` (issue 13's contract).
#[derive(Debug, Clone, Serialize)]
pub struct OptimizeJson {
    pub status: String,
    pub iterations: u64,
    pub objective: ObjectiveJson,
    pub variables: Vec<VariableDoc>,
    pub constraints: Vec<ConstraintDoc>,
    pub kkt_residual: f64,
    pub evaluations: Evaluations,
}

/// `{"initial", "final"}` of the `--json` document.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectiveJson {
    pub initial: f64,
    #[serde(rename = "final")]
    pub final_value: f64,
}

/// One output before and after (file units).
#[derive(Debug, Clone, Serialize)]
pub struct OutputRow {
    pub name: String,
    pub initial: f64,
    #[serde(rename = "final")]
    pub final_value: f64,
}

/// One fitted residual.
#[derive(Debug, Clone, Serialize)]
pub struct ResidualDoc {
    pub output: String,
    pub target: f64,
    pub sigma: f64,
    pub initial: f64,
    #[serde(rename = "final")]
    pub final_value: f64,
    /// `(final - target) / sigma`.
    pub residual: f64,
    pub source: Option<String>,
}

/// A least-squares fit: residuals and the statistics of the fitted values.
#[derive(Debug, Clone, Serialize)]
pub struct FitDoc {
    pub residuals: Vec<ResidualDoc>,
    pub statistics: FitStatistics,
}

/// Everything an `[optimize]` section produced (`results.json`).
#[derive(Debug, Clone, Serialize)]
pub struct OptimizeDoc {
    pub method: String,
    pub model: &'static str,
    /// The aircraft file's speed unit (speeds in constraints and outputs).
    pub speed_unit: &'static str,
    pub status: String,
    pub message: String,
    pub iterations: u64,
    pub objective: ObjectiveDoc,
    pub variables: Vec<VariableDoc>,
    pub constraints: Vec<ConstraintDoc>,
    pub kkt_residual: f64,
    pub max_violation: f64,
    pub evaluations: Evaluations,
    pub derivative_check: DerivativeCheck,
    pub outputs: Vec<OutputRow>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit: Option<FitDoc>,
    pub history: Vec<IterationRecord>,
    /// Scaled variables `x / scale` at the start and the end (chart).
    #[serde(skip)]
    pub scaled: (Vec<f64>, Vec<f64>),
    /// The final design's flutter sweep (when an output needs a sweep).
    #[serde(skip)]
    pub final_flutter: Option<FlutterDoc>,
    /// `[optimize.suppression]`: open and closed loop, margins, gain schedule.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feedback: Option<super::feedback::FeedbackDoc>,
    /// `[optimize.gust]`: gust loads of the open and the closed loop.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gust: Option<super::gust::GustReportDoc>,
    /// The aircraft file's length unit (flap edges).
    #[serde(skip)]
    pub length_unit: &'static str,
    /// Moving flaps: edges, residues before and after, planform charts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layout: Option<super::layout::LayoutDoc>,
    /// The final design as aircraft-file TOML.
    #[serde(skip)]
    pub aircraft_toml: String,
    /// The checkpoint file's text, copied into the output folder.
    #[serde(skip)]
    pub checkpoint: Option<String>,
}

impl OptimizeDoc {
    /// The `--json` document.
    pub fn to_json(&self) -> OptimizeJson {
        OptimizeJson {
            status: self.status.clone(),
            iterations: self.iterations,
            objective: ObjectiveJson {
                initial: self.objective.initial,
                final_value: self.objective.final_value,
            },
            variables: self.variables.clone(),
            constraints: self.constraints.clone(),
            kkt_residual: self.kkt_residual,
            evaluations: self.evaluations,
        }
    }
}

fn opt(b: f64) -> Option<f64> {
    b.is_finite().then_some(b)
}

/// Solve the section against `v` (`file` names the study in errors):
/// the document and its Markdown. The steps: build and check the section,
/// check the derivatives at the start, solve, evaluate both designs, then
/// document variables, objective, constraints, outputs, the fit, the final
/// flutter sweep, the feedback loop and the flap layout.
pub fn run(
    spec: &OptimizeSpec,
    file: &str,
    v: &Vehicle<f64>,
    options: RunOptions,
) -> Result<(OptimizeDoc, String), Error> {
    let built = spec.build(file, v)?;
    let (effort, check) = start_check(&built)?;
    let sol = solve(&built, effort.as_ref(), options)?;
    let ends = Ends::of(&built, &sol)?;
    let p = &built.problem;
    let (variables, scaled) = variable_docs(p, &ends);
    let objective = objective_doc(p, effort.as_ref(), &sol, &ends);
    let objective_scale = effort
        .as_ref()
        .map_or(p.objective_scale(), EffortProblem::scale);
    let final_flutter = final_flutter(p, v, &ends.vehicle)?;
    let feedback = match &built.feedback {
        Some(plan) => Some(super::feedback::feedback_doc(
            &built,
            plan,
            p.design().vehicle(),
            &ends.vehicle,
        )?),
        None => None,
    };
    let layout = layout(&built, &ends.vehicle)?;
    let gust = match &built.gust {
        Some(spec) => Some(super::gust::gust_report(&built, spec, &ends.vehicle)?),
        None => None,
    };
    let doc = OptimizeDoc {
        method: sol.method.clone(),
        model: built.model.name(),
        speed_unit: v.units.speed(),
        length_unit: v.units.length(),
        status: sol.status.to_string(),
        message: sol.message.clone(),
        iterations: sol.iterations,
        constraints: constraint_docs(&built, objective_scale, &sol, &ends),
        outputs: output_rows(p, effort.is_some(), &objective, &ends),
        objective,
        kkt_residual: sol.kkt_residual,
        max_violation: sol.max_violation,
        evaluations: sol.evaluations,
        derivative_check: check,
        fit: fit_doc(&built, &sol, &ends),
        history: sol.history.clone(),
        scaled,
        final_flutter,
        feedback,
        gust,
        layout,
        aircraft_toml: crate::vehicle::write::to_toml(
            &ends.vehicle,
            &header(file, v, &variables, &sol),
        ),
        variables,
        checkpoint: None,
    };
    let md = doc.markdown();
    Ok((doc, md))
}

/// The effort wrapper of a `feedback_effort` section and the derivative
/// check at the start point (of the problem that is solved).
fn start_check(built: &Built) -> Result<(Option<EffortProblem>, DerivativeCheck), Error> {
    let p = &built.problem;
    let z0 = p.z0();
    let effort = match built.effort {
        true => Some(
            EffortProblem::new(p.clone())
                .map_err(OptimizeStudyError::analysis(Step::FeedbackEffort))?,
        ),
        false => None,
    };
    let check = match &effort {
        Some(e) => check_derivatives_fd(e, &z0, None),
        None => check_derivatives_fd(p, &z0, None),
    }
    .map_err(OptimizeStudyError::DerivativeCheck)?;
    Ok((effort, check))
}

/// The section's problem by its method through [`minimize_with`]: the
/// design problem (or its effort wrapper) from the scaled start `z0`, or,
/// for `gauss-newton`, its residuals from the physical start.
fn solve(
    built: &Built,
    effort: Option<&EffortProblem>,
    options: RunOptions,
) -> Result<Solution, Error> {
    let p = &built.problem;
    let z0 = p.z0();
    let mut o = built.options();
    o.checkpoint = options.checkpoint;
    let observers = options.observers;
    let sol = match (built.method, effort) {
        (Method::GaussNewton, _) => {
            let targets = built.residuals.iter().map(|r| r.target).collect();
            let sigmas = built.residuals.iter().map(|r| r.sigma).collect();
            let res = DesignResiduals::new(p.clone(), targets, sigmas)
                .map_err(OptimizeStudyError::analysis(Step::Residuals))?;
            minimize_with(Problem::least_squares(&res), &res.x0(), &o, observers)
        }
        (_, Some(e)) => minimize_with(e, &z0, &o, observers),
        (_, None) => minimize_with(p, &z0, &o, observers),
    };
    sol.map_err(OptimizeStudyError::optimizer(Step::Solve))
}

/// Both designs in physical units: variables, outputs, the final vehicle.
struct Ends {
    x0: Vec<f64>,
    x: Vec<f64>,
    start: PhysicalPoint,
    end: PhysicalPoint,
    vehicle: Vehicle<f64>,
}

impl Ends {
    fn of(built: &Built, sol: &Solution) -> Result<Ends, Error> {
        let p = &built.problem;
        let x = match built.method {
            Method::GaussNewton => sol.x.clone(),
            _ => p.to_physical(&sol.x),
        };
        let x0 = p.x0().to_vec();
        let start = p
            .physical(&x0)
            .map_err(OptimizeStudyError::analysis(Step::StartDesign))?;
        let end = p
            .physical(&x)
            .map_err(OptimizeStudyError::analysis(Step::FinalDesign))?;
        let mut design = p.design().clone();
        design
            .set_values(&x)
            .map_err(OptimizeStudyError::analysis(Step::FinalValues))?;
        let vehicle = design.vehicle().clone();
        Ok(Ends {
            x0,
            x,
            start,
            end,
            vehicle,
        })
    }
}

/// The variables in physical units, and scaled (`x / scale`) for the chart.
fn variable_docs(p: &DesignProblem, e: &Ends) -> (Vec<VariableDoc>, (Vec<f64>, Vec<f64>)) {
    let vars = p.design().variables();
    let variables = vars
        .iter()
        .enumerate()
        .map(|(j, var)| VariableDoc {
            name: var.name.clone(),
            initial: e.x0[j],
            value: e.x[j],
            lower: opt(var.lower),
            upper: opt(var.upper),
        })
        .collect();
    let scaled = (
        e.x0.iter().zip(vars).map(|(x, v)| x / v.scale).collect(),
        e.x.iter().zip(vars).map(|(x, v)| x / v.scale).collect(),
    );
    (variables, scaled)
}

fn objective_doc(
    p: &DesignProblem,
    effort: Option<&EffortProblem>,
    sol: &Solution,
    e: &Ends,
) -> ObjectiveDoc {
    match p.objective() {
        _ if effort.is_some() => ObjectiveDoc {
            name: super::feedback::EFFORT.into(),
            initial: effort_value(effort, &e.x0),
            final_value: effort_value(effort, &e.x),
        },
        DesignObjective::DesignChange => ObjectiveDoc {
            name: "design_change".into(),
            initial: e.start.design_change,
            final_value: e.end.design_change,
        },
        DesignObjective::Minimize(o) | DesignObjective::Maximize(o) => ObjectiveDoc {
            name: o.to_string(),
            initial: e.start.objective_output.unwrap_or(f64::NAN),
            final_value: e.end.objective_output.unwrap_or(f64::NAN),
        },
        DesignObjective::Feasibility => ObjectiveDoc {
            name: "sum of squared residuals".into(),
            initial: sol.objective.initial,
            final_value: sol.objective.final_value,
        },
    }
}

/// Output and linear constraints at the end, multipliers in objective
/// units per output unit (none for `gauss-newton`).
fn constraint_docs(
    built: &Built,
    objective_scale: f64,
    sol: &Solution,
    e: &Ends,
) -> Vec<ConstraintDoc> {
    let p = &built.problem;
    let mut constraints = Vec::new();
    if built.method == Method::GaussNewton {
        return constraints;
    }
    let oc = p.output_constraints();
    for (i, c) in oc.iter().enumerate() {
        let r = &sol.constraints[i];
        constraints.push(ConstraintDoc {
            output: c.label(),
            value: e.end.constraints[i],
            lower: opt(c.lower),
            upper: opt(c.upper),
            multiplier: r.multiplier * objective_scale / c.norm(),
            active: r.active,
        });
    }
    for (k, l) in p.linear_constraints().iter().enumerate() {
        let r = &sol.constraints[oc.len() + k];
        let b = crate::optimize::design_problem::bound_norm(l.lower, l.upper);
        constraints.push(ConstraintDoc {
            output: l.label(),
            value: e.end.linear[k],
            lower: opt(l.lower),
            upper: opt(l.upper),
            multiplier: r.multiplier * objective_scale / b,
            active: r.active,
        });
    }
    constraints
}

/// The objective's output (or the effort) and every constrained output,
/// before and after.
fn output_rows(
    p: &DesignProblem,
    effort: bool,
    objective: &ObjectiveDoc,
    e: &Ends,
) -> Vec<OutputRow> {
    let mut outputs = Vec::new();
    if effort {
        outputs.push(OutputRow {
            name: objective.name.clone(),
            initial: objective.initial,
            final_value: objective.final_value,
        });
    } else if let (Some(a), Some(b)) = (e.start.objective_output, e.end.objective_output) {
        outputs.push(OutputRow {
            name: objective.name.clone(),
            initial: a,
            final_value: b,
        });
    }
    for (i, c) in p.output_constraints().iter().enumerate() {
        outputs.push(OutputRow {
            name: c.label(),
            initial: e.start.constraints[i],
            final_value: e.end.constraints[i],
        });
    }
    outputs
}

/// The residuals and statistics of a `gauss-newton` fit.
fn fit_doc(built: &Built, sol: &Solution, e: &Ends) -> Option<FitDoc> {
    let statistics = sol.fit.as_ref()?.statistics.clone();
    let residuals = built
        .residuals
        .iter()
        .enumerate()
        .map(|(i, r)| ResidualDoc {
            output: r.constraint.label(),
            target: r.target,
            sigma: r.sigma,
            initial: e.start.constraints[i],
            final_value: e.end.constraints[i],
            residual: (e.end.constraints[i] - r.target) / r.sigma,
            source: r.source.clone(),
        })
        .collect();
    Some(FitDoc {
        residuals,
        statistics,
    })
}

/// The final design's flutter sweep, when an output needs one (over the
/// first sweep range, rounded to 0.1 kt, in 0.5 kt steps).
fn final_flutter(
    p: &DesignProblem,
    v: &Vehicle<f64>,
    final_v: &Vehicle<f64>,
) -> Result<Option<FlutterDoc>, Error> {
    let range = p
        .output_constraints()
        .iter()
        .filter(|c| c.output.needs_range())
        .find_map(|c| c.range.clone());
    let Some(r) = range else {
        return Ok(None);
    };
    let r = SpeedRange::parse(&r, v.units).map_err(OptimizeStudyError::analysis(Step::Range))?;
    let kt = SpeedUnit::Kt.to_file(v.units);
    Ok(Some(flutter_doc(
        final_v,
        (r.from / kt * 10.0).round() / 10.0,
        (r.to / kt * 10.0).round() / 10.0,
        0.5,
        SpeedUnit::Kt,
        &mut |_, _| {},
    )?))
}

/// The flap layout document when flap edges or chords are variables.
fn layout(built: &Built, final_v: &Vehicle<f64>) -> Result<Option<LayoutDoc>, Error> {
    let p = &built.problem;
    let names: Vec<String> = p
        .design()
        .variables()
        .iter()
        .map(|x| x.name.clone())
        .collect();
    let moving = super::layout::moving_flaps(&names);
    if moving.is_empty() {
        return Ok(None);
    }
    Ok(Some(super::layout::layout_doc(
        &moving,
        built.model,
        p.design().vehicle(),
        final_v,
    )?))
}

/// The header comment of the final aircraft file.
fn header(file: &str, v: &Vehicle<f64>, variables: &[VariableDoc], sol: &Solution) -> String {
    format!(
        "Written by flexdyn {} (`[optimize]` of {file}): the design of {} with the \
         optimized variables\n{}\nStatus: {}, {} iterations.",
        env!("CARGO_PKG_VERSION"),
        v.name,
        variables
            .iter()
            .map(|d| format!("  {} = {} (was {})", d.name, d.value, d.initial))
            .collect::<Vec<_>>()
            .join("\n"),
        sol.status,
        sol.iterations
    )
}

fn effort_value(e: Option<&EffortProblem>, x: &[f64]) -> f64 {
    e.map_or(f64::NAN, |e| e.effort(x).0)
}

/// `true` when the output needs a sweep (used for the final V-g chart).
pub fn is_sweep(o: &Output) -> bool {
    o.needs_range()
}
