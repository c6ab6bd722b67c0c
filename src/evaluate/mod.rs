//! The evaluation path: one way to ask "these design variables, these
//! outputs: give me values and exact derivatives". The CLI `sensitivity`,
//! the study sections, the optimizer and the server all call [`evaluate`].
//!
//! ```
//! use flexdyn::evaluate::{evaluate, Design, Output, Request};
//! use flexdyn::model::ModelKind;
//! let v = flexdyn::load("studies/maewing1.toml")?;
//! let design = Design::with_variables(v, &["mass.iyy", "modes[0].frequency_hz"])?;
//! let outputs = Output::parse_list("short_period.zeta, flutter.speed")?;
//! let req = Request::new(ModelKind::Elastic, outputs).with_range("30kt..150kt", design.vehicle())?;
//! let e = evaluate(&design, &req.jacobian())?;
//! let bff = e.value(1)?; // body-freedom flutter, ft/s (paper Table 7: 63 kt)
//! assert!((bff / 1.68781 - 64.06).abs() < 0.05);
//! assert_eq!(e.jacobian()?.shape(), (2, 2));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! How: [`plan`] does the shared f64 work once (one assembly, one
//! eigendecomposition, at most one sweep) and resolves each output to a
//! plan with its checks (unknown names, repeated eigenvalues, no crossing
//! in range: typed per-output errors); [`compute`] evaluates the plans on
//! the vehicle lifted to stack vector duals (`DualSVec64<16>`, 16 variables
//! per block), with the first-order formula for eigenvalues
//! ([`crate::linalg::FirstOrder`]), the bordered-system lift for
//! eigenvectors (residues), the implicit function theorem for crossings.
//! Variables that cannot reach `A` are not seeded when every output
//! depends on `A` alone. Second derivatives pair variables in
//! `HyperDual64` with two-pass lifts.

pub mod adjoint;
mod adjoint_ks;
mod adjoint_residue;
mod adjoint_turbulence;
pub mod compute;
pub mod design;
pub mod flap;
pub mod output;
pub mod plan;
pub mod range;
pub mod sensitivity;

pub use design::{Design, Variable};
pub use output::{
    split_top_level, CrossingKind, CrossingQuantity, KsSpec, MatrixName, Need, Output,
};
pub use range::{parse_speed, SpeedRange};

use crate::analysis::AnalysisError;
use crate::model::ModelKind;
use crate::vehicle::Vehicle;
use compute::{compute, Lifted, Order};
use nalgebra::{Const, DMatrix, U1};
use num_dual::{DualSVec64, HyperDual64};
use plan::{Base, Plan};
use serde::Serialize;

/// Which derivatives to compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Derivatives {
    /// Values only.
    None,
    /// Values and the Jacobian with respect to every design variable.
    Jacobian,
    /// Also second derivatives, where they exist.
    Hessian,
    /// The Jacobian by forward dual blocks only, without the reverse pass
    /// of [`adjoint`] (the reference it is tested and benchmarked against).
    ForwardJacobian,
    /// The Jacobian by the reverse pass of [`adjoint`] wherever it applies,
    /// whatever the size (`Jacobian` takes the forward blocks instead when
    /// they are cheaper: `prefer_reverse`).
    ReverseJacobian,
}

/// What to evaluate: a model, outputs, an optional speed range for sweep
/// outputs.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Request {
    pub model: ModelKind,
    pub outputs: Vec<Output>,
    pub range: Option<SpeedRange>,
    /// Sweep step for crossing outputs (file speed unit; default 0.5 kt).
    pub step: Option<f64>,
    pub derivatives: Derivatives,
}

impl Request {
    /// Values of `outputs` of one model.
    pub fn new(model: ModelKind, outputs: Vec<Output>) -> Self {
        Request {
            model,
            outputs,
            range: None,
            step: None,
            derivatives: Derivatives::None,
        }
    }
    /// With a speed range written as `30kt..150kt` (units of `v`'s file).
    pub fn with_range(mut self, text: &str, v: &Vehicle<f64>) -> Result<Self, AnalysisError> {
        self.range = Some(SpeedRange::parse(text, v.units)?);
        Ok(self)
    }
    /// With the Jacobian.
    pub fn jacobian(mut self) -> Self {
        self.derivatives = Derivatives::Jacobian;
        self
    }
    /// With the Jacobian by forward dual blocks only
    /// ([`Derivatives::ForwardJacobian`]).
    pub fn forward_jacobian(mut self) -> Self {
        self.derivatives = Derivatives::ForwardJacobian;
        self
    }
    /// With the Jacobian by the reverse pass wherever it applies
    /// ([`Derivatives::ReverseJacobian`]).
    pub fn reverse_jacobian(mut self) -> Self {
        self.derivatives = Derivatives::ReverseJacobian;
        self
    }
    /// With the Jacobian and Hessians.
    pub fn hessian(mut self) -> Self {
        self.derivatives = Derivatives::Hessian;
        self
    }
    /// The number of grid speeds of the flutter sweep this request runs on
    /// `v` (one sweep for all its crossing outputs), or `None` when it runs
    /// none (no crossing output, no range) or the sweep refuses the range
    /// itself (the evaluation reports that).
    pub fn sweep_speeds(&self, v: &Vehicle<f64>) -> Option<usize> {
        let range = self.range.as_ref()?;
        if !self
            .outputs
            .iter()
            .any(|o| matches!(o, Output::Crossing { .. } | Output::Reversal { .. }))
        {
            return None;
        }
        plan::sweep_options(v, range, self.step).grid_len().ok()
    }
}

/// One output's value and derivatives.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct OutputValue {
    pub value: f64,
    /// `d value / d variable`, in design-variable order (empty without
    /// derivatives).
    pub gradient: Vec<f64>,
    /// Second derivatives, where they exist and were asked for.
    pub hessian: Option<DMatrix<f64>>,
}

/// The result of [`evaluate`]: one entry per requested output, each a value
/// or a typed reason, plus the flight condition and the variables.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Evaluation {
    pub model: ModelKind,
    /// Flight speed and density of the model (file units).
    pub speed: f64,
    pub density: f64,
    pub variables: Vec<String>,
    pub variable_values: Vec<f64>,
    pub outputs: Vec<Output>,
    pub results: Vec<Result<OutputValue, AnalysisError>>,
}

impl Evaluation {
    /// Value of output `i` (its error if it failed).
    pub fn value(&self, i: usize) -> Result<f64, AnalysisError> {
        self.result(i).map(|r| r.value)
    }

    /// Output `i`'s result.
    pub fn result(&self, i: usize) -> Result<&OutputValue, AnalysisError> {
        match self.results.get(i) {
            Some(Ok(r)) => Ok(r),
            Some(Err(e)) => Err(e.clone()),
            None => Err(AnalysisError::InvalidArgument(format!(
                "no output number {i} (of {})",
                self.results.len()
            ))),
        }
    }

    /// All values, or the first output's error.
    pub fn values(&self) -> Result<Vec<f64>, AnalysisError> {
        (0..self.results.len()).map(|i| self.value(i)).collect()
    }

    /// The Jacobian (rows: outputs, columns: variables), or the first
    /// output's error.
    pub fn jacobian(&self) -> Result<DMatrix<f64>, AnalysisError> {
        let nv = self.variables.len();
        let mut j = DMatrix::zeros(self.results.len(), nv);
        for i in 0..self.results.len() {
            let g = &self.result(i)?.gradient;
            if g.len() == nv {
                j.row_mut(i).copy_from_slice(g);
            }
        }
        Ok(j)
    }
}

/// Parameters per forward-mode block (measured on the mAEWing2 elastic
/// model in session 2: 8 to 32 cost the same per parameter; 16 keeps the
/// remainder block of short lists cheap).
const BLOCK: usize = 16;

/// Evaluate `req` at `design`: values, and exact derivatives with respect
/// to every design variable as requested. Per-output failures (unknown
/// names, repeated eigenvalues, no crossing in range) are entries of
/// [`Evaluation::results`]; the outer error is for a design whose model
/// cannot be built or decomposed at all.
pub fn evaluate(design: &Design, req: &Request) -> Result<Evaluation, AnalysisError> {
    // accelerometer outputs (`residue(nz(x=..,y=..), ..)`) as model rows
    let signals: Vec<&str> = req.outputs.iter().filter_map(Output::signal).collect();
    let with_acc = crate::model::accelerometer::with_requested(design.vehicle(), &signals)?
        .map(|v| design.with_accelerometers(v.accelerometers));
    let design = with_acc.as_ref().unwrap_or(design);
    let v = design.vehicle();
    let base = Base::new(v, req.model, &req.outputs, req.range.as_ref(), req.step)?;
    let want = req.derivatives != Derivatives::None;
    let plans: Vec<Result<Plan, AnalysisError>> = req
        .outputs
        .iter()
        .map(|o| base.plan(v, o, req.range.as_ref(), want))
        .collect();
    Ok(evaluate_plans(
        design,
        &base,
        &req.outputs,
        &plans,
        req.derivatives,
    ))
}

/// Values and derivatives of resolved plans (the outputs they came from
/// give the names and what has Hessians).
pub(crate) fn evaluate_plans(
    design: &Design,
    base: &Base,
    outputs: &[Output],
    plans: &[Result<Plan, AnalysisError>],
    derivatives: Derivatives,
) -> Evaluation {
    let v = design.vehicle();
    let want = derivatives != Derivatives::None;
    let names: Vec<String> = outputs.iter().map(|o| o.to_string()).collect();
    let nv = design.variables().len();

    // Values: the plans on f64.
    let mut lifted = Lifted::new(v.clone(), base.kind);
    let mut results: Vec<Result<OutputValue, AnalysisError>> = plans
        .iter()
        .zip(&names)
        .map(|(p, name)| {
            let p = p.as_ref().map_err(Clone::clone)?;
            let value = compute(base, p, &mut lifted, Order::First, name)?;
            if !value.is_finite() {
                return Err(AnalysisError::NonFinite {
                    output: name.clone(),
                    value,
                    reason: "the computation overflowed or divided by zero".into(),
                });
            }
            Ok(OutputValue {
                value,
                gradient: if want { vec![0.0; nv] } else { Vec::new() },
                hessian: None,
            })
        })
        .collect();

    if want && nv > 0 {
        let a_only = plan::a_only(outputs);
        let reverse = match derivatives {
            Derivatives::ForwardJacobian => false,
            Derivatives::ReverseJacobian => true,
            _ => prefer_reverse(design, a_only),
        };
        jacobian(design, base, plans, &names, a_only, reverse, &mut results);
    }
    if derivatives == Derivatives::Hessian && nv > 0 {
        let has: Vec<bool> = outputs.iter().map(Output::has_hessian).collect();
        hessians(design, base, plans, &names, &has, &mut results);
    }
    Evaluation {
        model: base.kind,
        speed: v.flight.speed,
        density: v.density(),
        variables: design.names(),
        variable_values: design.values(),
        outputs: outputs.to_vec(),
        results,
    }
}

/// Fill the gradients, a block of [`BLOCK`] variables at a time.
fn jacobian(
    design: &Design,
    base: &Base,
    plans: &[Result<Plan, AnalysisError>],
    names: &[String],
    a_only: bool,
    reverse: bool,
    results: &mut [Result<OutputValue, AnalysisError>],
) {
    // Outputs that are contractions <G, dA/dp>: one reverse pass each
    // (adjoint.rs); the forward blocks below only for the rest.
    let covered = if reverse {
        adjoint::fill(design, base, plans, results)
    } else {
        vec![false; plans.len()]
    };
    let seeded: Vec<usize> = if covered.iter().all(|&c| c) {
        Vec::new()
    } else {
        design
            .variables()
            .iter()
            .enumerate()
            .filter(|(_, var)| !a_only || var.enters_state_matrix)
            .map(|(i, _)| i)
            .collect()
    };
    for block in seeded.chunks(BLOCK) {
        let vd = design.lift(&mut |i, x| match block.iter().position(|&b| b == i) {
            Some(pos) => DualSVec64::<BLOCK>::from_re(x).derivative(pos),
            None => DualSVec64::from_re(x),
        });
        let mut lifted = Lifted::new(vd, base.kind);
        for (((plan, name), res), &done) in plans
            .iter()
            .zip(names)
            .zip(results.iter_mut())
            .zip(&covered)
        {
            let (Ok(plan), Ok(out), false) = (plan, res.as_mut(), done) else {
                continue;
            };
            match compute(base, plan, &mut lifted, Order::First, name) {
                Ok(y) => {
                    let g = y.eps.unwrap_generic(Const::<BLOCK>, U1);
                    for (pos, &i) in block.iter().enumerate() {
                        out.gradient[i] = g[pos];
                    }
                }
                Err(e) => *res = Err(e),
            }
        }
    }
    for (res, name) in results.iter_mut().zip(names) {
        if let Ok(out) = res {
            if let Some(k) = out.gradient.iter().position(|g| !g.is_finite()) {
                *res = Err(AnalysisError::NoDerivative {
                    output: name.clone(),
                    reason: format!(
                        "the derivative with respect to `{}` is not finite",
                        design.variables()[k].name
                    ),
                });
            }
        }
    }
}

/// Fill the Hessians of the outputs that have them: each pair of variables
/// seeded in a `HyperDual64`, eigenpairs lifted with two passes.
fn hessians(
    design: &Design,
    base: &Base,
    plans: &[Result<Plan, AnalysisError>],
    names: &[String],
    has: &[bool],
    results: &mut [Result<OutputValue, AnalysisError>],
) {
    let nv = design.variables().len();
    for (res, &h) in results.iter_mut().zip(has) {
        if let (Ok(out), true) = (res.as_mut(), h) {
            out.hessian = Some(DMatrix::zeros(nv, nv));
        }
    }
    for j in 0..nv {
        for k in j..nv {
            let vd = design.lift(&mut |i, x| {
                let mut h = HyperDual64::from_re(x);
                if i == j {
                    h = h.derivative1();
                }
                if i == k {
                    h = h.derivative2();
                }
                h
            });
            let mut lifted = Lifted::new(vd, base.kind);
            for (((plan, name), res), &h) in
                plans.iter().zip(names).zip(results.iter_mut()).zip(has)
            {
                let (Ok(plan), Ok(out), true) = (plan, res.as_mut(), h) else {
                    continue;
                };
                match compute(base, plan, &mut lifted, Order::Second, name) {
                    Ok(y) => {
                        if let Some(hm) = out.hessian.as_mut() {
                            hm[(j, k)] = y.eps1eps2;
                            hm[(k, j)] = y.eps1eps2;
                        }
                    }
                    Err(_) => out.hessian = None,
                }
            }
        }
    }
}

/// The outputs [`evaluate`] accepts for a vehicle's model (pole quantities
/// of every identified mode, and the derivative names for rigid / SEA), for
/// listings and messages.
pub fn output_names(v: &Vehicle<f64>, kind: ModelKind) -> Result<Vec<String>, AnalysisError> {
    let m = crate::model::assemble(v, kind)?;
    let modal = crate::analysis::modes(&m)?;
    let mut out = Vec::new();
    for p in &modal.poles {
        for q in crate::analysis::PoleQuantity::ALL {
            out.push(format!("{}.{}", p.mode, q.name()));
        }
    }
    if kind != ModelKind::Elastic {
        out.extend(
            crate::vehicle::names::recovered_rigid()
                .iter()
                .map(|c| c.key.to_string()),
        );
        for c in &v.controls {
            out.push(format!("CL_{}", c.name));
            out.push(format!("CM_{}", c.name));
        }
    }
    Ok(out)
}

/// Whether [`Derivatives::Jacobian`] takes the reverse pass: when the
/// forward path would need more than [`CROSSOVER_BLOCKS`] blocks of
/// [`BLOCK`] variables. The reverse pass costs about the same whatever the
/// number of variables (one cotangent and one `O(n^2)` local sweep per
/// output, one forward block for the few non-local parameters); each
/// forward block costs one dual assembly plus one `O(n^2)` contraction per
/// output, so both grow with outputs x states alike and the crossover is a
/// number of blocks. Measured (`cargo bench --bench model -- "exact
/// Jacobian"`, mAEWing2 elastic, 10 states, 10 pole outputs): 16
/// parameters 51-56 us forward against 58-62 us reverse, 32 parameters
/// 58-72 against 60-77 us, 89 parameters 77-87 against 55-67 us.
fn prefer_reverse(design: &Design, a_only: bool) -> bool {
    let seeded = design
        .variables()
        .iter()
        .filter(|var| !a_only || var.enters_state_matrix)
        .count();
    seeded > CROSSOVER_BLOCKS * BLOCK
}

/// Forward blocks up to which [`Derivatives::Jacobian`] keeps the forward
/// path (`prefer_reverse`).
pub const CROSSOVER_BLOCKS: usize = 2;
