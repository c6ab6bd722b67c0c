//! Six-degree-of-freedom models: the paper's Eqs. 5-17 with the
//! lateral-directional rows, for vehicles with a `[six_dof]` section.
//!
//! States, in this order: `u`, `alpha` (stability axes) or `w` (body
//! axes), `theta`, `q`, optionally `h`, then `beta`, `phi`, `p`, `r`,
//! optionally `psi`, then `eta_1..n`, `etadot_1..n`.
//!
//! The longitudinal rows are those of the longitudinal model
//! ([`super::assemble`], paper Eqs. 5-9 with Table 2), written for the
//! state `w = V alpha` in body axes (row times `V`, column over `V`), with
//! the kinematics of a trim at `alpha0` and reference attitude `Theta0`
//! (`U0 = V cos alpha0`, `W0 = V sin alpha0`):
//!
//! ```text
//! udot     = X_u u + X_w w - g cos(Theta0) theta + (X_q - W0) q + ...
//! wdot     = Z_u u + Z_w w - g sin(Theta0) theta + (U0 + Z_q) q + ...
//! hdot     = sin(Theta0) u - cos(Theta0) w + (U0 cos(Theta0) + W0 sin(Theta0)) theta
//! ```
//!
//! (in stability axes `alpha0 = 0`, `U0 = V`, `W0 = 0` and the `alpha`
//! row is the `w` row over `V`, so that with `Theta0 = 0` the longitudinal
//! block is exactly the longitudinal model's). The lateral-directional
//! rows (Eqs. 6, 8, 10 with the moments of Eqs. 12, 14, 16; rates per
//! `p b / 2V`, `r b / 2V`; moments by `qbar S b`):
//!
//! ```text
//! betadot = (Y_beta / V) beta + (g cos(Theta0) / V) phi + ((Y_p + W0) / V) p + ((Y_r - U0) / V) r + ...
//! phidot  = p + tan(Theta0) r
//! psidot  = r / cos(Theta0)
//! [Ixx -Ixz; -Ixz Izz] [pdot; rdot] = [L; N]
//! ```
//!
//! Each mode couples into the lateral rows through `CY_eta`, `Cl_eta`,
//! `Cn_eta` and their rates, and the modal rows (Eq. 17) receive the
//! lateral generalized forces `qbar S b (CQ_beta beta + CQ_p p k + CQ_r r
//! k) / M_i` (`k` the elastic rate factor). An antisymmetric control's
//! `CQ_delta` is normalized by `qbar S b`, every other control's by
//! `qbar S cbar`. These are the conventions of Schmidt's model of Geri, which
//! the paper's own lateral equations leave incomplete (docs/six-dof.md).

use super::assemble::{dims, Dim};
use super::{ModelKind, StateSpace};
use crate::vehicle::{Axes, SixDof, Symmetry, Vehicle};
use crate::Scalar;
use nalgebra::DMatrix;

/// The six-DOF state vector's layout: the one place for its index
/// arithmetic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Layout6 {
    pub altitude: bool,
    pub heading: bool,
    pub n_modes: usize,
}

impl Layout6 {
    pub const U: usize = 0;
    /// `alpha` (stability axes) or `w` (body axes).
    pub const W: usize = 1;
    pub const THETA: usize = 2;
    pub const Q: usize = 3;
    pub fn new(sd: &SixDof<impl Clone>, n_modes: usize) -> Self {
        Layout6 {
            altitude: sd.altitude,
            heading: sd.heading,
            n_modes,
        }
    }
    /// `h`, when the altitude state is on.
    pub fn h(&self) -> Option<usize> {
        self.altitude.then_some(4)
    }
    pub fn beta(&self) -> usize {
        4 + usize::from(self.altitude)
    }
    pub fn phi(&self) -> usize {
        self.beta() + 1
    }
    pub fn p(&self) -> usize {
        self.beta() + 2
    }
    pub fn r(&self) -> usize {
        self.beta() + 3
    }
    /// `psi`, when the heading state is on.
    pub fn psi(&self) -> Option<usize> {
        self.heading.then_some(self.beta() + 4)
    }
    /// Number of rigid-body states.
    pub fn rigid(&self) -> usize {
        self.beta() + 4 + usize::from(self.heading)
    }
    pub fn eta(&self, i: usize) -> usize {
        self.rigid() + i
    }
    pub fn etadot(&self, i: usize) -> usize {
        self.rigid() + self.n_modes + i
    }
    pub fn len(&self) -> usize {
        self.rigid() + 2 * self.n_modes
    }
    pub fn is_empty(&self) -> bool {
        false
    }
    /// The state names.
    pub fn names(&self, axes: Axes) -> Vec<String> {
        let mut s: Vec<String> = vec![
            "u".into(),
            match axes {
                Axes::Stability => "alpha".into(),
                Axes::Body => "w".into(),
            },
            "theta".into(),
            "q".into(),
        ];
        if self.altitude {
            s.push("h".into());
        }
        s.extend(["beta", "phi", "p", "r"].map(String::from));
        if self.heading {
            s.push("psi".into());
        }
        s.extend((1..=self.n_modes).map(|i| format!("eta_{i}")));
        s.extend((1..=self.n_modes).map(|i| format!("etadot_{i}")));
        s
    }
}

/// The trim kinematics of a six-DOF vehicle.
struct Trim<T> {
    u0: T,
    w0: T,
    sin_t: T,
    cos_t: T,
}

fn trim<T: Scalar>(sd: &SixDof<T>, v: &T) -> Trim<T> {
    let deg = std::f64::consts::PI / 180.0;
    let a0 = sd.alpha0_deg.clone() * deg;
    let t0 = sd.theta0_deg.clone() * deg;
    Trim {
        u0: v.clone() * a0.clone().cos(),
        w0: v.clone() * a0.sin(),
        sin_t: t0.clone().sin(),
        cos_t: t0.cos(),
    }
}

/// A and B of the six-DOF model (`with_modes = false`: the rigid model).
fn matrices<T: Scalar>(
    veh: &Vehicle<T>,
    sd: &SixDof<T>,
    d: &Dim<T>,
    with_modes: bool,
) -> (DMatrix<T>, DMatrix<T>, Layout6) {
    let n = if with_modes { veh.n_modes() } else { 0 };
    // the controls, then the gust input
    let nc = veh.n_controls() + 1;
    let lay = Layout6::new(sd, n);
    let ns = lay.len();
    // The longitudinal model's A and B (alpha state, gust column of its
    // alpha column), embedded: in body axes the w column of the six-DOF A,
    // without the kinematic h row.
    let (a_long, b_long) = if with_modes {
        let a = super::assemble::elastic_a(veh, d);
        let b = super::assemble::elastic_b(veh, d, &a);
        (a, b)
    } else {
        let mut a = DMatrix::<T>::zeros(4, 4);
        let mut b = DMatrix::<T>::zeros(4, nc);
        super::assemble::rigid_a(veh, d, &mut a);
        super::assemble::rigid_b(veh, d, &mut b);
        super::gust::fill_column(veh, d, &a, &mut b);
        (a, b)
    };
    // longitudinal index -> six-DOF index
    let map = |k: usize| -> usize {
        if k < 4 {
            k
        } else if k < 4 + n {
            lay.eta(k - 4)
        } else {
            lay.etadot(k - 4 - n)
        }
    };
    let mut a = DMatrix::<T>::zeros(ns, ns);
    let mut b = DMatrix::<T>::zeros(ns, nc);
    for r in 0..a_long.nrows() {
        for c in 0..a_long.ncols() {
            a[(map(r), map(c))] = a_long[(r, c)].clone();
        }
        for j in 0..nc {
            b[(map(r), j)] = b_long[(r, j)].clone();
        }
    }
    let v = d.v.clone();
    let g = d.g;
    let t = trim(sd, &v);
    let (u_, w_, th, q_) = (Layout6::U, Layout6::W, Layout6::THETA, Layout6::Q);
    // Gravity at the reference attitude (the longitudinal model: Theta0 = 0).
    a[(u_, th)] = -(t.cos_t.clone() * g);
    match sd.axes {
        Axes::Stability => {
            a[(w_, th)] = -(t.sin_t.clone() * g) / v.clone();
        }
        Axes::Body => {
            // the state w = V alpha: its row times V, its column over V
            for c in 0..ns {
                a[(w_, c)] = a[(w_, c)].clone() * v.clone();
            }
            for j in 0..nc {
                b[(w_, j)] = b[(w_, j)].clone() * v.clone();
            }
            for r in 0..ns {
                a[(r, w_)] = a[(r, w_)].clone() / v.clone();
            }
            // wdot = ... - g sin(Theta0) theta + (U0 + Z_q) q: the
            // longitudinal row holds V + Z_q
            a[(w_, th)] = -(t.sin_t.clone() * g);
            a[(w_, q_)] = a[(w_, q_)].clone() - v.clone() + t.u0.clone();
            a[(u_, q_)] = a[(u_, q_)].clone() - t.w0.clone();
        }
    }
    if let Some(h) = lay.h() {
        a[(h, u_)] = t.sin_t.clone();
        match sd.axes {
            Axes::Stability => {
                a[(h, w_)] = -(t.cos_t.clone() * v.clone());
                a[(h, th)] = t.cos_t.clone() * v.clone();
            }
            Axes::Body => {
                a[(h, w_)] = -t.cos_t.clone();
                a[(h, th)] = t.u0.clone() * t.cos_t.clone() + t.w0.clone() * t.sin_t.clone();
            }
        }
    }
    lateral_rows(veh, sd, d, &t, &lay, &mut a, &mut b);
    (a, b, lay)
}

/// The lateral-directional rows of A and B and the lateral generalized
/// forces of the modal rows.
fn lateral_rows<T: Scalar>(
    veh: &Vehicle<T>,
    sd: &SixDof<T>,
    d: &Dim<T>,
    t: &Trim<T>,
    lay: &Layout6,
    a: &mut DMatrix<T>,
    b: &mut DMatrix<T>,
) {
    let l = &sd.lateral;
    let v = d.v.clone();
    let span = veh.reference.span.clone();
    let qsb = d.qs.clone() * span.clone();
    let b2v = span.clone() / (v.clone() * 2.0);
    let (beta, phi, p, r) = (lay.beta(), lay.phi(), lay.p(), lay.r());
    let n = lay.n_modes;
    // side force per unit mass
    let ys = d.qs.clone() / d.m.clone();
    a[(beta, beta)] = ys.clone() * l.cy_beta.clone() / v.clone();
    a[(beta, phi)] = t.cos_t.clone() * d.g / v.clone();
    a[(beta, p)] = (ys.clone() * l.cy_p.clone() * b2v.clone() + t.w0.clone()) / v.clone();
    a[(beta, r)] = (ys.clone() * l.cy_r.clone() * b2v.clone() - t.u0.clone()) / v.clone();
    // phidot = p + tan(Theta0) r; psidot = r / cos(Theta0)
    a[(phi, p)] = T::one();
    a[(phi, r)] = t.sin_t.clone() / t.cos_t.clone();
    if let Some(psi) = lay.psi() {
        a[(psi, r)] = t.cos_t.clone().recip();
    }
    // [pdot; rdot] = I^-1 [L; N]: the rolling and yawing moments of a
    // column, per unit of its state, through the inverse inertia
    let det = sd.ixx.clone() * sd.izz.clone() - sd.ixz.clone() * sd.ixz.clone();
    let moments = |cl: T, cn: T| -> (T, T) {
        let lm = qsb.clone() * cl;
        let nm = qsb.clone() * cn;
        (
            (sd.izz.clone() * lm.clone() + sd.ixz.clone() * nm.clone()) / det.clone(),
            (sd.ixz.clone() * lm + sd.ixx.clone() * nm) / det.clone(),
        )
    };
    for (col, cl, cn) in [
        (beta, l.croll_beta.clone(), l.cn_beta.clone()),
        (
            p,
            l.croll_p.clone() * b2v.clone(),
            l.cn_p.clone() * b2v.clone(),
        ),
        (
            r,
            l.croll_r.clone() * b2v.clone(),
            l.cn_r.clone() * b2v.clone(),
        ),
    ] {
        let (lp, nr) = moments(cl, cn);
        a[(p, col)] = lp;
        a[(r, col)] = nr;
    }
    // modes into the lateral rows, lateral forces into the modal rows
    if n > 0 {
        for (i, mode) in veh.modes.iter().enumerate() {
            let Some(ml) = &mode.lateral else { continue };
            let (e, ed) = (lay.eta(i), lay.etadot(i));
            a[(beta, e)] = ys.clone() * ml.cy_eta.clone() / v.clone();
            a[(beta, ed)] = ys.clone() * ml.cy_etadot.clone() * d.rate.clone() / v.clone();
            let (lp, nr) = moments(ml.croll_eta.clone(), ml.cn_eta.clone());
            a[(p, e)] = lp;
            a[(r, e)] = nr;
            let (lp, nr) = moments(
                ml.croll_etadot.clone() * d.rate.clone(),
                ml.cn_etadot.clone() * d.rate.clone(),
            );
            a[(p, ed)] = lp;
            a[(r, ed)] = nr;
            let xi = qsb.clone() / mode.generalized_mass.clone();
            a[(ed, beta)] = xi.clone() * ml.cq_beta.clone();
            a[(ed, p)] = xi.clone() * ml.cq_p.clone() * d.rate.clone();
            a[(ed, r)] = xi * ml.cq_r.clone() * d.rate.clone();
        }
    }
    if let Some(cl) = veh.gust.as_ref().and_then(|g| g.lateral.as_ref()) {
        // the file's gust column, per unit w_gust (per rad of gust angle / V)
        let j = veh.n_controls();
        b[(beta, j)] = ys.clone() * cl.cy.clone() / (v.clone() * v.clone());
        let (lp, nr) = moments(cl.croll.clone(), cl.cn.clone());
        b[(p, j)] = lp / v.clone();
        b[(r, j)] = nr / v.clone();
    }
    for (j, c) in veh.controls.iter().enumerate() {
        if let Some(cl) = &c.lateral {
            b[(beta, j)] = ys.clone() * cl.cy.clone() / v.clone();
            let (lp, nr) = moments(cl.croll.clone(), cl.cn.clone());
            b[(p, j)] = lp;
            b[(r, j)] = nr;
        }
        if c.symmetry == Symmetry::Antisymmetric {
            // CQ_delta by qbar S b: the longitudinal rows hold qbar S cbar
            let ratio = span.clone() / veh.reference.chord.clone();
            for i in 0..n {
                let ed = lay.etadot(i);
                b[(ed, j)] = b[(ed, j)].clone() * ratio.clone();
            }
        }
    }
}

/// C of a six-DOF model: every rigid state; in body axes also `alpha =
/// w / U0`; `q_cb`, `theta_cb` when every mode has a pitch slope; the
/// centerbody roll rate `p_cb = p + sum roll_slope_i etadot_i`; `eta_i` and
/// `q_cb_elastic_i` (elastic model).
fn outputs<T: Scalar>(
    veh: &Vehicle<T>,
    sd: &SixDof<T>,
    lay: &Layout6,
    d: &Dim<T>,
) -> (DMatrix<T>, Vec<String>) {
    let names = lay.names(sd.axes);
    let mut rows: Vec<(String, Vec<(usize, T)>)> = (0..lay.rigid())
        .map(|k| (names[k].clone(), vec![(k, T::one())]))
        .collect();
    if sd.axes == Axes::Body {
        let t = trim(sd, &d.v);
        rows.push(("alpha".into(), vec![(Layout6::W, t.u0.recip())]));
    }
    let n = lay.n_modes;
    let slopes: Option<Vec<T>> = veh.modes.iter().map(|m| m.pitch_slope.clone()).collect();
    if let Some(sl) = &slopes {
        let mut q = vec![(Layout6::Q, T::one())];
        let mut th = vec![(Layout6::THETA, T::one())];
        for (i, s) in sl.iter().enumerate().take(n) {
            q.push((lay.etadot(i), s.clone()));
            th.push((lay.eta(i), s.clone()));
        }
        rows.push(("q_cb".into(), q));
        rows.push(("theta_cb".into(), th));
    }
    // the centerbody roll rate: p plus the modes' roll rotation rates there
    let mut p_cb = vec![(lay.p(), T::one())];
    for (i, m) in veh.modes.iter().enumerate().take(n) {
        if let Some(l) = &m.lateral {
            p_cb.push((lay.etadot(i), l.roll_slope.clone()));
        }
    }
    rows.push(("p_cb".into(), p_cb));
    for i in 0..n {
        rows.push((format!("eta_{}", i + 1), vec![(lay.eta(i), T::one())]));
    }
    if let Some(sl) = &slopes {
        for (i, s) in sl.iter().enumerate().take(n) {
            rows.push((
                format!("q_cb_elastic_{}", i + 1),
                vec![(lay.etadot(i), s.clone())],
            ));
        }
    }
    let mut c = DMatrix::<T>::zeros(rows.len(), lay.len());
    for (k, (_, entries)) in rows.iter().enumerate() {
        for (col, x) in entries {
            c[(k, *col)] = x.clone();
        }
    }
    (c, rows.into_iter().map(|(n, _)| n).collect())
}

/// The six-DOF rigid (`with_modes = false`) or fully elastic model of a
/// vehicle with a `[six_dof]` section.
pub fn model<T: Scalar>(veh: &Vehicle<T>, sd: &SixDof<T>, with_modes: bool) -> StateSpace<T> {
    let d = dims(veh);
    let (a, b, lay) = matrices(veh, sd, &d, with_modes);
    let (c, outputs) = outputs(veh, sd, &lay, &d);
    let ny = c.nrows();
    StateSpace {
        kind: if with_modes {
            ModelKind::Elastic
        } else {
            ModelKind::Rigid
        },
        a,
        b,
        c,
        d: DMatrix::zeros(ny, veh.n_controls() + 1),
        states: lay.names(sd.axes),
        inputs: super::gust::input_names(veh),
        outputs,
        speed: d.v.clone(),
        density: veh.density(),
    }
}

/// The rolling moments of a steady roll (single degree of freedom, `beta
/// = r = 0`), per unit of roll rate `p` (rad/s) and of each control (rad):
/// the moment `L` itself, read from the `p` and `r` rows of the model as
/// `L_x = Ixx A[p, x] - Ixz A[r, x]` (the rows hold `I^-1 [L; N]`).
#[derive(Debug, Clone, PartialEq)]
pub struct RollMoments<T> {
    /// `L_p`, per rad/s.
    pub l_p: T,
    /// `L_delta_j`, per rad, one per control.
    pub l_delta: Vec<T>,
}

/// The rolling moments of [`RollMoments`] of the rigid model (`kind =
/// Rigid`) or of the static-elastically adjusted one (`Elastic` or `Sea`:
/// a steady roll has `etadot = etaddot = 0`, which is the SEA
/// residualization, paper Eqs. 28-41); with `[[feedback]]` loops, closed.
pub fn roll_moments<T: Scalar>(
    veh: &Vehicle<T>,
    kind: ModelKind,
) -> Result<RollMoments<T>, super::ModelError> {
    let Some(sd) = &veh.six_dof else {
        return Err(super::ModelError::NotSixDof {
            what: "a steady roll".into(),
        });
    };
    let kind = match kind {
        ModelKind::Elastic | ModelKind::Sea if veh.n_modes() > 0 => ModelKind::Sea,
        _ => ModelKind::Rigid,
    };
    let m = super::assemble(veh, kind)?;
    let lay = Layout6::new(sd, 0);
    let (p, r) = (lay.p(), lay.r());
    let moment = |row_p: T, row_r: T| sd.ixx.clone() * row_p - sd.ixz.clone() * row_r;
    Ok(RollMoments {
        l_p: moment(m.a[(p, p)].clone(), m.a[(r, p)].clone()),
        l_delta: (0..veh.n_controls())
            .map(|j| moment(m.b[(p, j)].clone(), m.b[(r, j)].clone()))
            .collect(),
    })
}

/// Steady roll power of control `j`: `p b / 2V` per rad of deflection,
/// `-(b / 2V) L_delta / L_p` (= `-Cl_delta / Cl_p` with both rolling-moment
/// derivatives adjusted as in [`roll_moments`]).
pub fn roll_power<T: Scalar>(
    veh: &Vehicle<T>,
    kind: ModelKind,
    j: usize,
) -> Result<T, super::ModelError> {
    let rm = roll_moments(veh, kind)?;
    let b2v = veh.reference.span.clone() / (veh.flight.speed.clone() * 2.0);
    Ok(-(b2v * rm.l_delta[j].clone()) / rm.l_p)
}

/// The adjusted rolling-moment coefficient of control `j`, `Cl_delta =
/// L_delta / (qbar S b)` (the quantity whose zero is control reversal).
pub fn rolling_coefficient<T: Scalar>(
    veh: &Vehicle<T>,
    kind: ModelKind,
    j: usize,
) -> Result<T, super::ModelError> {
    let rm = roll_moments(veh, kind)?;
    let qsb = super::dynamic_pressure(veh.density(), veh.flight.speed.clone())
        * veh.reference.area.clone()
        * veh.reference.span.clone();
    Ok(rm.l_delta[j].clone() / qsb)
}
