//! An [`NlpProblem`] over the evaluation path ([`crate::evaluate`]): the
//! variables are registry parameters (scaled by their `scale`), the
//! objective is the relative design change or an output, the constraints
//! are outputs with bounds. Every value and derivative comes from
//! [`evaluate`]; nothing is differentiated here.
//!
//! Scaling (so that the SQP's tolerances mean the same for every problem):
//! - variable `z_j = x_j / s_j` with `s_j` the variable's scale;
//! - constraint `g_i = y_i / b_i` with `b_i` the largest finite |bound| of
//!   output `i` (1 when both bounds are 0 or infinite);
//! - an output objective is divided by its |initial value| (1 at 0) and
//!   negated for `maximize`;
//! - a linear constraint `l <= sum_j a_j x_j <= u` between variables is
//!   divided by its largest finite |bound| like an output constraint.
//!
//! Multi-point: a constraint with `at` is evaluated with `flight.speed`
//! set to that speed (one model per distinct speed; the other outputs at
//! the aircraft file's speed).
//!
//! Second derivatives ([`NlpProblem::lagrangian_hessian`], the SQP's
//! `hessian = exact`) come from [`evaluate`]'s hyper-dual Hessians when
//! every output used has one ([`Output::has_hessian`]: not crossings, KS
//! or zeros).

use super::problem::{Constraint, Derivatives, EvalError, NlpProblem, Values, Variable};
use crate::analysis::AnalysisError;
use crate::evaluate::{evaluate, Design, Output, Request};
use crate::model::ModelKind;
use nalgebra::DMatrix;

/// What to minimize.
#[derive(Debug, Clone, PartialEq)]
pub enum DesignObjective {
    /// `sum_j ((x_j - x0_j) / x0_j)^2` (x0: the start design).
    DesignChange,
    Minimize(Output),
    Maximize(Output),
    /// No objective (constant 0): constraint satisfaction, or the outputs
    /// of a least-squares fit ([`crate::optimize::DesignResiduals`]).
    Feasibility,
}

/// One output constraint `lower <= output <= upper` (file units; a missing
/// side is infinite), with the speed range of a sweep output.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputConstraint {
    pub output: Output,
    /// Speed range text (`30kt..150kt`) for sweep outputs.
    pub range: Option<String>,
    pub lower: f64,
    pub upper: f64,
    /// Flight speed (file units) to evaluate at; `None`: the file's speed.
    pub at: Option<f64>,
}

/// A linear constraint between design variables, `lower <= sum_j a_j x_j
/// <= upper` in physical units (e.g. ordered, non-overlapping flaps).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearConstraint {
    /// (variable name, coefficient); each name must be a design variable.
    pub terms: Vec<(String, f64)>,
    pub lower: f64,
    pub upper: f64,
}

impl LinearConstraint {
    fn norm(&self) -> f64 {
        bound_norm(self.lower, self.upper)
    }
    /// Report name: `a x + b y` in the variables' names.
    pub fn label(&self) -> String {
        let mut s = String::new();
        for (k, (name, a)) in self.terms.iter().enumerate() {
            let sign = match (k, *a < 0.0) {
                (0, true) => "-".to_string(),
                (0, false) => String::new(),
                (_, true) => " - ".to_string(),
                (_, false) => " + ".to_string(),
            };
            let mag = a.abs();
            let coef = if mag == 1.0 {
                String::new()
            } else {
                format!("{} ", crate::fmt::sig(mag, 6))
            };
            s.push_str(&format!("{sign}{coef}{name}"));
        }
        s
    }
}

/// Largest finite |bound| (1 when both are 0 or infinite): constraint scaling.
pub fn bound_norm(lower: f64, upper: f64) -> f64 {
    let b = [lower, upper]
        .into_iter()
        .filter(|b| b.is_finite())
        .map(f64::abs)
        .fold(0.0, f64::max);
    if b > 0.0 {
        b
    } else {
        1.0
    }
}

impl OutputConstraint {
    /// `lower <= output <= upper` at the file's flight speed, no range.
    pub fn new(output: Output, lower: f64, upper: f64) -> Self {
        OutputConstraint {
            output,
            range: None,
            lower,
            upper,
            at: None,
        }
    }
    /// With a speed range (sweep outputs).
    pub fn with_range(mut self, range: impl Into<String>) -> Self {
        self.range = Some(range.into());
        self
    }
    /// Evaluated at flight speed `speed` (file units).
    pub fn at(mut self, speed: f64) -> Self {
        self.at = Some(speed);
        self
    }
    /// The normalizing magnitude `b_i` (see the module docs).
    pub fn norm(&self) -> f64 {
        bound_norm(self.lower, self.upper)
    }
    /// Report name: the output, with its range and speed when given.
    pub fn label(&self) -> String {
        let mut s = self.output.to_string();
        if let Some(r) = &self.range {
            s.push_str(&format!(" [{r}]"));
        }
        if let Some(v) = self.at {
            s.push_str(&format!(" @ {}", crate::fmt::sig(v, 6)));
        }
        s
    }
}

/// One evaluation request and where its outputs go: `None` for the
/// objective, `Some(i)` for constraint `i`.
#[derive(Debug, Clone)]
struct Group {
    request: Request,
    /// `flight.speed` of this group (None: the file's).
    at: Option<f64>,
    targets: Vec<Option<usize>>,
}

/// The design problem. Build with [`DesignProblem::new`].
#[derive(Debug, Clone)]
pub struct DesignProblem {
    design: Design,
    x0: Vec<f64>,
    objective: DesignObjective,
    objective_scale: f64,
    constraints: Vec<OutputConstraint>,
    linear: Vec<LinearConstraint>,
    /// Dense coefficients of `linear` over the variables (physical units).
    linear_rows: Vec<Vec<f64>>,
    groups: Vec<Group>,
}

/// Evaluated outputs in physical units.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalPoint {
    /// Objective output value (None for `design_change`).
    pub objective_output: Option<f64>,
    pub design_change: f64,
    /// Constraint outputs, file units, in constraint order.
    pub constraints: Vec<f64>,
    /// Linear constraint values, physical units.
    pub linear: Vec<f64>,
}

fn eval_error(e: AnalysisError) -> EvalError {
    match e {
        AnalysisError::NoDerivative { output, reason } => EvalError::DerivativeUnavailable {
            reason: format!("output `{output}`: {reason}"),
        },
        other => EvalError::Failed {
            reason: other.to_string(),
        },
    }
}

impl DesignProblem {
    /// `design` carries the variables (bounds, scales) at their start
    /// values; outputs are of `model`. Outputs with the same range share
    /// one evaluation (one eigendecomposition, one sweep).
    pub fn new(
        design: Design,
        model: ModelKind,
        objective: DesignObjective,
        constraints: Vec<OutputConstraint>,
    ) -> Result<Self, AnalysisError> {
        if design.variables().is_empty() {
            return Err(AnalysisError::InvalidArgument(
                "an optimization needs at least one design variable".into(),
            ));
        }
        let x0 = design.values();
        if matches!(objective, DesignObjective::DesignChange) {
            if let Some(v) = design.variables().iter().find(|v| v.value == 0.0) {
                return Err(AnalysisError::InvalidArgument(format!(
                    "objective `design_change` divides by the initial value, and `{}` is 0",
                    v.name
                )));
            }
        }
        /// (range, speed, outputs, targets) of one shared evaluation.
        type Pending = (Option<String>, Option<f64>, Vec<Output>, Vec<Option<usize>>);
        let mut groups: Vec<Pending> = Vec::new();
        let mut put =
            |range: Option<String>, at: Option<f64>, o: Output, t: Option<usize>| match groups
                .iter_mut()
                .find(|g| g.0 == range && g.1 == at)
            {
                Some(g) => {
                    g.2.push(o);
                    g.3.push(t);
                }
                None => groups.push((range, at, vec![o], vec![t])),
            };
        if constraints.iter().any(|c| c.at.is_some())
            && design.variables().iter().any(|v| v.name == "flight.speed")
        {
            return Err(AnalysisError::InvalidArgument(
                "`flight.speed` is a design variable: constraints cannot also fix it with `at`"
                    .into(),
            ));
        }
        if let Some(c) = constraints
            .iter()
            .find(|c| c.at.is_some_and(|s| !(s.is_finite() && s > 0.0)))
        {
            return Err(AnalysisError::InvalidArgument(format!(
                "constraint `{}`: `at` must be a positive speed",
                c.output
            )));
        }
        match &objective {
            DesignObjective::DesignChange | DesignObjective::Feasibility => {}
            DesignObjective::Minimize(o) | DesignObjective::Maximize(o) => {
                // An objective that needs a sweep shares the first
                // constraint range, if any.
                let range = if o.needs_range() {
                    constraints
                        .iter()
                        .find_map(|c| c.range.clone())
                        .or(Some(String::new()))
                } else {
                    None
                };
                put(range.filter(|r| !r.is_empty()), None, o.clone(), None)
            }
        }
        for (i, c) in constraints.iter().enumerate() {
            if c.lower.is_nan() || c.upper.is_nan() || c.lower > c.upper {
                return Err(AnalysisError::InvalidArgument(format!(
                    "constraint `{}`: expected lower <= upper, found {} and {}",
                    c.output, c.lower, c.upper
                )));
            }
            if !c.lower.is_finite() && !c.upper.is_finite() {
                return Err(AnalysisError::InvalidArgument(format!(
                    "constraint `{}`: give `lower`, `upper` or both",
                    c.output
                )));
            }
            put(c.range.clone(), c.at, c.output.clone(), Some(i));
        }
        let mut out = Vec::new();
        for (range, at, outputs, targets) in groups {
            let mut request = Request::new(model, outputs);
            if let Some(r) = &range {
                request = request.with_range(r, design.vehicle())?;
            }
            out.push(Group {
                request,
                at,
                targets,
            });
        }
        let mut p = DesignProblem {
            design,
            x0,
            objective,
            objective_scale: 1.0,
            constraints,
            linear: Vec::new(),
            linear_rows: Vec::new(),
            groups: out,
        };
        if !matches!(
            p.objective,
            DesignObjective::DesignChange | DesignObjective::Feasibility
        ) {
            let f0 = p.physical(&p.x0.clone())?.objective_output.unwrap_or(1.0);
            p.objective_scale = if f0 != 0.0 { f0.abs() } else { 1.0 };
        }
        Ok(p)
    }

    /// Add linear constraints between design variables (after the output
    /// constraints in the problem's constraint order).
    pub fn with_linear(mut self, linear: Vec<LinearConstraint>) -> Result<Self, AnalysisError> {
        let names = self.design.names();
        for l in &linear {
            let label = l.label();
            if l.terms.is_empty() {
                return Err(AnalysisError::InvalidArgument(
                    "a linear constraint needs at least one term".into(),
                ));
            }
            if l.lower.is_nan() || l.upper.is_nan() || l.lower > l.upper {
                return Err(AnalysisError::InvalidArgument(format!(
                    "linear constraint `{label}`: expected lower <= upper, found {} and {}",
                    l.lower, l.upper
                )));
            }
            if !l.lower.is_finite() && !l.upper.is_finite() {
                return Err(AnalysisError::InvalidArgument(format!(
                    "linear constraint `{label}`: give `lower`, `upper` or both"
                )));
            }
            let mut row = vec![0.0; names.len()];
            for (name, a) in &l.terms {
                if !a.is_finite() {
                    return Err(AnalysisError::InvalidArgument(format!(
                        "linear constraint `{label}`: coefficient of `{name}` is not finite"
                    )));
                }
                let j = names.iter().position(|n| n == name).ok_or_else(|| {
                    AnalysisError::UnknownName {
                        what: "design variable",
                        name: name.clone(),
                        expected: format!("one of the design variables: {}", names.join(", ")),
                    }
                })?;
                row[j] += a;
            }
            self.linear_rows.push(row);
        }
        self.linear = linear;
        Ok(self)
    }

    pub fn linear_constraints(&self) -> &[LinearConstraint] {
        &self.linear
    }

    /// The value of linear constraint `i` at physical `x`.
    pub fn linear_value(&self, i: usize, x: &[f64]) -> f64 {
        self.linear_rows[i].iter().zip(x).map(|(a, x)| a * x).sum()
    }

    /// The start design in physical units.
    pub fn x0(&self) -> &[f64] {
        &self.x0
    }

    /// The start point of the scaled problem.
    pub fn z0(&self) -> Vec<f64> {
        self.to_physical_inverse(&self.x0)
    }

    /// Scaled -> physical variables.
    pub fn to_physical(&self, z: &[f64]) -> Vec<f64> {
        z.iter()
            .zip(self.design.variables())
            .map(|(z, v)| z * v.scale)
            .collect()
    }

    fn to_physical_inverse(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.design.variables())
            .map(|(x, v)| x / v.scale)
            .collect()
    }

    pub fn design(&self) -> &Design {
        &self.design
    }

    pub fn output_constraints(&self) -> &[OutputConstraint] {
        &self.constraints
    }

    /// The objective's normalizing magnitude (|initial output value|; 1 for
    /// `design_change`): scaled multipliers times this over a constraint's
    /// [`OutputConstraint::norm`] are in objective units per output unit.
    pub fn objective_scale(&self) -> f64 {
        self.objective_scale
    }

    pub fn objective(&self) -> &DesignObjective {
        &self.objective
    }

    /// Constraint outputs (file units) at physical `x`, with their
    /// gradients with respect to physical `x` when `jac`.
    #[allow(clippy::type_complexity)]
    pub fn constraint_outputs(
        &self,
        x: &[f64],
        jac: bool,
    ) -> Result<Vec<(f64, Vec<f64>)>, AnalysisError> {
        self.run(x, jac).map(|r| r.1)
    }

    fn design_change(&self, x: &[f64]) -> f64 {
        if self.objective == DesignObjective::Feasibility {
            return 0.0;
        }
        x.iter()
            .zip(&self.x0)
            .map(|(x, x0)| ((x - x0) / x0).powi(2))
            .sum()
    }

    /// Runs every request at physical `x`; returns (objective output,
    /// constraint outputs) with gradients w.r.t. physical `x` when `jac`.
    #[allow(clippy::type_complexity)]
    fn run(
        &self,
        x: &[f64],
        jac: bool,
    ) -> Result<(Option<(f64, Vec<f64>)>, Vec<(f64, Vec<f64>)>), AnalysisError> {
        let mut d = self.design.clone();
        d.set_values(x)?;
        let mut obj = None;
        let mut cons = vec![(0.0, Vec::new()); self.constraints.len()];
        for g in &self.groups {
            let req = if jac {
                g.request.clone().jacobian()
            } else {
                g.request.clone()
            };
            let e = match g.at {
                None => evaluate(&d, &req)?,
                Some(speed) => {
                    let mut da = d.clone();
                    da.set("flight.speed", speed)?;
                    evaluate(&da, &req)?
                }
            };
            for (k, t) in g.targets.iter().enumerate() {
                let r = e.result(k)?;
                let val = (r.value, r.gradient.clone());
                match t {
                    None => obj = Some(val),
                    Some(i) => cons[*i] = val,
                }
            }
        }
        Ok((obj, cons))
    }

    /// Objective output, design change and constraint outputs at physical
    /// `x` (values only; file units).
    pub fn physical(&self, x: &[f64]) -> Result<PhysicalPoint, AnalysisError> {
        let (obj, cons) = self.run(x, false)?;
        Ok(PhysicalPoint {
            objective_output: obj.map(|o| o.0),
            design_change: self.design_change(x),
            constraints: cons.into_iter().map(|c| c.0).collect(),
            linear: (0..self.linear.len())
                .map(|i| self.linear_value(i, x))
                .collect(),
        })
    }

    fn sign(&self) -> f64 {
        match self.objective {
            DesignObjective::Maximize(_) => -1.0,
            _ => 1.0,
        }
    }

    fn scaled(&self, z: &[f64], jac: bool) -> Result<Derivatives, EvalError> {
        let x = self.to_physical(z);
        let (obj, cons) = self.run(&x, jac).map_err(eval_error)?;
        let scales: Vec<f64> = self.design.variables().iter().map(|v| v.scale).collect();
        let n = x.len();
        let (objective, gradient) = match obj {
            None if self.objective == DesignObjective::Feasibility => (0.0, vec![0.0; n]),
            None => {
                // d/dz_j ((x_j - x0_j)/x0_j)^2 = 2 (x_j - x0_j)/x0_j^2 * s_j
                let g = (0..n)
                    .map(|j| 2.0 * (x[j] - self.x0[j]) / self.x0[j].powi(2) * scales[j])
                    .collect();
                (self.design_change(&x), g)
            }
            Some((f, g)) => {
                let k = self.sign() / self.objective_scale;
                let grad = if jac {
                    g.iter().zip(&scales).map(|(g, s)| k * g * s).collect()
                } else {
                    Vec::new()
                };
                (k * f, grad)
            }
        };
        let m = cons.len() + self.linear.len();
        let mut jacobian = DMatrix::zeros(m, if jac { n } else { 0 });
        let mut values = Vec::with_capacity(m);
        for (i, (c, (y, g))) in self.constraints.iter().zip(cons).enumerate() {
            let b = c.norm();
            values.push(y / b);
            if jac {
                for j in 0..n {
                    jacobian[(i, j)] = g.get(j).copied().unwrap_or(0.0) * scales[j] / b;
                }
            }
        }
        let m0 = self.constraints.len();
        for (i, l) in self.linear.iter().enumerate() {
            let b = l.norm();
            values.push(self.linear_value(i, &x) / b);
            if jac {
                for j in 0..n {
                    jacobian[(m0 + i, j)] = self.linear_rows[i][j] * scales[j] / b;
                }
            }
        }
        Ok(Derivatives {
            values: Values {
                objective,
                constraints: values,
            },
            gradient,
            jacobian,
        })
    }
}

impl NlpProblem for DesignProblem {
    fn variables(&self) -> Vec<Variable> {
        self.design
            .variables()
            .iter()
            .map(|v| Variable::new(v.name.clone(), v.lower / v.scale, v.upper / v.scale))
            .collect()
    }
    fn constraints(&self) -> Vec<Constraint> {
        self.constraints
            .iter()
            .map(|c| {
                let b = c.norm();
                Constraint::new(c.label(), c.lower / b, c.upper / b)
            })
            .chain(self.linear.iter().map(|l| {
                let b = l.norm();
                Constraint::new(l.label(), l.lower / b, l.upper / b)
            }))
            .collect()
    }
    fn objective_name(&self) -> String {
        match &self.objective {
            DesignObjective::DesignChange => "design_change".into(),
            DesignObjective::Feasibility => "feasibility".into(),
            DesignObjective::Minimize(o) => format!("minimize {o}"),
            DesignObjective::Maximize(o) => format!("maximize {o}"),
        }
    }
    fn values(&self, z: &[f64]) -> Result<Values, EvalError> {
        self.scaled(z, false).map(|d| d.values)
    }
    fn derivatives(&self, z: &[f64]) -> Result<Derivatives, EvalError> {
        self.scaled(z, true)
    }
    fn lagrangian_hessian(
        &self,
        z: &[f64],
        sigma: f64,
        lambda: &[f64],
    ) -> Result<Option<DMatrix<f64>>, EvalError> {
        self.scaled_hessian(z, sigma, lambda)
    }
}

impl DesignProblem {
    /// Whether every output has second derivatives (`hessian = exact`).
    pub fn has_hessian(&self) -> bool {
        self.groups
            .iter()
            .all(|g| g.request.outputs.iter().all(Output::has_hessian))
    }

    /// `sigma f + sum_i lambda_i c_i` differentiated twice in the scaled
    /// variables: `d2/dz_j dz_k = s_j s_k d2/dx_j dx_k`. Linear constraints
    /// contribute nothing.
    fn scaled_hessian(
        &self,
        z: &[f64],
        sigma: f64,
        lambda: &[f64],
    ) -> Result<Option<DMatrix<f64>>, EvalError> {
        if !self.has_hessian() {
            return Ok(None);
        }
        let x = self.to_physical(z);
        let scales: Vec<f64> = self.design.variables().iter().map(|v| v.scale).collect();
        let n = x.len();
        let mut d = self.design.clone();
        d.set_values(&x).map_err(eval_error)?;
        // physical Hessian of the Lagrangian
        let mut h = DMatrix::<f64>::zeros(n, n);
        if matches!(self.objective, DesignObjective::DesignChange) {
            for j in 0..n {
                h[(j, j)] += sigma * 2.0 / self.x0[j].powi(2);
            }
        }
        for g in &self.groups {
            let req = g.request.clone().hessian();
            let e = match g.at {
                None => evaluate(&d, &req),
                Some(speed) => {
                    let mut da = d.clone();
                    da.set("flight.speed", speed).map_err(eval_error)?;
                    evaluate(&da, &req)
                }
            }
            .map_err(eval_error)?;
            for (k, t) in g.targets.iter().enumerate() {
                let r = e.result(k).map_err(eval_error)?;
                let Some(hk) = &r.hessian else {
                    return Err(EvalError::DerivativeUnavailable {
                        reason: format!("output `{}` has no second derivatives here", e.outputs[k]),
                    });
                };
                let w = match t {
                    None => sigma * self.sign() / self.objective_scale,
                    Some(i) => lambda.get(*i).copied().unwrap_or(0.0) / self.constraints[*i].norm(),
                };
                h += hk * w;
            }
        }
        for j in 0..n {
            for k in 0..n {
                h[(j, k)] *= scales[j] * scales[k];
            }
        }
        Ok(Some(h))
    }
}
