//! Solving an `[optimize]` section and documenting the result: the
//! derivative check at the start point, the solve, physical values of the
//! variables, constraints (with multipliers) and outputs before and after,
//! the fit statistics of a least-squares section, and the final design.

use super::spec::{Built, Method, OptimizeSpec};
use crate::evaluate::{Output, SpeedRange};
use crate::optimize::{
    check_derivatives_fd, least_squares, minimize_lbfgs, minimize_sqp, CheckpointOptions,
    DerivativeCheck, DesignObjective, DesignResiduals, EffortProblem, Evaluations, FitStatistics,
    IterationRecord, LbfgsOptions, LeastSquaresOptions, Solution, SqpObserver, SqpOptions,
    SqpSettings,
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

fn err(what: &str, e: impl std::fmt::Display) -> Error {
    Error::usage(format!("{what}: {e}"))
}

/// Solve the section against `v` (`file` names the study in errors):
/// the document and its Markdown.
pub fn run(
    spec: &OptimizeSpec,
    file: &str,
    v: &Vehicle<f64>,
    options: RunOptions,
) -> Result<(OptimizeDoc, String), Error> {
    let built = spec.build(file, v)?;
    let p = &built.problem;
    let z0 = p.z0();
    let effort = match built.effort {
        true => Some(EffortProblem::new(p.clone()).map_err(|e| err("feedback effort", e))?),
        false => None,
    };
    let check = match &effort {
        Some(e) => check_derivatives_fd(e, &z0, None),
        None => check_derivatives_fd(p, &z0, None),
    }
    .map_err(|e| err("derivative check at the start point", e))?;
    let (sol, fit_stats) = solve(&built, effort.as_ref(), &z0, options)?;
    let objective_scale = effort
        .as_ref()
        .map_or(p.objective_scale(), EffortProblem::scale);
    let x = match built.method {
        Method::GaussNewton => sol.x.clone(),
        _ => p.to_physical(&sol.x),
    };
    let x0 = p.x0().to_vec();
    let start = p
        .physical(&x0)
        .map_err(|e| err("evaluating the start design", e))?;
    let end = p
        .physical(&x)
        .map_err(|e| err("evaluating the final design", e))?;
    let mut design = p.design().clone();
    design
        .set_values(&x)
        .map_err(|e| err("the final design", e))?;
    let final_v = design.vehicle().clone();

    // Variables, objective, constraints in physical units.
    let vars = p.design().variables();
    let variables: Vec<VariableDoc> = vars
        .iter()
        .enumerate()
        .map(|(j, var)| VariableDoc {
            name: var.name.clone(),
            initial: x0[j],
            value: x[j],
            lower: opt(var.lower),
            upper: opt(var.upper),
        })
        .collect();
    let scaled = (
        x0.iter().zip(vars).map(|(x, v)| x / v.scale).collect(),
        x.iter().zip(vars).map(|(x, v)| x / v.scale).collect(),
    );
    let objective = match p.objective() {
        _ if effort.is_some() => ObjectiveDoc {
            name: super::feedback::EFFORT.into(),
            initial: effort_value(effort.as_ref(), &x0),
            final_value: effort_value(effort.as_ref(), &x),
        },
        DesignObjective::DesignChange => ObjectiveDoc {
            name: "design_change".into(),
            initial: start.design_change,
            final_value: end.design_change,
        },
        DesignObjective::Minimize(o) | DesignObjective::Maximize(o) => ObjectiveDoc {
            name: o.to_string(),
            initial: start.objective_output.unwrap_or(f64::NAN),
            final_value: end.objective_output.unwrap_or(f64::NAN),
        },
        DesignObjective::Feasibility => ObjectiveDoc {
            name: "sum of squared residuals".into(),
            initial: sol.objective.initial,
            final_value: sol.objective.final_value,
        },
    };
    let mut constraints = Vec::new();
    if built.method != Method::GaussNewton {
        let oc = p.output_constraints();
        for (i, c) in oc.iter().enumerate() {
            let r = &sol.constraints[i];
            constraints.push(ConstraintDoc {
                output: c.label(),
                value: end.constraints[i],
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
                value: end.linear[k],
                lower: opt(l.lower),
                upper: opt(l.upper),
                multiplier: r.multiplier * objective_scale / b,
                active: r.active,
            });
        }
    }
    let mut outputs = Vec::new();
    if effort.is_some() {
        outputs.push(OutputRow {
            name: objective.name.clone(),
            initial: objective.initial,
            final_value: objective.final_value,
        });
    } else if let (Some(a), Some(b)) = (start.objective_output, end.objective_output) {
        outputs.push(OutputRow {
            name: objective.name.clone(),
            initial: a,
            final_value: b,
        });
    }
    for (i, c) in p.output_constraints().iter().enumerate() {
        outputs.push(OutputRow {
            name: c.label(),
            initial: start.constraints[i],
            final_value: end.constraints[i],
        });
    }
    let fit = fit_stats.map(|statistics| FitDoc {
        residuals: built
            .residuals
            .iter()
            .enumerate()
            .map(|(i, r)| ResidualDoc {
                output: r.constraint.label(),
                target: r.target,
                sigma: r.sigma,
                initial: start.constraints[i],
                final_value: end.constraints[i],
                residual: (end.constraints[i] - r.target) / r.sigma,
                source: r.source.clone(),
            })
            .collect(),
        statistics,
    });

    // The final design's flutter sweep, when an output needs one.
    let range = p
        .output_constraints()
        .iter()
        .filter(|c| c.output.needs_range())
        .find_map(|c| c.range.clone());
    let final_flutter = match range {
        Some(r) => {
            let r = SpeedRange::parse(&r, v.units).map_err(|e| err("range", e))?;
            let kt = SpeedUnit::Kt.to_file(v.units);
            Some(flutter_doc(
                &final_v,
                (r.from / kt * 10.0).round() / 10.0,
                (r.to / kt * 10.0).round() / 10.0,
                0.5,
                SpeedUnit::Kt,
                &mut |_, _| {},
            )?)
        }
        None => None,
    };
    let feedback = match &built.feedback {
        Some(plan) => Some(super::feedback::feedback_doc(
            &built,
            plan,
            p.design().vehicle(),
            &final_v,
        )?),
        None => None,
    };
    let names: Vec<String> = vars.iter().map(|x| x.name.clone()).collect();
    let moving = super::layout::moving_flaps(&names);
    let layout = match moving.is_empty() {
        true => None,
        false => Some(super::layout::layout_doc(
            &moving,
            built.model,
            p.design().vehicle(),
            &final_v,
        )?),
    };
    let header = format!(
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
    );
    let doc = OptimizeDoc {
        method: sol.method.clone(),
        model: built.model.name(),
        speed_unit: v.units.speed(),
        length_unit: v.units.length(),
        status: sol.status.to_string(),
        message: sol.message.clone(),
        iterations: sol.iterations,
        objective,
        variables,
        constraints,
        kkt_residual: sol.kkt_residual,
        max_violation: sol.max_violation,
        evaluations: sol.evaluations,
        derivative_check: check,
        outputs,
        fit,
        history: sol.history.clone(),
        scaled,
        final_flutter,
        feedback,
        layout,
        aircraft_toml: crate::vehicle::write::to_toml(&final_v, &header),
        checkpoint: None,
    };
    let md = doc.markdown();
    Ok((doc, md))
}

fn effort_value(e: Option<&EffortProblem>, x: &[f64]) -> f64 {
    e.map_or(f64::NAN, |e| e.effort(x).0)
}

fn solve(
    built: &Built,
    effort: Option<&EffortProblem>,
    z0: &[f64],
    options: RunOptions,
) -> Result<(Solution, Option<FitStatistics>), Error> {
    let p = &built.problem;
    let opt_err = |e: crate::optimize::OptimizeError| err("optimize", e);
    match built.method {
        Method::Sqp => {
            let mut settings = SqpSettings {
                hessian: built.hessian,
                ..SqpSettings::default()
            };
            if let Some(t) = built.tolerance {
                settings.tolerance = t;
            }
            let o = SqpOptions {
                settings,
                max_iterations: built.max_iterations,
                checkpoint: options.checkpoint,
            };
            let sol = match effort {
                Some(e) => minimize_sqp(e, z0, &o, options.observers),
                None => minimize_sqp(p, z0, &o, options.observers),
            };
            Ok((sol.map_err(opt_err)?, None))
        }
        Method::Lbfgs => {
            let mut o = LbfgsOptions {
                max_iterations: built.max_iterations,
                ..LbfgsOptions::default()
            };
            if let Some(t) = built.tolerance {
                o.tolerance_grad = t;
            }
            Ok((minimize_lbfgs(p, z0, &o).map_err(opt_err)?, None))
        }
        Method::GaussNewton => {
            let targets = built.residuals.iter().map(|r| r.target).collect();
            let sigmas = built.residuals.iter().map(|r| r.sigma).collect();
            let res = DesignResiduals::new(p.clone(), targets, sigmas)
                .map_err(|e| err("residuals", e))?;
            let mut o = LeastSquaresOptions {
                max_iterations: built.max_iterations,
                ..LeastSquaresOptions::default()
            };
            if let Some(t) = built.tolerance {
                o.tolerance = t;
            }
            let s = least_squares(&res, &res.x0(), &o).map_err(opt_err)?;
            Ok((s.solution, Some(s.statistics)))
        }
    }
}

/// `true` when the output needs a sweep (used for the final V-g chart).
pub fn is_sweep(o: &Output) -> bool {
    o.needs_range()
}
