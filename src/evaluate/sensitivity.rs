//! Sensitivity reports on the evaluation path: exact Jacobians of named
//! outputs with respect to registry parameters, ranked by normalized
//! sensitivity `(p / y) dy/dp`, for the CLI `sensitivity`, study sections
//! and the flutter report.

use super::output::{CrossingQuantity, Output};
use super::plan::{Base, Plan};
use super::{evaluate, evaluate_plans, Derivatives, Design, Request, SpeedRange};
use crate::analysis::flutter::InstabilityPoint;
use crate::analysis::AnalysisError;
use crate::model::ModelKind;
use crate::vehicle::Vehicle;
use nalgebra::DMatrix;
use serde::Serialize;

/// Values and exact Jacobian of named outputs with respect to named parameters.
#[derive(Debug, Clone)]
pub struct Jacobian {
    pub outputs: Vec<String>,
    pub params: Vec<String>,
    /// Parameter values.
    pub param_values: Vec<f64>,
    /// Output values.
    pub values: Vec<f64>,
    /// `d output_i / d param_j`.
    pub jac: DMatrix<f64>,
}

/// One parameter's effect on one output.
#[derive(Debug, Clone, Serialize)]
pub struct SensitivityEntry {
    pub param: String,
    /// Parameter value.
    pub value: f64,
    /// `dy/dp`.
    pub derivative: f64,
    /// `(p / y) dy/dp`: the relative change of y per relative change of p
    /// (0 when y = 0).
    pub normalized: f64,
}

/// All parameters' effects on one output, largest `|normalized|` first
/// (then largest `|derivative|`).
#[derive(Debug, Clone, Serialize)]
pub struct OutputSensitivity {
    pub name: String,
    pub value: f64,
    pub sensitivities: Vec<SensitivityEntry>,
}

/// Rank one output's gradient.
pub fn rank(
    name: &str,
    value: f64,
    params: &[String],
    param_values: &[f64],
    gradient: &[f64],
) -> OutputSensitivity {
    let mut s: Vec<SensitivityEntry> = params
        .iter()
        .zip(param_values)
        .zip(gradient)
        .map(|((p, &pv), &d)| SensitivityEntry {
            param: p.clone(),
            value: pv,
            derivative: d,
            normalized: if value != 0.0 { pv / value * d } else { 0.0 },
        })
        .collect();
    s.sort_by(|a, b| {
        b.normalized
            .abs()
            .total_cmp(&a.normalized.abs())
            .then(b.derivative.abs().total_cmp(&a.derivative.abs()))
    });
    OutputSensitivity {
        name: name.to_string(),
        value,
        sensitivities: s,
    }
}

impl Jacobian {
    /// Per output, the parameters sorted by the size of their normalized
    /// sensitivity.
    pub fn ranked(&self) -> Vec<OutputSensitivity> {
        (0..self.outputs.len())
            .map(|i| {
                let g: Vec<f64> = self.jac.row(i).iter().copied().collect();
                rank(
                    &self.outputs[i],
                    self.values[i],
                    &self.params,
                    &self.param_values,
                    &g,
                )
            })
            .collect()
    }
}

/// The design of a parameter list (all registry parameters when `None`).
fn design(v: &Vehicle<f64>, params: Option<&[String]>) -> Result<Design, AnalysisError> {
    match params {
        None => Ok(Design::all_parameters(v.clone())),
        Some(list) => Design::with_variables(v.clone(), list),
    }
}

/// Exact Jacobian of `outputs` (strings in the [`Output`] syntax) with
/// respect to `params` (all registry parameters when `None`) for one model;
/// `range` for sweep outputs. The first failing output is the error.
///
/// ```
/// use flexdyn::evaluate::sensitivity::jacobian;
/// use flexdyn::model::ModelKind;
/// let v = flexdyn::load("studies/maewing1.toml")?;
/// let j = jacobian(&v, ModelKind::Elastic, &["short_period.zeta".into()], Some(&["mass.iyy".into()]))?;
/// // d zeta / d Iyy agrees with a central difference of two f64 analyses
/// let zeta = |iyy: f64| -> f64 {
///     let m = flexdyn::model::assemble(&v.with_param("mass.iyy", iyy).unwrap(), ModelKind::Elastic).unwrap();
///     flexdyn::analysis::modes(&m).unwrap().pole("short_period").unwrap().zeta
/// };
/// let h = 1e-4;
/// let fd = (zeta(0.3983 + h) - zeta(0.3983 - h)) / (2.0 * h);
/// assert!((j.jac[(0, 0)] - fd).abs() < 1e-5 * fd.abs());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn jacobian(
    v: &Vehicle<f64>,
    kind: ModelKind,
    outputs: &[String],
    params: Option<&[String]>,
) -> Result<Jacobian, AnalysisError> {
    jacobian_with(v, kind, outputs, params, None)
}

/// [`jacobian`] with a speed range for sweep outputs (`flutter.speed`,
/// `ks_damping`, ...).
pub fn jacobian_with(
    v: &Vehicle<f64>,
    kind: ModelKind,
    outputs: &[String],
    params: Option<&[String]>,
    range: Option<&SpeedRange>,
) -> Result<Jacobian, AnalysisError> {
    let outs = outputs
        .iter()
        .map(|s| s.parse())
        .collect::<Result<Vec<Output>, _>>()?;
    let d = design(v, params)?;
    let mut req = Request::new(kind, outs).jacobian();
    req.range = range.cloned();
    let e = evaluate(&d, &req)?;
    Ok(Jacobian {
        outputs: outputs.to_vec(),
        params: e.variables.clone(),
        param_values: e.variable_values.clone(),
        values: e.values()?,
        jac: e.jacobian()?,
    })
}

/// Exact Hessians `d2 y / dp_j dp_k` of `outputs` w.r.t. `params`, one
/// matrix per output (bordered-system lifts with two passes, `HyperDual64`
/// per pair: `p (p + 1) / 2` evaluations, so pick the parameters).
/// Outputs without second derivatives (crossings, KS, zeros) are an error.
///
/// ```
/// use flexdyn::evaluate::sensitivity::{hessian, jacobian};
/// use flexdyn::model::ModelKind;
/// let v = flexdyn::load("studies/maewing1.toml")?;
/// let out = vec!["aeroelastic_1.zeta".to_string()];
/// let ps = vec!["flight.speed".to_string(), "modes[0].frequency_hz".to_string()];
/// let h = hessian(&v, ModelKind::Elastic, &out, &ps)?;
/// assert_eq!(h[0].shape(), (2, 2));
/// assert_eq!(h[0][(0, 1)], h[0][(1, 0)]); // symmetric
/// // d2 zeta / dV2 agrees with a difference of exact gradients
/// let g = |s: f64| jacobian(&v.with_param("flight.speed", s).unwrap(), ModelKind::Elastic, &out, Some(&ps[..1])).unwrap().jac[(0, 0)];
/// let fd = (g(85.3 + 0.01) - g(85.3 - 0.01)) / 0.02;
/// assert!((h[0][(0, 0)] - fd).abs() < 1e-6 * fd.abs());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn hessian(
    v: &Vehicle<f64>,
    kind: ModelKind,
    outputs: &[String],
    params: &[String],
) -> Result<Vec<DMatrix<f64>>, AnalysisError> {
    let outs = outputs
        .iter()
        .map(|s| s.parse())
        .collect::<Result<Vec<Output>, _>>()?;
    let d = Design::with_variables(v.clone(), params)?;
    let e = evaluate(&d, &Request::new(kind, outs).hessian())?;
    (0..outputs.len())
        .map(|i| {
            e.result(i)?
                .hessian
                .clone()
                .ok_or_else(|| AnalysisError::NoDerivative {
                    output: outputs[i].clone(),
                    reason: "second derivatives are not available for this output".into(),
                })
        })
        .collect()
}

/// Gradient of one crossing (speed and frequency) with respect to every
/// registry parameter ([`Vehicle::params`] order).
#[derive(Debug, Clone, Serialize)]
pub struct PointGradient {
    pub names: Vec<String>,
    /// `dV*/dp`, speed unit per parameter unit.
    pub speed: Vec<f64>,
    /// `df*/dp`, Hz per parameter unit.
    pub frequency_hz: Vec<f64>,
}

/// Exact first derivatives of a given crossing (of a sweep of `v`) with
/// respect to all registry parameters, on the evaluation path (implicit
/// function theorem, [`crate::analysis::flutter::lift_point`]), all at once
/// by one reverse pass over the assembly ([`crate::model::adjoint`]; forward
/// dual blocks for vehicles with feedback loops or geometry-derived tables).
pub fn point_gradient(
    v: &Vehicle<f64>,
    kind: ModelKind,
    point: &InstabilityPoint,
) -> Result<PointGradient, AnalysisError> {
    point_gradient_with(v, kind, point, Derivatives::Jacobian)
}

/// [`point_gradient`] with the derivative method: `Jacobian` (reverse pass
/// where it applies), `ForwardJacobian` (forward dual blocks only, the
/// reference), or `None` (the f64 point evaluation alone: empty gradients).
pub fn point_gradient_with(
    v: &Vehicle<f64>,
    kind: ModelKind,
    point: &InstabilityPoint,
    derivatives: Derivatives,
) -> Result<PointGradient, AnalysisError> {
    let d = Design::all_parameters(v.clone());
    let base = Base::new(v, kind, &[], None, None)?;
    let plan = |quantity| {
        Ok(Plan::Crossing {
            point: Box::new(point.clone()),
            quantity,
        })
    };
    let plans = [
        plan(CrossingQuantity::Speed),
        plan(CrossingQuantity::FrequencyHz),
    ];
    let outs: Vec<Output> = ["flutter.speed", "flutter.frequency_hz"]
        .iter()
        .map(|s| s.parse())
        .collect::<Result<_, _>>()?;
    let e = evaluate_plans(&d, &base, &outs, &plans, derivatives);
    Ok(PointGradient {
        names: e.variables.clone(),
        speed: e.result(0)?.gradient.clone(),
        frequency_hz: e.result(1)?.gradient.clone(),
    })
}
