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
//!   negated for `maximize`.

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
}

impl OutputConstraint {
    /// The normalizing magnitude `b_i` (see the module docs).
    pub fn norm(&self) -> f64 {
        let b = [self.lower, self.upper]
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
    /// Report name: the output, with its range when given.
    pub fn label(&self) -> String {
        match &self.range {
            Some(r) => format!("{} [{r}]", self.output),
            None => self.output.to_string(),
        }
    }
}

/// One evaluation request and where its outputs go: `None` for the
/// objective, `Some(i)` for constraint `i`.
#[derive(Debug, Clone)]
struct Group {
    request: Request,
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
        /// (range, outputs, targets) of one shared evaluation.
        type Pending = (Option<String>, Vec<Output>, Vec<Option<usize>>);
        let mut groups: Vec<Pending> = Vec::new();
        let mut put = |range: Option<String>, o: Output, t: Option<usize>| match groups
            .iter_mut()
            .find(|g| g.0 == range)
        {
            Some(g) => {
                g.1.push(o);
                g.2.push(t);
            }
            None => groups.push((range, vec![o], vec![t])),
        };
        match &objective {
            DesignObjective::DesignChange => {}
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
                put(range.filter(|r| !r.is_empty()), o.clone(), None)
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
            put(c.range.clone(), c.output.clone(), Some(i));
        }
        let mut out = Vec::new();
        for (range, outputs, targets) in groups {
            let mut request = Request::new(model, outputs);
            if let Some(r) = &range {
                request = request.with_range(r, design.vehicle())?;
            }
            out.push(Group { request, targets });
        }
        let mut p = DesignProblem {
            design,
            x0,
            objective,
            objective_scale: 1.0,
            constraints,
            groups: out,
        };
        if !matches!(p.objective, DesignObjective::DesignChange) {
            let f0 = p.physical(&p.x0.clone())?.objective_output.unwrap_or(1.0);
            p.objective_scale = if f0 != 0.0 { f0.abs() } else { 1.0 };
        }
        Ok(p)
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

    fn design_change(&self, x: &[f64]) -> f64 {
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
            let e = evaluate(&d, &req)?;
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
        let m = cons.len();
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
            .collect()
    }
    fn objective_name(&self) -> String {
        match &self.objective {
            DesignObjective::DesignChange => "design_change".into(),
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
}
