//! Assembly of the rigid, fully elastic and SEA models (paper Eqs. 5-41),
//! with the dimensional derivatives of paper Table 2 in the conventions of
//! docs/CONVENTIONS.md (rigid rates per `q cbar / 2V`; elastic rates per
//! `rate / V` or per `rate cbar / 2V` as the file states; generalized forces
//! normalized by `qbar S cbar`).

use super::{ModelKind, StateLayout, StateSpace};
use crate::vehicle::{ParamPath, RateConvention, Vehicle};
use crate::Scalar;
use nalgebra::DMatrix;
use std::f64::consts::PI;
use thiserror::Error;

/// Why a model could not be built.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    #[error(
        "singular residualization: the static-elastic stiffness A_eta (paper Eq. 30) is singular \
         (smallest singular value / largest omega^2 = {rcond:.3e}) at V = {speed}: the flight condition is at or near \
         static divergence, so the SEA model does not exist there"
    )]
    SingularResidualization { rcond: f64, speed: f64 },
    #[error("the SEA model needs at least one elastic mode")]
    NoModes,
    #[error(
        "feedback[{index}].output: the model has no output `{output}` (its outputs: {available})"
    )]
    FeedbackOutput {
        index: usize,
        output: String,
        available: String,
    },
    #[error(
        "algebraic feedback loop: I - K D is singular (relative smallest singular value \
         {rcond:.3e}); the [[feedback]] loops cannot be closed"
    )]
    AlgebraicLoop { rcond: f64 },
    #[error("accelerometer `{name}`: {reason}")]
    Accelerometer { name: String, reason: String },
    #[error("unknown model kind `{0}` (expected rigid, elastic or sea)")]
    UnknownKind(String),
    #[error("cotangent of A: found a {rows}x{cols} matrix, expected {expected}x{expected}")]
    CotangentShape {
        rows: usize,
        cols: usize,
        expected: usize,
    },
    #[error("{what} needs a six-DOF model: add a [six_dof] section (and [lateral]) to the aircraft file")]
    NotSixDof { what: String },
    /// In a list, where `all` is accepted too.
    #[error("unknown model kind `{0}` (expected rigid, elastic, sea or all)")]
    UnknownKinds(String),
}

/// Dimensional quantities shared by the rows of A and B (also read by the
/// reverse pass, [`super::adjoint`]).
pub(super) struct Dim<T> {
    pub(super) qs: T,   // qbar S
    pub(super) qsc: T,  // qbar S cbar
    pub(super) m: T,    // mass
    pub(super) iyy: T,  // pitch inertia
    pub(super) v: T,    // speed
    pub(super) c2v: T,  // cbar / 2V (rigid rate non-dimensionalization)
    pub(super) rate: T, // elastic rate factor: 1/V or cbar/2V
    pub(super) cl0: T,  // trim lift coefficient W / (qbar S)
    pub(super) g: f64,  // gravity
}

pub(super) fn dims<T: Scalar>(veh: &Vehicle<T>) -> Dim<T> {
    let v = veh.flight.speed.clone();
    let rho = veh.density();
    let qbar = super::dynamic_pressure(rho, v.clone());
    let s = veh.reference.area.clone();
    let c = veh.reference.chord.clone();
    let qs = qbar * s;
    let qsc = qs.clone() * c.clone();
    let c2v = c / (v.clone() * 2.0);
    let rate = match veh.elastic_rates {
        RateConvention::PerV => v.clone().recip(),
        RateConvention::PerQhat => c2v.clone(),
    };
    Dim {
        cl0: veh.weight() / qs.clone(),
        qs,
        qsc,
        m: veh.mass(),
        iyy: veh.mass.iyy.clone(),
        v,
        c2v,
        rate,
        g: veh.gravity(),
    }
}

fn state_names(n: usize) -> Vec<String> {
    let mut s: Vec<String> = ["u", "alpha", "theta", "q"]
        .iter()
        .map(|x| x.to_string())
        .collect();
    s.extend((1..=n).map(|i| format!("eta_{i}")));
    s.extend((1..=n).map(|i| format!("etadot_{i}")));
    s
}

/// The rigid block A_R (paper Eq. 24, upper left).
pub(super) fn rigid_a<T: Scalar>(veh: &Vehicle<T>, d: &Dim<T>, a: &mut DMatrix<T>) {
    let r = &veh.rigid;
    let mv = d.m.clone() * d.v.clone();
    // u row (Eq. 5 with Eq. 11): X_u u + X_alpha alpha - g theta + X_q q
    a[(0, 0)] = -(d.qs.clone() * r.cd_0.clone() * 2.0) / mv.clone();
    a[(0, 1)] = d.qs.clone() * (d.cl0.clone() - r.cd_alpha.clone()) / d.m.clone();
    a[(0, 2)] = T::cst(-d.g);
    a[(0, 3)] = -(d.qs.clone() * r.cd_q.clone() * d.c2v.clone()) / d.m.clone();
    // alpha row (Eq. 7 with Eq. 13, divided by V): Z_u/V, Z_alpha/V, 1 + Z_q/V
    a[(1, 0)] = -(d.cl0.clone() * d.qs.clone() * 2.0) / (mv.clone() * d.v.clone());
    a[(1, 1)] = -(d.qs.clone() * (r.cl_alpha.clone() + r.cd_0.clone())) / mv.clone();
    a[(1, 3)] = T::one() - d.qs.clone() * r.cl_q.clone() * d.c2v.clone() / mv;
    // theta row: theta' = q
    a[(2, 3)] = T::one();
    // q row (Eq. 9 with Eq. 15): M_alpha, M_q (M_u = 0)
    a[(3, 1)] = d.qsc.clone() * r.cm_alpha.clone() / d.iyy.clone();
    a[(3, 3)] = d.qsc.clone() * r.cm_q.clone() * d.c2v.clone() / d.iyy.clone();
}

/// The rigid rows of B (X_delta, Z_delta / V, M_delta; Eqs. 11-15).
pub(super) fn rigid_b<T: Scalar>(veh: &Vehicle<T>, d: &Dim<T>, b: &mut DMatrix<T>) {
    let mv = d.m.clone() * d.v.clone();
    for (j, c) in veh.controls.iter().enumerate() {
        b[(0, j)] = -(d.qs.clone() * c.cd.clone()) / d.m.clone();
        b[(1, j)] = -(d.qs.clone() * c.cl.clone()) / mv.clone();
        b[(3, j)] = d.qsc.clone() * c.cm.clone() / d.iyy.clone();
    }
}

/// Outputs common to all models: `u, alpha, theta, q`, then `q_cb` and
/// `theta_cb` when every mode has a pitch slope.
fn has_slopes<T>(veh: &Vehicle<T>) -> bool {
    veh.modes.iter().all(|m| m.pitch_slope.is_some())
}

/// The rigid-body model (4 states).
pub fn rigid<T: Scalar>(veh: &Vehicle<T>) -> StateSpace<T> {
    if let Some(sd) = &veh.six_dof {
        return super::six_dof::model(veh, sd, false);
    }
    let d = dims(veh);
    let nu = veh.n_controls() + 1;
    let mut a = DMatrix::<T>::zeros(4, 4);
    let mut b = DMatrix::<T>::zeros(4, nu);
    rigid_a(veh, &d, &mut a);
    rigid_b(veh, &d, &mut b);
    super::gust::fill_column(veh, &d, &a, &mut b);
    let mut outputs: Vec<String> = state_names(0);
    let mut c = DMatrix::<T>::identity(4, 4);
    if has_slopes(veh) {
        outputs.push("q_cb".into());
        outputs.push("theta_cb".into());
        let mut extra = DMatrix::<T>::zeros(2, 4);
        extra[(0, 3)] = T::one();
        extra[(1, 2)] = T::one();
        c = stack_rows(&c, &extra);
    }
    let ny = c.nrows();
    StateSpace {
        kind: ModelKind::Rigid,
        a,
        b,
        d: DMatrix::zeros(ny, nu),
        c,
        states: state_names(0),
        inputs: super::gust::input_names(veh),
        outputs,
        speed: d.v.clone(),
        density: veh.density(),
    }
}

/// A of the fully elastic (nDOF) model, paper Eq. 24.
pub(super) fn elastic_a<T: Scalar>(veh: &Vehicle<T>, d: &Dim<T>) -> DMatrix<T> {
    let n = veh.n_modes();
    let layout = StateLayout::new(n);
    let ns = layout.len();
    let mut a = DMatrix::<T>::zeros(ns, ns);
    rigid_a(veh, d, &mut a);
    let mv = d.m.clone() * d.v.clone();
    let (eta, etadot) = (layout.eta(0), layout.etadot(0));
    for (i, mode) in veh.modes.iter().enumerate() {
        // A_R-eta and A_R-etadot (Eqs. 13, 15): Z_eta/V, Z_etadot/V, M_eta, M_etadot
        a[(1, eta + i)] = -(d.qs.clone() * mode.cl_eta.clone()) / mv.clone();
        a[(1, etadot + i)] = -(d.qs.clone() * mode.cl_etadot.clone() * d.rate.clone()) / mv.clone();
        a[(3, eta + i)] = d.qsc.clone() * mode.cm_eta.clone() / d.iyy.clone();
        a[(3, etadot + i)] =
            d.qsc.clone() * mode.cm_etadot.clone() * d.rate.clone() / d.iyy.clone();
        // eta_i' = etadot_i
        a[(eta + i, etadot + i)] = T::one();
        // modal equation (Eq. 17): etaddot_i = -2 zeta w etadot - w^2 eta + Xi_i / M_i
        let row = etadot + i;
        let xi = d.qsc.clone() / mode.generalized_mass.clone();
        let w = mode.frequency_hz.clone() * (2.0 * PI);
        a[(row, 1)] = xi.clone() * mode.cq_alpha.clone();
        a[(row, 3)] = xi.clone() * mode.cq_q.clone() * d.rate.clone();
        for j in 0..n {
            a[(row, eta + j)] = xi.clone() * mode.cq_eta[j].clone();
            a[(row, etadot + j)] = xi.clone() * mode.cq_etadot[j].clone() * d.rate.clone();
        }
        a[(row, eta + i)] -= w.clone() * w.clone();
        a[(row, etadot + i)] -= mode.damping.clone() * w * 2.0;
    }
    a
}

/// B of the fully elastic model (Sec. III.B.1): rigid rows and the modal
/// forces `Xi_i,delta_j / M_i`, one column per control, and the gust
/// column of `a` ([`super::gust`]) last.
pub(super) fn elastic_b<T: Scalar>(veh: &Vehicle<T>, d: &Dim<T>, a: &DMatrix<T>) -> DMatrix<T> {
    let n = veh.n_modes();
    let nc = veh.n_controls();
    let layout = StateLayout::new(n);
    let mut b = DMatrix::<T>::zeros(layout.len(), nc + 1);
    rigid_b(veh, d, &mut b);
    for (i, mode) in veh.modes.iter().enumerate() {
        let xi = d.qsc.clone() / mode.generalized_mass.clone();
        for j in 0..nc {
            b[(layout.etadot(i), j)] = xi.clone() * mode.cq_delta[j].clone();
        }
    }
    super::gust::fill_column(veh, d, a, &mut b);
    b
}

/// Whether a registry parameter can change the state matrix `A` of any
/// model: all but the control derivatives and `CQ_delta` (they enter `B`
/// only), the pitch slopes (`C` only), the span (no model uses it) and the
/// absolute coefficients `rigid.CL_0`, `rigid.CM_0`, `modes[i].CQ_0`
/// (trim only), the flap layout `geometry.flaps[k].*` (the aero layer derives from it only
/// the flaps' control derivatives and `CQ_delta`: `B`). The planform, the
/// moment reference and the mode shapes do reach `A` through the derived
/// rigid and aeroelastic derivatives. A
/// declared sparsity pattern, as OpenMDAO's `declare_partials`: gradients
/// of eigenvalues skip the other parameters (their derivatives are exactly
/// zero). The tests check it against dual-number assembly. With
/// `[[feedback]]` loops `B` and `C` reach the closed-loop `A`: then every
/// parameter may (see [`crate::evaluate::Design`]).
pub fn enters_state_matrix(path: ParamPath) -> bool {
    // a coefficient by its row of the table of names
    if let Some(c) = crate::vehicle::names::coefficient(path) {
        return c.reach == crate::vehicle::names::Reach::A;
    }
    !matches!(
        path,
        ParamPath::Mode(_, "pitch_slope")
            | ParamPath::Field("reference.span")
            | ParamPath::Flap(..)
    )
}

/// The state matrix `A` alone (no names, B, C or D): what eigenvalue
/// sensitivities and speed sweeps need. Equal to `assemble(veh, kind)?.a`.
pub fn state_matrix<T: Scalar>(
    veh: &Vehicle<T>,
    kind: ModelKind,
) -> Result<DMatrix<T>, ModelError> {
    if !veh.feedback.is_empty() || veh.six_dof.is_some() {
        // the closed loop needs B, C and D too; six-DOF: one builder
        return Ok(assemble(veh, kind)?.a);
    }
    let d = dims(veh);
    match kind {
        ModelKind::Rigid => {
            let mut a = DMatrix::<T>::zeros(4, 4);
            rigid_a(veh, &d, &mut a);
            Ok(a)
        }
        ModelKind::Elastic => Ok(elastic_a(veh, &d)),
        ModelKind::Sea => Ok(residualize(veh, &elastic(veh))?.a),
    }
}

/// The fully elastic (nDOF) model, paper Eq. 24 (A) and the B of Sec. III.B.1.
pub fn elastic<T: Scalar>(veh: &Vehicle<T>) -> StateSpace<T> {
    if let Some(sd) = &veh.six_dof {
        return super::six_dof::model(veh, sd, true);
    }
    let d = dims(veh);
    let a = elastic_a(veh, &d);
    let b = elastic_b(veh, &d, &a);
    let (c, outputs) = elastic_outputs(veh);
    let ny = c.nrows();
    StateSpace {
        kind: ModelKind::Elastic,
        d: DMatrix::zeros(ny, b.ncols()),
        a,
        b,
        c,
        states: state_names(veh.n_modes()),
        inputs: super::gust::input_names(veh),
        outputs,
        speed: d.v.clone(),
        density: veh.density(),
    }
}

/// C of the elastic model: rigid states, `q_cb = q + sum theta_i(cb)
/// etadot_i` (Eq. 48) and `theta_cb = theta + sum theta_i(cb) eta_i` when
/// slopes are given, `eta_i`, and `q_cb_elastic_i = theta_i(cb) etadot_i`.
fn elastic_outputs<T: Scalar>(veh: &Vehicle<T>) -> (DMatrix<T>, Vec<String>) {
    let n = veh.n_modes();
    let layout = StateLayout::new(n);
    let ns = layout.len();
    let mut rows: Vec<(String, Vec<(usize, T)>)> = Vec::new();
    for (k, s) in ["u", "alpha", "theta", "q"].iter().enumerate() {
        rows.push((s.to_string(), vec![(k, T::one())]));
    }
    let slopes: Option<Vec<T>> = veh.modes.iter().map(|m| m.pitch_slope.clone()).collect();
    if let Some(sl) = &slopes {
        let mut q = vec![(StateLayout::Q, T::one())];
        let mut th = vec![(StateLayout::THETA, T::one())];
        for (i, s) in sl.iter().enumerate() {
            q.push((layout.etadot(i), s.clone()));
            th.push((layout.eta(i), s.clone()));
        }
        rows.push(("q_cb".into(), q));
        rows.push(("theta_cb".into(), th));
    }
    for i in 0..n {
        rows.push((format!("eta_{}", i + 1), vec![(layout.eta(i), T::one())]));
    }
    if let Some(sl) = &slopes {
        for (i, s) in sl.iter().enumerate() {
            rows.push((
                format!("q_cb_elastic_{}", i + 1),
                vec![(layout.etadot(i), s.clone())],
            ));
        }
    }
    let mut c = DMatrix::<T>::zeros(rows.len(), ns);
    for (r, (_, entries)) in rows.iter().enumerate() {
        for (k, v) in entries {
            c[(r, *k)] = v.clone();
        }
    }
    (c, rows.into_iter().map(|(n, _)| n).collect())
}

/// The static-elastically adjusted model: residualize `eta` with
/// `etadot = etaddot = 0` (paper Eqs. 28-41).
///
/// `full` must be the elastic model of `veh`.
pub fn residualize<T: Scalar>(
    veh: &Vehicle<T>,
    full: &StateSpace<T>,
) -> Result<StateSpace<T>, ModelError> {
    let n = veh.n_modes();
    if n == 0 {
        return Err(ModelError::NoModes);
    }
    // the rigid states come first, then eta, then etadot: 4 of them in
    // the longitudinal model (StateLayout), more in a six-DOF one
    let nr = full.states.len() - 2 * n;
    let (eta, etadot) = (nr, nr + n);
    let a = &full.a;
    let a_r = a.view((0, 0), (nr, nr)).clone_owned();
    let a_r_eta = a.view((0, eta), (nr, n)).clone_owned();
    let a_er = a.view((etadot, 0), (n, nr)).clone_owned();
    let a_eta = a.view((etadot, eta), (n, n)).clone_owned();
    let b_r = full.b.rows(0, nr).clone_owned();
    let b_e = full.b.rows(etadot, n).clone_owned();
    let c_r = full.c.columns(0, nr).clone_owned();
    let c_eta = full.c.columns(eta, n).clone_owned();
    // Conditioning check on the f64 part (Eq. 30 needs A_eta^-1): smallest
    // singular value of A_eta relative to the largest structural stiffness
    // omega_i^2 (the diagonal of A_eta without aerodynamics).
    let a_eta0 = a_eta.map(|x| x.re());
    let stiffness = veh
        .modes
        .iter()
        .map(|m| (2.0 * PI * m.frequency_hz.re()).powi(2))
        .fold(0.0, f64::max);
    let rcond = crate::linalg::relative_min_singular_value(&a_eta0, stiffness);
    // 1e-10: far above round-off (1e-16) and far below any physical
    // flight condition away from divergence.
    if rcond.is_nan() || rcond <= 1e-10 {
        return Err(ModelError::SingularResidualization {
            rcond,
            speed: full.speed.re(),
        });
    }
    let lu = a_eta.lu();
    // Eq. 30: eta0 = -A_eta^-1 (A_ER x_R + B_E u)
    let (Some(k_x), Some(k_u)) = (lu.solve(&a_er), lu.solve(&b_e)) else {
        return Err(ModelError::SingularResidualization {
            rcond: 0.0,
            speed: full.speed.re(),
        });
    };
    // Eqs. 35-36 and 40-41
    let a_sea = a_r - &a_r_eta * &k_x;
    let b_sea = b_r - &a_r_eta * &k_u;
    let c_sea = c_r - &c_eta * &k_x;
    let d_sea = &full.d - &c_eta * &k_u;
    // Outputs that are elastic rates vanish in the SEA model; keep the names.
    let keep: Vec<usize> = full
        .outputs
        .iter()
        .enumerate()
        .filter(|(_, o)| !o.starts_with("q_cb_elastic_"))
        .map(|(k, _)| k)
        .collect();
    let c_sea = c_sea.select_rows(keep.iter());
    let d_sea = d_sea.select_rows(keep.iter());
    Ok(StateSpace {
        kind: ModelKind::Sea,
        a: a_sea,
        b: b_sea,
        c: c_sea,
        d: d_sea,
        states: full.states[..nr].to_vec(),
        inputs: full.inputs.clone(),
        outputs: keep.iter().map(|&k| full.outputs[k].clone()).collect(),
        speed: full.speed.clone(),
        density: full.density.clone(),
    })
}

/// Build one model of a vehicle.
///
/// With `[[feedback]]` loops the model is their closed loop
/// ([`super::feedback::close_loop`]; open loop: gains 0).
pub fn assemble<T: Scalar>(veh: &Vehicle<T>, kind: ModelKind) -> Result<StateSpace<T>, ModelError> {
    use super::accelerometer::append;
    let loads = super::loads::append;
    let open = match kind {
        ModelKind::Rigid => append(veh, rigid(veh))?,
        ModelKind::Elastic => loads(veh, append(veh, elastic(veh))?),
        ModelKind::Sea => residualize(veh, &loads(veh, append(veh, elastic(veh))?))?,
    };
    super::feedback::close_loop(veh, open)
}

fn stack_rows<T: Scalar>(top: &DMatrix<T>, bottom: &DMatrix<T>) -> DMatrix<T> {
    let mut out = DMatrix::<T>::zeros(top.nrows() + bottom.nrows(), top.ncols());
    out.view_mut((0, 0), top.shape()).copy_from(top);
    out.view_mut((top.nrows(), 0), bottom.shape())
        .copy_from(bottom);
    out
}
