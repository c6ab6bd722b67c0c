//! Reverse pass of the `B` and `C` assembly, and of the SEA residualization
//! of `B` and `C`: what outputs that read the input and output matrices
//! (residues, paper Eq. 46) need on top of [`super::adjoint`]'s `A`.
//!
//! A cotangent [`Cotangent`] holds real `G_A, G_B, G_C` on one model's
//! `A, B, C`; `phi = <G_A, A> + <G_B, B> + <G_C, C>`. The local
//! coefficients of `B` and `C` ([`is_io_local`]) are the control
//! derivatives `controls[j].CL, CD, CM` (rigid rows of `B`, Eqs. 11-15),
//! the modal control forces `modes[i].CQ_delta[j]` (`B`, Sec. III.B.1, with
//! `Xi = qbar S cbar / M_i`, so `generalized_mass` also gets a share) and
//! the pitch slopes `modes[i].pitch_slope` (`C`, Eq. 48). Every other
//! parameter acts through the dimensional factors and is differentiated
//! forward, as for `A` ([`contract_model`]).
//!
//! SEA (Eqs. 30-41), with `X = A_eta^-1 A_ER`, `K = A_eta^-1 B_E`,
//! `Y = A_Reta A_eta^-1`, `Z = C_eta A_eta^-1`:
//!
//! ```text
//! A_SEA = A_R - A_Reta X,  B_SEA = B_R - A_Reta K,  C_SEA = C_R - C_eta X
//! G_R    = G_A                  G_BR = G_B     G_CR   = G_C
//! G_Reta = -G_A X^T - G_B K^T   G_BE = -Y^T G_B  G_Ceta = -G_C X^T
//! G_ER   = -Y^T G_A - Z^T G_C
//! G_eta  = Y^T (G_A X^T + G_B K^T) + Z^T G_C X^T
//! ```
//!
//! (`G_C` on the rows the SEA model keeps; the elastic-rate outputs it
//! drops get 0). Checked against dual assembly and central differences in
//! `tests/residue_adjoint.rs`.

use super::adjoint::{is_local, LocalBars, Slot};
use super::{ModelError, ModelKind, StateLayout, StateSpace};
use crate::vehicle::{ParamPath, Vehicle};
use crate::Scalar;
use nalgebra::DMatrix;

/// Real cotangents on a model's `A`, `B` and `C`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cotangent {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
}

/// Whether a registry parameter is a local coefficient of `B` or `C`.
pub fn is_io_local(path: ParamPath) -> bool {
    matches!(
        path,
        ParamPath::Control(_, "CL" | "CD" | "CM")
            | ParamPath::ModeEntry(_, "CQ_delta", _)
            | ParamPath::Mode(_, "pitch_slope")
    )
}

/// Whether the reverse pass gives the cotangent of `path` for a
/// [`Cotangent`] with `B` and `C` parts ([`is_local`] or [`is_io_local`]).
pub fn is_local_io(path: ParamPath) -> bool {
    is_local(path) || is_io_local(path)
}

/// Cotangents of the `B` / `C` coefficients.
pub(super) struct IoBars {
    /// `[CL, CD, CM]` per control.
    controls: Vec<[f64; 3]>,
    cq_delta: Vec<Vec<f64>>,
    pitch_slope: Vec<f64>,
}

impl IoBars {
    pub(super) fn at(&self, slot: Slot) -> f64 {
        match slot {
            Slot::Control(j, k) => self.controls.get(j).map_or(0.0, |c| c[k.min(2)]),
            Slot::CqDelta(i, j) => self
                .cq_delta
                .get(i)
                .and_then(|r| r.get(j))
                .copied()
                .unwrap_or(0.0),
            Slot::Slope(i) => self.pitch_slope.get(i).copied().unwrap_or(0.0),
            _ => 0.0,
        }
    }
}

/// A cotangent on the open-loop model `open` of `veh` (rigid or fully
/// elastic, [`super::adjoint::open_kind`]) as local-coefficient cotangents:
/// [`super::adjoint::local_bars`] of `G_A` plus the `B` and `C`
/// coefficients' (adjoint of `rigid_b`, `elastic_b`, `elastic_outputs` in
/// assemble.rs).
pub fn local_bars_io(
    veh: &Vehicle<f64>,
    open: &StateSpace<f64>,
    g: &Cotangent,
) -> Result<LocalBars, ModelError> {
    let (ns, nu) = open.b.shape();
    if g.b.shape() != (ns, nu) || g.c.shape() != open.c.shape() || nu != veh.n_controls() + 1 {
        return Err(ModelError::CotangentShape {
            rows: g.b.nrows(),
            cols: g.b.ncols(),
            expected: ns,
        });
    }
    let d = super::assemble::dims(veh);
    let mv = d.m * d.v;
    let gb = &g.b;
    // the controls' columns; the gust column (last, model::gust) is the
    // alpha column of A over V by default: its cotangent joins G_A's
    // (outside the kinematic rows theta and eta, which are 0); the file's
    // [gust] coefficients are not local (forward blocks) but its modal rows
    // hold Xi = qSc / M_i (below)
    let nc = veh.n_controls();
    let n_rows_modes = (ns - StateLayout::RIGID) / 2;
    let mut bars = if veh.gust.is_none() {
        let mut ga = g.a.clone();
        let kinematic = |r: usize| {
            r == StateLayout::THETA
                || (StateLayout::RIGID..StateLayout::RIGID + n_rows_modes).contains(&r)
        };
        for r in (0..ns).filter(|r| !kinematic(*r)) {
            ga[(r, StateLayout::ALPHA)] += gb[(r, nc)] / d.v;
        }
        super::adjoint::local_bars(veh, &ga)?
    } else {
        super::adjoint::local_bars(veh, &g.a)?
    };
    // rigid_b: b[0,j] = -qS CD / m, b[1,j] = -qS CL / (m V), b[3,j] = qSc CM / Iyy
    let controls = (0..nc)
        .map(|j| {
            [
                gb[(1, j)] * (-d.qs / mv),
                gb[(0, j)] * (-d.qs / d.m),
                gb[(3, j)] * (d.qsc / d.iyy),
            ]
        })
        .collect();
    let elastic = open.kind == ModelKind::Elastic;
    let n = if elastic { veh.n_modes() } else { 0 };
    let layout = StateLayout::new(n);
    let mut cq_delta = vec![vec![0.0; nc]; n];
    let mut pitch_slope = vec![0.0; n];
    let row = |name: &str| open.outputs.iter().position(|o| o == name);
    let (q_cb, theta_cb) = (row("q_cb"), row("theta_cb"));
    for (i, mode) in veh.modes.iter().enumerate().take(n) {
        // elastic_b: b[etadot_i, j] = Xi CQ_delta[j], Xi = qSc / M_i
        let r = layout.etadot(i);
        let xi = d.qsc / mode.generalized_mass;
        let mut xi_bar = 0.0;
        for j in 0..nc {
            cq_delta[i][j] = gb[(r, j)] * xi;
            xi_bar += gb[(r, j)] * mode.cq_delta[j];
        }
        if veh.gust.is_some() {
            xi_bar += gb[(r, nc)] * mode.cq_gust / d.v;
        }
        if let Some(b) = bars.modes.get_mut(i) {
            b.generalized_mass += xi_bar * (-xi / mode.generalized_mass);
        }
        // elastic_outputs: q_cb (etadot_i), theta_cb (eta_i), q_cb_elastic_i (etadot_i)
        let mut s = 0.0;
        if let Some(k) = q_cb {
            s += g.c[(k, layout.etadot(i))];
        }
        if let Some(k) = theta_cb {
            s += g.c[(k, layout.eta(i))];
        }
        if let Some(k) = row(&format!("q_cb_elastic_{}", i + 1)) {
            s += g.c[(k, layout.etadot(i))];
        }
        pitch_slope[i] = s;
    }
    bars.io = Some(IoBars {
        controls,
        cq_delta,
        pitch_slope,
    });
    Ok(bars)
}

/// `<G_A, A> + <G_B, B> + <G_C, C>` of a model in `T`.
pub fn contract_model<T: Scalar>(g: &Cotangent, m: &StateSpace<T>) -> T {
    super::adjoint::contract(&g.a, &m.a)
        + super::adjoint::contract(&g.b, &m.b)
        + super::adjoint::contract(&g.c, &m.c)
}

/// A cotangent on the model of `kind` carried to the open-loop model
/// `open` (the rigid model for `Rigid`, the fully elastic one otherwise):
/// the identity but for SEA (module docs).
pub fn open_cotangent_io(
    open: &StateSpace<f64>,
    kind: ModelKind,
    n: usize,
    g: &Cotangent,
) -> Result<Cotangent, ModelError> {
    if kind != ModelKind::Sea {
        return Ok(g.clone());
    }
    if n == 0 {
        return Err(ModelError::NoModes);
    }
    let layout = StateLayout::new(n);
    let ns = layout.len();
    let r = StateLayout::RIGID;
    let nc = open.b.ncols();
    let keep: Vec<usize> = open
        .outputs
        .iter()
        .enumerate()
        .filter(|(_, o)| !o.starts_with("q_cb_elastic_"))
        .map(|(k, _)| k)
        .collect();
    let shape_ok = open.a.shape() == (ns, ns)
        && g.a.shape() == (r, r)
        && g.b.shape() == (r, nc)
        && g.c.shape() == (keep.len(), r);
    if !shape_ok {
        return Err(ModelError::CotangentShape {
            rows: g.a.nrows(),
            cols: g.a.ncols(),
            expected: r,
        });
    }
    let (eta, etadot) = (layout.eta(0), layout.etadot(0));
    let a = &open.a;
    let a_r_eta = a.view((0, eta), (r, n));
    let a_er = a.view((etadot, 0), (n, r)).clone_owned();
    let a_eta = a.view((etadot, eta), (n, n)).clone_owned();
    let b_e = open.b.rows(etadot, n).clone_owned();
    let c_eta = open.c.columns(eta, n);
    let singular = || ModelError::SingularResidualization {
        rcond: 0.0,
        speed: open.speed,
    };
    let lu = a_eta.clone().lu();
    let x = lu.solve(&a_er).ok_or_else(singular)?;
    let k = lu.solve(&b_e).ok_or_else(singular)?;
    let lut = a_eta.transpose().lu();
    let yt = lut.solve(&a_r_eta.transpose()).ok_or_else(singular)?; // n x 4
    let zt = lut.solve(&c_eta.transpose()).ok_or_else(singular)?; // n x ny
                                                                  // G_C on every row of the elastic C (dropped rows: 0)
    let mut gc = DMatrix::<f64>::zeros(open.c.nrows(), r);
    for (row, &kept) in keep.iter().enumerate() {
        gc.row_mut(kept).copy_from(&g.c.row(row));
    }
    let gxt = &g.a * x.transpose() + &g.b * k.transpose(); // 4 x n
    let gcxt = &gc * x.transpose(); // ny x n
    let mut ga = DMatrix::<f64>::zeros(ns, ns);
    ga.view_mut((0, 0), (r, r)).copy_from(&g.a);
    ga.view_mut((0, eta), (r, n)).copy_from(&(-&gxt));
    ga.view_mut((etadot, 0), (n, r))
        .copy_from(&(-(&yt * &g.a) - &zt * &gc));
    ga.view_mut((etadot, eta), (n, n))
        .copy_from(&(&yt * &gxt + &zt * &gcxt));
    let mut gb = DMatrix::<f64>::zeros(ns, nc);
    gb.view_mut((0, 0), (r, nc)).copy_from(&g.b);
    gb.view_mut((etadot, 0), (n, nc))
        .copy_from(&(-(&yt * &g.b)));
    let mut gco = DMatrix::<f64>::zeros(open.c.nrows(), ns);
    gco.view_mut((0, 0), (open.c.nrows(), r)).copy_from(&gc);
    gco.view_mut((0, eta), (open.c.nrows(), n))
        .copy_from(&(-gcxt));
    Ok(Cotangent {
        a: ga,
        b: gb,
        c: gco,
    })
}
