//! Solving an `[optimize]` section and documenting the result: the
//! derivative check at the start point, the solve, physical values of the
//! variables, constraints (with multipliers) and outputs before and after,
//! the fit statistics of a least-squares section, and the final design.

use super::spec::{Built, Method, OptimizeSpec};
use crate::evaluate::{Output, SpeedRange};
use crate::optimize::{
    check_derivatives_fd, least_squares, minimize_lbfgs, minimize_sqp, CheckpointOptions,
    DerivativeCheck, DesignObjective, DesignResiduals, Evaluations, FitStatistics, IterationRecord,
    LbfgsOptions, LeastSquaresOptions, Solution, SqpObserver, SqpOptions, SqpSettings,
};
use crate::study::flutter::{flutter_doc, FlutterDoc, SpeedUnit};
use crate::study::table::Table;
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
    let check = check_derivatives_fd(p, &z0, None)
        .map_err(|e| err("derivative check at the start point", e))?;
    let (sol, fit_stats) = solve(&built, &z0, options)?;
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
                multiplier: r.multiplier * p.objective_scale() / c.norm(),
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
                multiplier: r.multiplier * p.objective_scale() / b,
                active: r.active,
            });
        }
    }
    let mut outputs = Vec::new();
    if let (Some(a), Some(b)) = (start.objective_output, end.objective_output) {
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
        aircraft_toml: crate::vehicle::write::to_toml(&final_v, &header),
        checkpoint: None,
    };
    let md = doc.markdown(&built);
    Ok((doc, md))
}

fn solve(
    built: &Built,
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
            Ok((
                minimize_sqp(p, z0, &o, options.observers).map_err(opt_err)?,
                None,
            ))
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

fn num(x: f64) -> String {
    crate::fmt::sig(x, 6)
}

fn bound(b: Option<f64>) -> String {
    b.map_or("-".into(), num)
}

fn table(header: &[&str], rows: Vec<Vec<String>>) -> String {
    let t = Table {
        header: header.iter().map(|s| s.to_string()).collect(),
        rows,
    };
    format!("{}\n\n", t.to_markdown())
}

impl OptimizeDoc {
    fn markdown(&self, built: &Built) -> String {
        let mut md = format!(
            "## Optimization\n\nMethod: {} on the {} model; {} design variables. \
             Values in the aircraft file's units (speeds in {}).\n\n",
            self.method,
            self.model,
            self.variables.len(),
            self.speed_unit
        );
        let c = &self.derivative_check;
        let bad = c.functions.iter().filter(|f| !agrees(f)).count();
        md.push_str(&format!(
            "Derivative check at the start point (exact derivatives of the evaluation path \
             against central differences, scaled problem): {}.\n\n",
            if bad == 0 {
                format!(
                    "all {} functions agree (relative {FD_AGREEMENT:.0e} or absolute \
                     {FD_ABSOLUTE:.0e})",
                    c.functions.len()
                )
            } else {
                format!(
                    "{bad} of {} functions DISAGREE: see the table",
                    c.functions.len()
                )
            }
        ));
        md.push_str(&table(
            &[
                "Function",
                "Largest relative difference",
                "Absolute",
                "Worst variable",
            ],
            c.functions
                .iter()
                .map(|f| {
                    vec![
                        format!("`{}`", f.name),
                        format!("{:.1e}", f.max_relative_error),
                        format!("{:.1e}", f.max_absolute_error),
                        format!("`{}`", f.worst_variable),
                    ]
                })
                .collect(),
        ));
        md.push_str(&format!(
            "Status: **{}**{} after {} iterations; scaled KKT residual {:.2e}, largest scaled \
             violation {:.1e}; {} value and {} derivative evaluations.\n\n",
            self.status,
            if self.message.is_empty() {
                String::new()
            } else {
                format!(" ({})", self.message)
            },
            self.iterations,
            self.kkt_residual,
            self.max_violation,
            self.evaluations.values,
            self.evaluations.derivatives
        ));
        md.push_str(&format!(
            "Objective `{}`: {} -> {}.\n\n",
            self.objective.name,
            num(self.objective.initial),
            num(self.objective.final_value)
        ));
        md.push_str("### Design variables\n\n");
        md.push_str(&table(
            &["Variable", "Initial", "Final", "Change", "Lower", "Upper"],
            self.variables
                .iter()
                .map(|v| {
                    vec![
                        format!("`{}`", v.name),
                        num(v.initial),
                        num(v.value),
                        if v.initial != 0.0 {
                            format!("{:+.2} %", 100.0 * (v.value - v.initial) / v.initial.abs())
                        } else {
                            num(v.value - v.initial)
                        },
                        bound(v.lower),
                        bound(v.upper),
                    ]
                })
                .collect(),
        ));
        if !self.constraints.is_empty() {
            md.push_str("### Constraints at the optimum\n\n");
            md.push_str(&table(
                &[
                    "Constraint",
                    "Value",
                    "Lower",
                    "Upper",
                    "Multiplier",
                    "Active",
                ],
                self.constraints
                    .iter()
                    .map(|c| {
                        vec![
                            format!("`{}`", c.output),
                            num(c.value),
                            bound(c.lower),
                            bound(c.upper),
                            format!("{:.3e}", c.multiplier),
                            if c.active { "yes" } else { "no" }.into(),
                        ]
                    })
                    .collect(),
            ));
        }
        if !self.outputs.is_empty() && self.fit.is_none() {
            md.push_str("### Outputs, initial and final design\n\n");
            md.push_str(&table(
                &["Output", "Initial", "Final"],
                self.outputs
                    .iter()
                    .map(|o| vec![format!("`{}`", o.name), num(o.initial), num(o.final_value)])
                    .collect(),
            ));
        }
        if let Some(f) = &self.fit {
            md.push_str(&fit_markdown(f, &self.variables));
        }
        if let Some(fl) = &self.final_flutter {
            md.push_str(&format!(
                "### Flutter of the final design\n\nSweep {}-{} kt by 0.5 kt of the final design \
                 (`{}`).\n\n",
                fl.from,
                fl.to,
                super::FINAL_AIRCRAFT
            ));
            md.push_str(&fl.points_table().to_markdown());
            md.push_str("\n\n![V-g of the final design](final_design/v_g.svg)\n\n");
        }
        md.push_str(&format!(
            "History: `optimize_history.csv`. ![convergence](optimize_convergence.svg)\n\n\
             ![design variables](optimize_variables.svg)\n\nFinal design: `{}`.\n\n",
            super::FINAL_AIRCRAFT
        ));
        let _ = built;
        md
    }
}

fn fit_markdown(f: &FitDoc, vars: &[VariableDoc]) -> String {
    let mut md =
        String::from("### Residuals\n\n`(output - target) / sigma` at the fitted design.\n\n");
    md.push_str(&table(
        &[
            "Output", "Target", "Sigma", "Initial", "Fitted", "Residual", "Source",
        ],
        f.residuals
            .iter()
            .map(|r| {
                vec![
                    format!("`{}`", r.output),
                    num(r.target),
                    num(r.sigma),
                    num(r.initial),
                    num(r.final_value),
                    format!("{:+.3}", r.residual),
                    r.source.clone().unwrap_or_default(),
                ]
            })
            .collect(),
    ));
    let s = &f.statistics;
    md.push_str(&format!(
        "Sum of squares {:.4}, {} degrees of freedom, `sigma^2 = r^T r / (m - n)` = {}.\n\n",
        s.sum_of_squares,
        s.degrees_of_freedom,
        s.sigma2.map_or("-".into(), num)
    ));
    match (&s.standard_errors, &s.correlation) {
        (Some(se), Some(corr)) => {
            md.push_str(
                "Fitted values with their linearized standard errors \
                 (`sigma^2 (J^T J)^-1`) and correlations:\n\n",
            );
            let mut header = vec!["Parameter", "Fitted", "Standard error"];
            let names: Vec<String> = (0..vars.len()).map(|j| format!("corr {j}")).collect();
            header.extend(names.iter().map(String::as_str));
            md.push_str(&table(
                &header,
                vars.iter()
                    .enumerate()
                    .map(|(j, v)| {
                        let mut row = vec![format!("{j}: `{}`", v.name), num(v.value), num(se[j])];
                        row.extend(corr[j].iter().map(|c| format!("{c:+.3}")));
                        row
                    })
                    .collect(),
            ));
        }
        _ => md.push_str(&format!("No standard errors: {}.\n\n", s.note)),
    }
    md
}

/// `true` when the output needs a sweep (used for the final V-g chart).
pub fn is_sweep(o: &Output) -> bool {
    o.needs_range()
}
