//! Minimum-drag trim flap schedules (issue 14 part 1) and flap blending for
//! modal isolation (part 3).
//!
//! At each speed, [`trim_point`] chooses `alpha` and the symmetric flap
//! deflections, within each control's `min_deg`..`max_deg`, so that the
//! aircraft trims in level flight (lift = weight, zero pitching moment) with
//! its static-elastic deformation (the static modal equilibrium the SEA
//! residualization uses, paper Eqs. 28-30), minimizing total drag (profile
//! drag from the tables plus, with geometry, the aero layer's induced-drag
//! quadratic form). The trim conditions are linear and the drag quadratic:
//! a QP, solved by clarabel directly ([`conic`]) and polished on its active
//! set; [`nlp::TrimNlp`] is the same problem for the general SQP, evaluated
//! by an independent path (the modal equilibrium solved at every point, in
//! dual numbers for the gradients), which the tests compare with the QP.
//!
//! Every point gets a status, never a NaN: `optimal`, `infeasible` (the
//! limits cannot trim: the point reported is the closest trim within the
//! limits, in the least-squares sense of the CL and CM misses),
//! `divergence` (no static equilibrium: the static-elastic stiffness is
//! singular), `unbounded` or `solver_failure`.

pub mod blend;
pub mod conic;
pub mod linear;
pub mod nlp;

pub use linear::{trim_data, DragModel, TrimData};

use crate::model::ModelKind;
use crate::vehicle::Vehicle;
use conic::{Conic, ConicStatus};
use serde::Serialize;
use thiserror::Error;

/// Why a trim problem could not be set up.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum TrimError {
    #[error(
        "no static equilibrium at V = {speed}: the static-elastic stiffness diag(M omega^2) / \
         (qbar S cbar) - CQ_eta is singular (relative smallest singular value {rcond:.3e}): static divergence"
    )]
    Divergence { speed: f64, rcond: f64 },
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    #[error("aero: {0}")]
    Aero(#[from] crate::aero::AeroError),
    #[error("{0}")]
    Invalid(String),
}

/// How one schedule point ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrimStatus {
    Optimal,
    /// Optimal to clarabel's reduced accuracy (the polish was rejected).
    OptimalInaccurate,
    Infeasible,
    Divergence,
    Unbounded,
    SolverFailure,
}

impl TrimStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            TrimStatus::Optimal => "optimal",
            TrimStatus::OptimalInaccurate => "optimal_inaccurate",
            TrimStatus::Infeasible => "infeasible",
            TrimStatus::Divergence => "divergence",
            TrimStatus::Unbounded => "unbounded",
            TrimStatus::SolverFailure => "solver_failure",
        }
    }
    pub fn is_optimal(self) -> bool {
        matches!(self, TrimStatus::Optimal | TrimStatus::OptimalInaccurate)
    }
}

/// One trimmed point (angles in rad, speed in the file's unit).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrimPoint {
    pub speed: f64,
    pub alpha: f64,
    /// `(control, deflection)` for every control, file order.
    pub deflections: Vec<(String, f64)>,
    /// Static modal displacements (empty for the rigid model).
    pub eta: Vec<f64>,
    pub cl: f64,
    pub cm: f64,
    pub cd: f64,
    /// Lift = weight coefficient `W / (qbar S)` the point must reach.
    pub cl_target: f64,
    pub status: TrimStatus,
    /// Regularization weight added to the drag (0 when the drag alone is
    /// strictly convex; [`REGULARIZATION`] otherwise).
    pub regularization: f64,
}

impl TrimPoint {
    /// `[alpha, deflections..]`.
    pub fn z(&self) -> Vec<f64> {
        std::iter::once(self.alpha)
            .chain(self.deflections.iter().map(|d| d.1))
            .collect()
    }
}

/// Weight (per rad^2, on every trim variable) added to the drag when it is
/// not strictly convex in the trim variables (table drag only: an LP, whose
/// optimum may be a whole face). It picks the least-deflection trim among
/// equal-drag ones and changes the drag by at most `1e-6 |z|^2` (about 1e-7
/// at 20 deg deflections), below the tables' last digit.
pub const REGULARIZATION: f64 = 1e-6;

/// The regularization a problem needs: [`REGULARIZATION`] when the smallest
/// eigenvalue of the drag Hessian is below `1e-9` of its largest (or of 1).
pub fn regularization_for(data: &TrimData) -> f64 {
    let e = data.p.clone().symmetric_eigenvalues();
    let max = e.iter().copied().fold(0.0_f64, f64::max);
    let min = e.iter().copied().fold(f64::INFINITY, f64::min);
    if min <= 1e-9 * max.max(1.0) {
        REGULARIZATION
    } else {
        0.0
    }
}

fn bounds_rows(data: &TrimData, c: &mut Conic) {
    let n = data.n();
    for j in 0..n {
        let mut a = vec![0.0; n];
        if data.upper[j].is_finite() {
            a[j] = 1.0;
            c.ineq.push((a.clone(), data.upper[j]));
        }
        if data.lower[j].is_finite() {
            a[j] = -1.0;
            c.ineq.push((a, -data.lower[j]));
        }
    }
}

/// The QP of one trim point (objective `z^T (p + r I) z + q z`, scaled by 2
/// for clarabel's `1/2 x^T P x`).
pub fn trim_qp(data: &TrimData, reg: f64) -> Conic {
    let n = data.n();
    let mut c = Conic::new(n);
    c.p = (&data.p + nalgebra::DMatrix::identity(n, n) * reg) * 2.0;
    c.q = data.q.clone();
    c.eq.push((data.cl_row.clone(), data.cl_target - data.cl_const));
    c.eq.push((data.cm_row.clone(), -data.cm_const));
    bounds_rows(data, &mut c);
    c
}

/// The closest trim within the limits: minimize `(CL - CL_target)^2 + CM^2`
/// (+ `1e-8 |z|^2` so it is unique), for points the limits cannot trim.
fn closest_trim(data: &TrimData) -> Option<Vec<f64>> {
    let n = data.n();
    let mut c = Conic::new(n);
    let (al, am) = (
        nalgebra::DVector::from_column_slice(&data.cl_row),
        nalgebra::DVector::from_column_slice(&data.cm_row),
    );
    c.p = (&al * al.transpose() + &am * am.transpose() + nalgebra::DMatrix::identity(n, n) * 1e-8)
        * 2.0;
    let (rl, rm) = (data.cl_const - data.cl_target, data.cm_const);
    c.q = (0..n).map(|j| 2.0 * (al[j] * rl + am[j] * rm)).collect();
    bounds_rows(data, &mut c);
    let s = c.solve();
    matches!(s.status, ConicStatus::Solved | ConicStatus::Inaccurate).then_some(s.x)
}

fn point(
    veh: &Vehicle<f64>,
    data: &TrimData,
    z: &[f64],
    status: TrimStatus,
    reg: f64,
) -> TrimPoint {
    TrimPoint {
        speed: veh.flight.speed,
        alpha: z[0],
        deflections: veh
            .controls
            .iter()
            .zip(&z[1..])
            .map(|(c, d)| (c.name.clone(), *d))
            .collect(),
        eta: data.eta(z),
        cl: data.cl(z),
        cm: data.cm(z),
        cd: data.cd(z),
        cl_target: data.cl_target,
        status,
        regularization: reg,
    }
}

/// A point with no solution to report (all zeros, the status says why).
fn empty_point(veh: &Vehicle<f64>, status: TrimStatus) -> TrimPoint {
    TrimPoint {
        speed: veh.flight.speed,
        alpha: 0.0,
        deflections: veh.controls.iter().map(|c| (c.name.clone(), 0.0)).collect(),
        eta: Vec::new(),
        cl: 0.0,
        cm: 0.0,
        cd: 0.0,
        cl_target: 0.0,
        status,
        regularization: 0.0,
    }
}

/// The uniform-flap baseline at one speed: every control at one common
/// deflection `delta` and `alpha` solving lift = weight and `CM = 0` (two
/// linear equations, the static modal equilibrium eliminated as in the
/// optimum), with its drag under the same drag model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformTrim {
    /// rad.
    pub alpha: f64,
    /// The common deflection, rad.
    pub delta: f64,
    pub cd: f64,
    /// `delta` within every control's limits.
    pub within_limits: bool,
}

/// [`UniformTrim`] of `veh` at `speed`; `None` when the two equations are
/// singular (no common deflection trims the moment) or there are no
/// controls.
pub fn uniform_trim(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    drag: Option<&DragModel>,
    speed: f64,
) -> Result<Option<UniformTrim>, TrimError> {
    let d = trim_data(&veh.at_speed(speed), kind, drag)?;
    let n = d.n();
    if n < 2 {
        return Ok(None);
    }
    let (a11, a21) = (d.cl_row[0], d.cm_row[0]);
    let (a12, a22): (f64, f64) = (d.cl_row[1..].iter().sum(), d.cm_row[1..].iter().sum());
    let (b1, b2) = (d.cl_target - d.cl_const, -d.cm_const);
    let det = a11 * a22 - a12 * a21;
    let scale = a11.abs() * a22.abs() + a12.abs() * a21.abs();
    if det.is_nan() || det.abs() <= 1e-12 * scale {
        return Ok(None);
    }
    let alpha = (b1 * a22 - a12 * b2) / det;
    let delta = (a11 * b2 - a21 * b1) / det;
    let mut z = vec![delta; n];
    z[0] = alpha;
    let within_limits = (1..n).all(|j| delta >= d.lower[j] - 1e-12 && delta <= d.upper[j] + 1e-12);
    Ok(Some(UniformTrim {
        alpha,
        delta,
        cd: d.cd(&z),
        within_limits,
    }))
}

/// Minimum-drag trim of `veh` at `speed` (file units) for a model kind.
/// Setup errors other than divergence are `Err`; divergence and solver
/// outcomes are statuses.
pub fn trim_point(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    drag: Option<&DragModel>,
    speed: f64,
) -> Result<TrimPoint, TrimError> {
    let v = veh.at_speed(speed);
    let data = match trim_data(&v, kind, drag) {
        Ok(d) => d,
        Err(TrimError::Divergence { .. }) => return Ok(empty_point(&v, TrimStatus::Divergence)),
        Err(e) => return Err(e),
    };
    Ok(solve_data(&v, &data))
}

/// Solve a built trim problem (what [`trim_point`] does after building it).
pub fn solve_data(v: &Vehicle<f64>, data: &TrimData) -> TrimPoint {
    let reg = regularization_for(data);
    let sol = trim_qp(data, reg).solve();
    let fallback = |status| match closest_trim(data) {
        Some(z) => point(v, data, &z, status, reg),
        None => empty_point(v, status),
    };
    match sol.status {
        ConicStatus::Solved => point(v, data, &sol.x, TrimStatus::Optimal, reg),
        ConicStatus::Inaccurate => point(v, data, &sol.x, TrimStatus::OptimalInaccurate, reg),
        ConicStatus::Infeasible => fallback(TrimStatus::Infeasible),
        ConicStatus::Unbounded => fallback(TrimStatus::Unbounded),
        ConicStatus::Failed(_) => fallback(TrimStatus::SolverFailure),
    }
}

/// The schedule the rigid derivatives give, flown by the flexible aircraft:
/// the rigid model's minimum-drag deflections, re-trimmed on the flexible
/// aircraft with the least change of deflection (minimize
/// `sum_j (delta_j - delta_rigid_j)^2`, alpha free, same trim conditions
/// and limits; a QP too). Its drag minus the optimum's is the drag the
/// static-elastic schedule saves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RigidComparison {
    /// The rigid model's own optimum (its CD is what the rigid model predicts).
    pub rigid: TrimPoint,
    /// The rigid deflections re-trimmed on the flexible aircraft.
    pub retrimmed: TrimPoint,
    /// `retrimmed.cd - optimum.cd` (>= 0: the optimum is the least drag of
    /// every trim within the limits).
    pub drag_saved: f64,
}

/// Re-trim the flexible problem `data` nearest the deflections of `rigid`.
pub fn retrim_rigid(v: &Vehicle<f64>, data: &TrimData, rigid: &TrimPoint) -> TrimPoint {
    let n = data.n();
    let mut c = Conic::new(n);
    for j in 0..n {
        c.p[(j, j)] = 2.0 * if j == 0 { 1e-8 } else { 1.0 };
    }
    let zr = rigid.z();
    c.q = (0..n)
        .map(|j| if j == 0 { 0.0 } else { -2.0 * zr[j] })
        .collect();
    c.eq.push((data.cl_row.clone(), data.cl_target - data.cl_const));
    c.eq.push((data.cm_row.clone(), -data.cm_const));
    bounds_rows(data, &mut c);
    let sol = c.solve();
    match sol.status {
        ConicStatus::Solved => point(v, data, &sol.x, TrimStatus::Optimal, 0.0),
        ConicStatus::Inaccurate => point(v, data, &sol.x, TrimStatus::OptimalInaccurate, 0.0),
        ConicStatus::Infeasible => match closest_trim(data) {
            Some(z) => point(v, data, &z, TrimStatus::Infeasible, 0.0),
            None => empty_point(v, TrimStatus::Infeasible),
        },
        _ => empty_point(v, TrimStatus::SolverFailure),
    }
}

/// A minimum-drag trim schedule over speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrimSchedule {
    pub model: ModelKind,
    pub points: Vec<TrimPoint>,
    /// Per point, for the elastic and SEA models: the rigid schedule flown
    /// by the flexible aircraft (`None` for the rigid model, or where either
    /// problem has no optimum).
    pub rigid_schedule: Vec<Option<RigidComparison>>,
}

/// The minimum-drag schedule at `speeds` (file units). The induced-drag
/// form comes from the aero layer once (it does not depend on speed).
pub fn schedule(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    speeds: &[f64],
) -> Result<TrimSchedule, TrimError> {
    let drag = DragModel::of(veh)?.map(|(d, _)| d);
    schedule_with(veh, kind, drag.as_ref(), speeds)
}

/// [`schedule`] with a given drag model.
pub fn schedule_with(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    drag: Option<&DragModel>,
    speeds: &[f64],
) -> Result<TrimSchedule, TrimError> {
    if kind != ModelKind::Rigid && veh.n_modes() == 0 {
        return Err(TrimError::Model(crate::model::ModelError::NoModes));
    }
    let mut points = Vec::with_capacity(speeds.len());
    let mut rigid_schedule = Vec::with_capacity(speeds.len());
    for &speed in speeds {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(TrimError::Invalid(format!(
                "trim speed must be positive and finite, got {speed}"
            )));
        }
        let p = trim_point(veh, kind, drag, speed)?;
        let cmp = if kind == ModelKind::Rigid || !p.status.is_optimal() {
            None
        } else {
            let v = veh.at_speed(speed);
            let rigid = trim_point(veh, ModelKind::Rigid, drag, speed)?;
            let data = trim_data(&v, kind, drag)?;
            rigid.status.is_optimal().then(|| {
                let retrimmed = retrim_rigid(&v, &data, &rigid);
                RigidComparison {
                    drag_saved: retrimmed.cd - p.cd,
                    rigid,
                    retrimmed,
                }
            })
        };
        points.push(p);
        rigid_schedule.push(cmp);
    }
    Ok(TrimSchedule {
        model: kind,
        points,
        rigid_schedule,
    })
}
