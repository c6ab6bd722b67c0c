//! Reverse (adjoint) pass of the state-matrix assembly: for a fixed real
//! cotangent `G` on a model's `A`, the gradient of `phi = <G, A> =
//! sum_kl G_kl A_kl` with respect to every coefficient of the vehicle at
//! once, at the cost of one assembly.
//!
//! Why: a simple eigenvalue's derivative is `d lambda = sum_kl P_kl dA_kl`
//! with `P = w^T v^T / (w v)` (no conjugation,
//! [`crate::linalg::FirstOrder`]), so the derivative of any real function
//! of `lambda` (a pole's `wn`, `zeta`, ...; a flutter point's speed by the
//! implicit function theorem) is `<G, dA/dp>` for a real `G` built from `P`.
//! Forward mode pays one dual assembly per block of 16 parameters; this
//! pass pays one reverse sweep for all of them.
//!
//! Split of the parameters (no `[[feedback]]` loops, tables not derived from
//! a geometry; [`applies`]):
//!
//! - **local** coefficients ([`is_local`]): the rigid derivatives
//!   `CL_alpha, CL_q, CM_alpha, CM_q, CD_0, CD_alpha, CD_q` and the modal
//!   data `frequency_hz, damping, generalized_mass, CL_eta, CL_etadot,
//!   CM_eta, CM_etadot, CQ_alpha, CQ_q, CQ_eta[j], CQ_etadot[j]`. Each
//!   appears in a few entries of `A` (paper Eq. 24, Table 2), times the
//!   dimensional factors of the flight condition. Their cotangents are
//!   written out by hand below ([`local_cotangent`]), entry by entry of
//!   `rigid_a` / `elastic_a` in `assemble.rs`: `O(n^2)` f64 work.
//! - **everything else** that reaches `A` (speed, density or altitude,
//!   mass, `Iyy`, area, chord) acts only through the handful of
//!   dimensional factors (`qbar S`, `qbar S cbar`, `m`, `Iyy`, `V`,
//!   `cbar/2V`, the elastic rate factor, the trim `CL`). These few
//!   parameters are differentiated forward: `phi` with the open-loop `A`
//!   assembled in dual numbers seeded only with them, contracted with `G`
//!   ([`contract`]). Their number does not grow with the number of modes.
//!
//! SEA (paper Eqs. 30-36): `A_SEA = A_R - A_Reta X`, `X = A_eta^-1 A_ER`,
//! `Y = A_Reta A_eta^-1`, so `dA_SEA = dA_R - dA_Reta X - Y dA_ER + Y dA_eta X`
//! and a cotangent `G` on `A_SEA` is the cotangent on the elastic `A`
//! ([`residualization_adjoint`])
//!
//! ```text
//! G_R = G,  G_Reta = -G X^T,  G_ER = -Y^T G,  G_eta = Y^T G X^T.
//! ```
//!
//! Checked against dual-number assembly and finite differences in
//! `tests/adjoint_gradients.rs` (3 and 10 modes, all three models).

use super::assemble::{dims, Dim};
use super::{ModelError, ModelKind, StateLayout};
use crate::vehicle::{names, ParamPath, Vehicle};
use crate::Scalar;
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Whether the reverse pass applies to `veh`: no `[[feedback]]` loops
/// (they bring `B`, `C` and `D` into `A`) and tables not derived from a
/// geometry (then the local coefficients are outputs of the aero layer,
/// not parameters).
pub fn applies(veh: &Vehicle<f64>) -> bool {
    veh.feedback.is_empty()
        && !veh.derives_from_geometry()
        && veh.six_dof.is_none()
        && veh.accelerometers.is_empty()
        && veh.loads.is_empty()
}

/// Whether a registry parameter is a local coefficient whose cotangent
/// [`local_cotangent`] returns (see the module docs): a rigid or modal row
/// of the table of names that reaches `A` ([`names::Reach::A`]).
pub fn is_local(path: ParamPath) -> bool {
    a_row(path).is_some()
}

/// The table row of a coefficient that reaches `A` (rigid, modal or a
/// modal array entry), with its index in its table.
fn a_row(path: ParamPath) -> Option<usize> {
    if matches!(path, ParamPath::Control(..)) {
        return None;
    }
    names::coefficient(path)
        .filter(|c| c.reach == names::Reach::A)
        .and(names::row(path))
}

/// The model whose `A` the open-loop cotangent lives on: the rigid `A` for
/// the rigid model, the fully elastic `A` for the elastic and SEA models.
pub fn open_kind(kind: ModelKind) -> ModelKind {
    match kind {
        ModelKind::Rigid => ModelKind::Rigid,
        ModelKind::Elastic | ModelKind::Sea => ModelKind::Elastic,
    }
}

/// A cotangent `G` on the `A` of model `kind` carried back to the open-loop
/// `A` of [`open_kind`] (identity except for SEA, where
/// [`residualization_adjoint`] is applied). `a_open` is that f64 matrix.
pub fn open_cotangent(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    a_open: &DMatrix<f64>,
    g: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ModelError> {
    match kind {
        ModelKind::Rigid | ModelKind::Elastic => {
            if g.shape() != a_open.shape() {
                return Err(shape_error(g, a_open.nrows()));
            }
            Ok(g.clone())
        }
        ModelKind::Sea => residualization_adjoint(a_open, veh.n_modes(), g, veh.flight.speed),
    }
}

fn shape_error(g: &DMatrix<f64>, expected: usize) -> ModelError {
    ModelError::CotangentShape {
        rows: g.nrows(),
        cols: g.ncols(),
        expected,
    }
}

/// The adjoint of the residualization (module docs): `a` is the fully
/// elastic f64 `A` with `n` modes, `g` a 4x4 cotangent on `A_SEA`; returns
/// the cotangent on `a` (zero outside the four blocks the SEA model reads).
pub fn residualization_adjoint(
    a: &DMatrix<f64>,
    n: usize,
    g: &DMatrix<f64>,
    speed: f64,
) -> Result<DMatrix<f64>, ModelError> {
    if n == 0 {
        return Err(ModelError::NoModes);
    }
    let layout = StateLayout::new(n);
    let ns = layout.len();
    if a.shape() != (ns, ns) {
        return Err(shape_error(a, ns));
    }
    if g.shape() != (StateLayout::RIGID, StateLayout::RIGID) {
        return Err(shape_error(g, StateLayout::RIGID));
    }
    let (eta, etadot) = (layout.eta(0), layout.etadot(0));
    let r = StateLayout::RIGID;
    let a_r_eta = a.view((0, eta), (r, n));
    let a_er = a.view((etadot, 0), (n, r)).clone_owned();
    let a_eta = a.view((etadot, eta), (n, n)).clone_owned();
    let singular = || ModelError::SingularResidualization { rcond: 0.0, speed };
    let lu = a_eta.clone().lu();
    // X = A_eta^-1 A_ER (n x 4); Y^T = A_eta^-T A_Reta^T (n x 4).
    let x = lu.solve(&a_er).ok_or_else(singular)?;
    let yt = a_eta
        .transpose()
        .lu()
        .solve(&a_r_eta.transpose())
        .ok_or_else(singular)?;
    let mut out = DMatrix::<f64>::zeros(ns, ns);
    out.view_mut((0, 0), (r, r)).copy_from(g);
    let gxt = g * x.transpose(); // 4 x n
    out.view_mut((0, eta), (r, n)).copy_from(&(-&gxt));
    out.view_mut((etadot, 0), (n, r)).copy_from(&(-(&yt * g)));
    out.view_mut((etadot, eta), (n, n)).copy_from(&(&yt * &gxt));
    Ok(out)
}

/// `sum_kl G_kl A_kl` in `T` (only the non-zero entries of `G` are read).
pub fn contract<T: Scalar>(g: &DMatrix<f64>, a: &DMatrix<T>) -> T {
    debug_assert_eq!(g.shape(), a.shape());
    let mut acc = T::zero();
    for (x, &w) in a.iter().zip(g.iter()) {
        if w != 0.0 {
            acc += x.clone() * w;
        }
    }
    acc
}

/// The gradient of `phi = <g, A_open(veh)>` with respect to every local
/// coefficient ([`is_local`]), as a vehicle of cotangents (0 in every other
/// field). `g` lives on the open-loop `A` of [`open_kind`]: 4x4 for the
/// rigid model (then only the rigid coefficients are read), the elastic
/// size otherwise. Each line is the derivative of one assignment of
/// `rigid_a` / `elastic_a` (assemble.rs; paper Eqs. 5-17, Table 2).
pub fn local_cotangent(veh: &Vehicle<f64>, g: &DMatrix<f64>) -> Result<Vehicle<f64>, ModelError> {
    let bars = local_bars(veh, g)?;
    Ok(veh.map_fields(&mut |path, _| bars.get(path).unwrap_or(0.0)))
}

/// [`local_cotangent`] without building a vehicle: the cotangents by
/// [`ParamPath`] ([`LocalBars::get`]), what the evaluation path reads.
pub fn local_bars(veh: &Vehicle<f64>, g: &DMatrix<f64>) -> Result<LocalBars, ModelError> {
    let n = veh.n_modes();
    let layout = StateLayout::new(n);
    let elastic = g.shape() == (layout.len(), layout.len());
    if !elastic && g.shape() != (StateLayout::RIGID, StateLayout::RIGID) {
        return Err(shape_error(g, layout.len()));
    }
    let d: Dim<f64> = dims(veh);
    let mv = d.m * d.v;
    // Rigid block A_R (rigid_a).
    let rig = RigidBar {
        cd_0: g[(0, 0)] * (-2.0 * d.qs / mv) + g[(1, 1)] * (-d.qs / mv),
        cd_alpha: g[(0, 1)] * (-d.qs / d.m),
        cd_q: g[(0, 3)] * (-d.qs * d.c2v / d.m),
        cl_alpha: g[(1, 1)] * (-d.qs / mv),
        cl_q: g[(1, 3)] * (-d.qs * d.c2v / mv),
        cm_alpha: g[(3, 1)] * (d.qsc / d.iyy),
        cm_q: g[(3, 3)] * (d.qsc * d.c2v / d.iyy),
    };

    let mut modes = vec![ModeBar::new(n); if elastic { n } else { 0 }];
    let (eta, etadot) = (layout.eta(0), layout.etadot(0));
    for (i, (mode, bar)) in veh.modes.iter().zip(modes.iter_mut()).enumerate() {
        // Rows alpha and q, columns eta_i and etadot_i (Eqs. 13, 15).
        bar.cl_eta = g[(1, eta + i)] * (-d.qs / mv);
        bar.cl_etadot = g[(1, etadot + i)] * (-d.qs * d.rate / mv);
        bar.cm_eta = g[(3, eta + i)] * (d.qsc / d.iyy);
        bar.cm_etadot = g[(3, etadot + i)] * (d.qsc * d.rate / d.iyy);
        // Modal row (Eq. 17): every entry is xi * coefficient, xi = qbar S
        // cbar / M_i, plus -w^2 and -2 zeta w on the diagonal blocks.
        let row = etadot + i;
        let xi = d.qsc / mode.generalized_mass;
        let w = mode.frequency_hz * (2.0 * PI);
        let mut xi_bar = 0.0;
        bar.cq_alpha = g[(row, 1)] * xi;
        xi_bar += g[(row, 1)] * mode.cq_alpha;
        bar.cq_q = g[(row, 3)] * xi * d.rate;
        xi_bar += g[(row, 3)] * mode.cq_q * d.rate;
        for j in 0..n {
            let (ge, gd) = (g[(row, eta + j)], g[(row, etadot + j)]);
            bar.cq_eta[j] = ge * xi;
            bar.cq_etadot[j] = gd * xi * d.rate;
            xi_bar += ge * mode.cq_eta[j] + gd * mode.cq_etadot[j] * d.rate;
        }
        let (ge, gd) = (g[(row, eta + i)], g[(row, etadot + i)]);
        // a -= w^2 and a -= 2 zeta w
        let w_bar = ge * (-2.0 * w) + gd * (-2.0 * mode.damping);
        bar.damping = gd * (-2.0 * w);
        bar.frequency_hz = w_bar * (2.0 * PI);
        bar.generalized_mass = xi_bar * (-xi / mode.generalized_mass);
    }
    Ok(LocalBars {
        rig,
        modes,
        io: None,
    })
}

/// Cotangents of the rigid coefficients.
struct RigidBar {
    cl_alpha: f64,
    cl_q: f64,
    cm_alpha: f64,
    cm_q: f64,
    cd_0: f64,
    cd_alpha: f64,
    cd_q: f64,
}

/// Cotangents of one mode's coefficients.
#[derive(Clone)]
pub(super) struct ModeBar {
    frequency_hz: f64,
    damping: f64,
    pub(super) generalized_mass: f64,
    cl_eta: f64,
    cl_etadot: f64,
    cm_eta: f64,
    cm_etadot: f64,
    cq_alpha: f64,
    cq_q: f64,
    cq_eta: Vec<f64>,
    cq_etadot: Vec<f64>,
}

impl ModeBar {
    fn new(n: usize) -> Self {
        ModeBar {
            frequency_hz: 0.0,
            damping: 0.0,
            generalized_mass: 0.0,
            cl_eta: 0.0,
            cl_etadot: 0.0,
            cm_eta: 0.0,
            cm_etadot: 0.0,
            cq_alpha: 0.0,
            cq_q: 0.0,
            cq_eta: vec![0.0; n],
            cq_etadot: vec![0.0; n],
        }
    }
}

/// The cotangents of the local coefficients of one vehicle (rigid, modal,
/// and with [`super::adjoint_io::local_bars_io`] the `B` / `C` ones).
pub struct LocalBars {
    rig: RigidBar,
    pub(super) modes: Vec<ModeBar>,
    /// Cotangents of the coefficients that enter `B` and `C` only.
    pub(super) io: Option<super::adjoint_io::IoBars>,
}

/// Where a local coefficient's cotangent sits in a [`LocalBars`]: resolve
/// the registry paths once ([`LocalBars::slot`]), read many cotangents by
/// index ([`LocalBars::at`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// `rigid.CL_alpha, CL_q, CM_alpha, CM_q, CD_0, CD_alpha, CD_q`.
    Rigid(usize),
    /// `modes[i].frequency_hz, damping, generalized_mass, CL_eta,
    /// CL_etadot, CM_eta, CM_etadot, CQ_alpha, CQ_q`.
    Mode(usize, usize),
    /// `modes[i].CQ_eta[j]` (`false`) or `CQ_etadot[j]` (`true`).
    Entry(usize, bool, usize),
    /// `controls[j].CL, CD, CM` (`B` only).
    Control(usize, usize),
    /// `modes[i].CQ_delta[j]` (`B` only).
    CqDelta(usize, usize),
    /// `modes[i].pitch_slope` (`C` only).
    Slope(usize),
}

impl LocalBars {
    /// The slot of a local coefficient (of `A`, or of `B` / `C`:
    /// [`super::adjoint_io::is_io_local`]); `None` for any other parameter.
    pub fn slot(path: ParamPath) -> Option<Slot> {
        Some(match path {
            ParamPath::Field(_) => Slot::Rigid(a_row(path)?),
            ParamPath::Mode(i, "pitch_slope") => Slot::Slope(i),
            ParamPath::Mode(i, _) => Slot::Mode(i, a_row(path)?),
            // the arrays in table order: CQ_eta, CQ_etadot (A), CQ_delta (B)
            ParamPath::ModeEntry(i, _, j) => match names::row(path)? {
                0 => Slot::Entry(i, false, j),
                1 => Slot::Entry(i, true, j),
                _ => Slot::CqDelta(i, j),
            },
            ParamPath::Control(j, _) => Slot::Control(j, names::row(path)?),
            _ => return None,
        })
    }

    /// The cotangent in `slot` (0 for a slot this pass did not reach: a
    /// rigid-model cotangent has no mode entries, an `A`-only one no `B` /
    /// `C` entries).
    pub fn at(&self, slot: Slot) -> f64 {
        let rig = &self.rig;
        let mode = |i: usize| self.modes.get(i);
        match slot {
            Slot::Rigid(k) => [
                rig.cl_alpha,
                rig.cl_q,
                rig.cm_alpha,
                rig.cm_q,
                rig.cd_0,
                rig.cd_alpha,
                rig.cd_q,
            ]
            .get(k)
            .copied()
            .unwrap_or(0.0),
            Slot::Mode(i, k) => mode(i).map_or(0.0, |b| match k {
                0 => b.frequency_hz,
                1 => b.damping,
                2 => b.generalized_mass,
                3 => b.cl_eta,
                4 => b.cl_etadot,
                5 => b.cm_eta,
                6 => b.cm_etadot,
                7 => b.cq_alpha,
                _ => b.cq_q,
            }),
            Slot::Entry(i, dot, j) => mode(i).map_or(0.0, |b| {
                let v = if dot { &b.cq_etadot } else { &b.cq_eta };
                v.get(j).copied().unwrap_or(0.0)
            }),
            Slot::Control(..) | Slot::CqDelta(..) | Slot::Slope(..) => {
                self.io.as_ref().map_or(0.0, |io| io.at(slot))
            }
        }
    }

    /// The cotangent of the parameter at `path`; `None` for a parameter
    /// that is not local (its derivative comes from elsewhere).
    pub fn get(&self, path: ParamPath) -> Option<f64> {
        Self::slot(path).map(|s| self.at(s))
    }
}

/// A vehicle of per-field numbers (e.g. [`local_cotangent`]'s) as a vector
/// in registry order ([`Vehicle::param_paths`] of `veh`, whose derived
/// fields are skipped).
pub fn registry_vector(veh: &Vehicle<f64>, bar: &Vehicle<f64>) -> Vec<f64> {
    let mask = veh.derived_mask();
    let mut out = Vec::new();
    bar.map_fields(&mut |path, x| {
        if !mask.is_derived(path) {
            out.push(*x);
        }
    });
    out
}
