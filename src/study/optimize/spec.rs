//! The `[optimize]` section of a study file (issue 13's contract schema,
//! plus `hessian`, `[[optimize.linear]]` and `[[optimize.residuals]]`) and
//! its checks: every error names the file, the field, what was expected
//! and, for names, the nearest valid one.

use super::feedback::EFFORT;
use super::fields::{check_range, field, nearest_hint, output, quantity, speed_at};
use crate::evaluate::Design;
use crate::model::ModelKind;
use crate::optimize::{
    DesignObjective, DesignProblem, HessianMode, LinearConstraint, Options, OutputConstraint,
};
use crate::vehicle::file::Section;
use crate::vehicle::Vehicle;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A number in file units, or text with a unit suffix (`"80kt"`).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Quantity {
    Number(f64),
    Text(String),
}

/// `[optimize]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeSpec {
    /// `rigid`, `elastic` (default) or `sea`: the model the outputs refer to.
    #[serde(default = "elastic")]
    pub model: String,
    /// `sqp` (default), `lbfgs` or `gauss-newton`.
    #[serde(default = "sqp")]
    pub method: String,
    pub max_iterations: Option<u64>,
    pub tolerance: Option<f64>,
    /// `bfgs` (default) or `exact` (SQP only).
    pub hessian: Option<String>,
    #[serde(default)]
    pub variables: Vec<VariableSpec>,
    pub objective: Option<ObjectiveSpec>,
    #[serde(default)]
    pub constraints: Vec<ConstraintSpec>,
    #[serde(default)]
    pub linear: Vec<LinearSpec>,
    #[serde(default)]
    pub residuals: Vec<ResidualSpec>,
    /// `[optimize.suppression]`: the flutter-suppression report of a loop.
    pub suppression: Option<super::feedback::FeedbackSpec>,
    /// `[optimize.gust]`: gust loads of the optimum against the open loop.
    pub gust: Option<super::gust::GustReportSpec>,
}

fn elastic() -> String {
    "elastic".into()
}
fn sqp() -> String {
    "sqp".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    pub param: String,
    /// Start value (default: the aircraft file's value).
    pub start: Option<f64>,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub scale: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    pub minimize: Option<String>,
    pub maximize: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    pub output: String,
    pub range: Option<String>,
    pub lower: Option<Quantity>,
    pub upper: Option<Quantity>,
    pub at: Option<Quantity>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSpec {
    pub terms: BTreeMap<String, f64>,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResidualSpec {
    pub output: String,
    pub target: Quantity,
    /// Standard deviation of the target (output units); default `|target|`.
    pub sigma: Option<f64>,
    pub range: Option<String>,
    pub at: Option<Quantity>,
    /// Free text (e.g. `Table 11`), copied to the report.
    pub source: Option<String>,
}

const VARIABLE_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<VariableSpec>,
    children: &[],
};
const OBJECTIVE_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<ObjectiveSpec>,
    children: &[],
};
const CONSTRAINT_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<ConstraintSpec>,
    children: &[],
};
const LINEAR_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<LinearSpec>,
    children: &[],
};
const RESIDUAL_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<ResidualSpec>,
    children: &[],
};
/// Key schema of `[optimize]` (the study file's unknown-key check).
pub(crate) const OPTIMIZE_KEYS: Section = Section {
    keys: crate::vehicle::file::fields_of::<OptimizeSpec>,
    children: &[
        ("suppression", &super::feedback::FEEDBACK_KEYS),
        ("gust", &super::gust::GUST_KEYS),
        ("variables", &VARIABLE_KEYS),
        ("objective", &OBJECTIVE_KEYS),
        ("constraints", &CONSTRAINT_KEYS),
        ("linear", &LINEAR_KEYS),
        ("residuals", &RESIDUAL_KEYS),
    ],
};

/// The method of an `[optimize]` section: the optimizer's own
/// [`crate::optimize::Method`] (`sqp`, `lbfgs`, `gauss-newton`).
pub use crate::optimize::Method;

/// One least-squares residual `(output - target) / sigma`.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    pub constraint: OutputConstraint,
    pub target: f64,
    pub sigma: f64,
    pub source: Option<String>,
}

/// A checked section, ready to run.
#[derive(Debug, Clone)]
pub struct Built {
    pub method: Method,
    pub model: ModelKind,
    pub max_iterations: u64,
    pub tolerance: Option<f64>,
    pub hessian: HessianMode,
    /// The problem: for `gauss-newton` its constraints are the residual
    /// outputs (targets as both bounds) and its objective is unused.
    pub problem: DesignProblem,
    pub residuals: Vec<Residual>,
    /// `minimize = "feedback_effort"`: the objective is `||K||_F^2`
    /// ([`crate::optimize::EffortProblem`] over `problem`, whose own
    /// objective is then the first constraint's output, unused).
    pub effort: bool,
    /// `[optimize.suppression]`, checked.
    pub feedback: Option<super::feedback::FeedbackPlan>,
    /// `[optimize.gust]`, checked.
    pub gust: Option<crate::study::gust::GustSpec>,
}

impl Built {
    /// The optimizer options of the section (method, iterations,
    /// tolerance, Hessian; no checkpoint).
    pub fn options(&self) -> Options {
        let mut o = Options::new(self.method)
            .with_max_iterations(self.max_iterations)
            .with_hessian(self.hessian);
        o.tolerance = self.tolerance;
        o
    }
}

/// The section's top-level settings, checked.
struct Settings {
    model: ModelKind,
    method: Method,
    hessian: HessianMode,
}

impl OptimizeSpec {
    /// Check the section against `v` and build the problem. `file` names
    /// the study file in errors. The checks run in the order of the
    /// steps below (the first failing one is reported).
    pub fn build(&self, file: &str, v: &Vehicle<f64>) -> Result<Built, crate::Error> {
        let settings = self.settings(file)?;
        let method = settings.method;
        let design = self.design(file, v, method)?;
        let objective = self.objective(file, method)?;
        let mut constraints = self.constraints(file, v, method)?;
        let residuals = self.residuals(file, v, method)?;
        if method == Method::GaussNewton {
            constraints = residuals.iter().map(|r| r.constraint.clone()).collect();
        }
        let linear = self.linear(file)?;
        let effort =
            method != Method::GaussNewton && matches!(objective, DesignObjective::Feasibility);
        let objective = effort_objective(file, method, effort, objective, &constraints)?;
        let feedback = self
            .suppression
            .as_ref()
            .map(|f| f.plan(file, v, &constraints))
            .transpose()?;
        let gust = self.gust.as_ref().map(|g| g.plan(file, v)).transpose()?;
        let problem = problem(
            file,
            &settings,
            design,
            objective,
            constraints,
            linear,
            effort,
        )?;
        Ok(Built {
            method,
            model: settings.model,
            max_iterations: self.max_iterations.unwrap_or(100),
            tolerance: self.tolerance,
            hessian: settings.hessian,
            problem,
            residuals,
            effort,
            feedback,
            gust,
        })
    }

    /// `model`, `method`, `hessian`, `max_iterations`, `tolerance`.
    fn settings(&self, file: &str) -> Result<Settings, crate::Error> {
        let model = self.model.parse::<ModelKind>().map_err(|_| {
            field(
                file,
                "model",
                format!(
                    "unknown model `{}`{}",
                    crate::fmt::printable(&self.model, 40),
                    nearest_hint(&self.model, &["rigid", "elastic", "sea"])
                ),
            )
        })?;
        let method = Method::from_name(&self.method).ok_or_else(|| {
            field(
                file,
                "method",
                format!(
                    "unknown method `{}`{}",
                    crate::fmt::printable(&self.method, 40),
                    nearest_hint(&self.method, &Method::NAMES)
                ),
            )
        })?;
        let hessian = match self.hessian.as_deref() {
            None | Some("bfgs") => HessianMode::Bfgs,
            Some("exact") => HessianMode::Exact,
            Some(other) => {
                return Err(field(
                    file,
                    "hessian",
                    format!(
                        "unknown Hessian `{}`{}",
                        crate::fmt::printable(other, 40),
                        nearest_hint(other, &["bfgs", "exact"])
                    ),
                ))
            }
        };
        if self.hessian.is_some() && method != Method::Sqp {
            return Err(field(
                file,
                "hessian",
                "only the `sqp` method takes a Hessian option",
            ));
        }
        if self.max_iterations == Some(0) {
            return Err(field(file, "max_iterations", "expected at least 1"));
        }
        if let Some(t) = self.tolerance {
            if !(t > 0.0 && t < 1.0) {
                return Err(field(
                    file,
                    "tolerance",
                    format!("expected a number in (0, 1), found {t}"),
                ));
            }
        }
        Ok(Settings {
            model,
            method,
            hessian,
        })
    }

    /// `[[optimize.variables]]`: the design with its variables and start values.
    fn design(&self, file: &str, v: &Vehicle<f64>, method: Method) -> Result<Design, crate::Error> {
        if self.variables.is_empty() {
            return Err(field(
                file,
                "variables",
                "give at least one [[optimize.variables]] with `param` \
                 (a registry name: `flexdyn params FILE`)",
            ));
        }
        let mut design = Design::new(v.clone());
        for (k, var) in self.variables.iter().enumerate() {
            let lower = var.lower.unwrap_or(f64::NEG_INFINITY);
            let upper = var.upper.unwrap_or(f64::INFINITY);
            if method == Method::GaussNewton && (var.lower.is_some() || var.upper.is_some()) {
                return Err(field(
                    file,
                    format!("variables[{k}]"),
                    "`gauss-newton` is unconstrained: remove `lower` and `upper` (or use `sqp`)",
                ));
            }
            if let Some(x) = var.start {
                design
                    .set(&var.param, x)
                    .map_err(|e| field(file, format!("variables[{k}].start"), e.to_string()))?;
            }
            design
                .add(&var.param, lower, upper, var.scale)
                .map_err(|e| field(file, format!("variables[{k}].param"), e.to_string()))?;
            let value = design.variables()[k].value;
            if value < lower || value > upper {
                return Err(field(
                    file,
                    format!("variables[{k}]"),
                    format!(
                        "the start value {} of `{}` is outside [{lower}, {upper}]",
                        crate::fmt::sig(value, 6),
                        var.param
                    ),
                ));
            }
        }
        Ok(design)
    }

    /// `[optimize.objective]` (`Feasibility` stands for `feedback_effort`
    /// outside `gauss-newton`).
    fn objective(&self, file: &str, method: Method) -> Result<DesignObjective, crate::Error> {
        let o = match (method, &self.objective) {
            (Method::GaussNewton, Some(_)) => return Err(field(
                file,
                "objective",
                "`gauss-newton` minimizes the [[optimize.residuals]]: remove [optimize.objective]",
            )),
            (Method::GaussNewton, None) => return Ok(DesignObjective::Feasibility),
            (_, None) => {
                return Err(field(
                    file,
                    "objective",
                    "missing: give [optimize.objective] with `minimize` or `maximize`",
                ))
            }
            (_, Some(o)) => o,
        };
        Ok(match (&o.minimize, &o.maximize) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(field(
                    file,
                    "objective",
                    "give exactly one of `minimize` and `maximize`",
                ))
            }
            (Some(m), None) if m == "design_change" => DesignObjective::DesignChange,
            (Some(m), None) if m == EFFORT => DesignObjective::Feasibility,
            (Some(m), None) => {
                DesignObjective::Minimize(output(file, "objective.minimize".into(), m)?)
            }
            (None, Some(m)) if m == "design_change" || m == EFFORT => {
                return Err(field(
                    file,
                    "objective.maximize",
                    format!("`{m}` can only be minimized"),
                ))
            }
            (None, Some(m)) => {
                DesignObjective::Maximize(output(file, "objective.maximize".into(), m)?)
            }
        })
    }

    /// `[[optimize.constraints]]` (and which methods take constraints).
    fn constraints(
        &self,
        file: &str,
        v: &Vehicle<f64>,
        method: Method,
    ) -> Result<Vec<OutputConstraint>, crate::Error> {
        if method == Method::GaussNewton && !self.constraints.is_empty() {
            return Err(field(
                file,
                "constraints",
                "`gauss-newton` is unconstrained: use `sqp` for constraints",
            ));
        }
        if method != Method::Sqp && !self.linear.is_empty() {
            return Err(field(
                file,
                "linear",
                "linear constraints need the `sqp` method",
            ));
        }
        if method == Method::Lbfgs && !self.constraints.is_empty() {
            return Err(field(
                file,
                "constraints",
                "`lbfgs` is unconstrained: use `sqp` for constraints",
            ));
        }
        let mut constraints = Vec::new();
        for (k, c) in self.constraints.iter().enumerate() {
            let p = |s: &str| format!("constraints[{k}].{s}");
            let o = output(file, p("output"), &c.output)?;
            let bound = |q: &Option<Quantity>, name: &str, inf: f64| {
                q.as_ref()
                    .map(|q| quantity(v, q).map_err(|m| field(file, p(name), m)))
                    .transpose()
                    .map(|b| b.unwrap_or(inf))
            };
            let lower = bound(&c.lower, "lower", f64::NEG_INFINITY)?;
            let upper = bound(&c.upper, "upper", f64::INFINITY)?;
            if c.lower.is_none() && c.upper.is_none() {
                return Err(field(
                    file,
                    format!("constraints[{k}]"),
                    "give `lower`, `upper` or both",
                ));
            }
            if lower > upper {
                return Err(field(
                    file,
                    format!("constraints[{k}]"),
                    format!("expected lower <= upper, found {lower} and {upper}"),
                ));
            }
            let at = speed_at(file, v, p("at"), &c.at)?;
            check_range(file, v, &o, &c.range, p("range"))?;
            constraints.push(OutputConstraint {
                output: o,
                range: c.range.clone(),
                lower,
                upper,
                at,
            });
        }
        Ok(constraints)
    }

    /// `[[optimize.residuals]]` of a `gauss-newton` section (none otherwise).
    fn residuals(
        &self,
        file: &str,
        v: &Vehicle<f64>,
        method: Method,
    ) -> Result<Vec<Residual>, crate::Error> {
        if method != Method::GaussNewton {
            return match self.residuals.is_empty() {
                true => Ok(Vec::new()),
                false => Err(field(
                    file,
                    "residuals",
                    "residuals are fitted by `method = \"gauss-newton\"`",
                )),
            };
        }
        if self.residuals.is_empty() {
            return Err(field(
                file,
                "residuals",
                "`gauss-newton` needs [[optimize.residuals]] (output, target, sigma)",
            ));
        }
        let mut residuals = Vec::new();
        for (k, r) in self.residuals.iter().enumerate() {
            residuals.push(residual(file, v, k, r)?);
        }
        if residuals.len() < self.variables.len() {
            return Err(field(
                file,
                "residuals",
                format!(
                    "{} residuals cannot determine {} parameters",
                    residuals.len(),
                    self.variables.len()
                ),
            ));
        }
        Ok(residuals)
    }

    /// `[[optimize.linear]]`: terms over the design variables.
    fn linear(&self, file: &str) -> Result<Vec<LinearConstraint>, crate::Error> {
        let names: Vec<String> = self.variables.iter().map(|x| x.param.clone()).collect();
        let mut linear = Vec::new();
        for (k, l) in self.linear.iter().enumerate() {
            for name in l.terms.keys() {
                if !names.contains(name) {
                    let valid: Vec<&str> = names.iter().map(String::as_str).collect();
                    return Err(field(
                        file,
                        format!("linear[{k}].terms"),
                        format!(
                            "`{}` is not a design variable{}",
                            crate::fmt::printable(name, 80),
                            nearest_hint(name, &valid)
                        ),
                    ));
                }
            }
            if l.lower.is_none() && l.upper.is_none() {
                return Err(field(
                    file,
                    format!("linear[{k}]"),
                    "give `lower`, `upper` or both",
                ));
            }
            linear.push(LinearConstraint {
                terms: l.terms.iter().map(|(n, a)| (n.clone(), *a)).collect(),
                lower: l.lower.unwrap_or(f64::NEG_INFINITY),
                upper: l.upper.unwrap_or(f64::INFINITY),
            });
        }
        Ok(linear)
    }
}

/// One `[[optimize.residuals]]` entry `k`.
fn residual(
    file: &str,
    v: &Vehicle<f64>,
    k: usize,
    r: &ResidualSpec,
) -> Result<Residual, crate::Error> {
    let p = |s: &str| format!("residuals[{k}].{s}");
    let o = output(file, p("output"), &r.output)?;
    let target = quantity(v, &r.target).map_err(|m| field(file, p("target"), m))?;
    let sigma = r.sigma.unwrap_or(target.abs());
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(field(
            file,
            p("sigma"),
            format!(
                "expected a positive standard deviation, found {sigma} (the default is \
                 |target|, so give `sigma` when the target is 0)"
            ),
        ));
    }
    let at = speed_at(file, v, p("at"), &r.at)?;
    check_range(file, v, &o, &r.range, p("range"))?;
    let constraint = OutputConstraint {
        output: o,
        range: r.range.clone(),
        lower: target,
        upper: target,
        at,
    };
    Ok(Residual {
        constraint,
        target,
        sigma,
        source: r.source.clone(),
    })
}

/// The inner objective of a `feedback_effort` section: the first
/// constraint's output (unused, it shares that evaluation); other
/// objectives pass through.
fn effort_objective(
    file: &str,
    method: Method,
    effort: bool,
    objective: DesignObjective,
    constraints: &[OutputConstraint],
) -> Result<DesignObjective, crate::Error> {
    match (effort, constraints.first()) {
        (false, _) => Ok(objective),
        (true, _) if method != Method::Sqp => Err(field(
            file,
            "objective.minimize",
            "`feedback_effort` is solved by `method = \"sqp\"`",
        )),
        (true, None) => Err(field(
            file,
            "objective.minimize",
            "`feedback_effort` without constraints is minimized by gain 0: give \
             [[optimize.constraints]] (e.g. a `ks_damping` margin over a range)",
        )),
        (true, Some(c)) => Ok(DesignObjective::Minimize(c.output.clone())),
    }
}

/// The design problem, checked: the effort wrapper builds, an exact
/// Hessian exists, and the start design evaluates.
fn problem(
    file: &str,
    settings: &Settings,
    design: Design,
    objective: DesignObjective,
    constraints: Vec<OutputConstraint>,
    linear: Vec<LinearConstraint>,
    effort: bool,
) -> Result<DesignProblem, crate::Error> {
    let problem = DesignProblem::new(design, settings.model, objective, constraints)
        .and_then(|p| p.with_linear(linear))
        .map_err(|e| field(file, "", e.to_string()))?;
    if effort {
        crate::optimize::EffortProblem::new(problem.clone())
            .map_err(|e| field(file, "objective.minimize", e.to_string()))?;
    }
    if settings.hessian == HessianMode::Exact && !problem.has_hessian() {
        return Err(field(
            file,
            "hessian",
            "`exact` needs second derivatives of every output; flutter/divergence crossings, \
             ks_damping and zeros have none: use `bfgs`",
        ));
    }
    // Evaluate once at the start, so that an output that does not exist
    // for this aircraft (a mode name, a crossing out of range) is a
    // field error now, not a failed first iteration.
    problem
        .physical(problem.x0())
        .map_err(|e| field(file, "", format!("at the start design: {e}")))?;
    Ok(problem)
}
