//! The trim problem at one speed as linear algebra over the trim variables
//! `z = [alpha, delta_1 .. delta_m]` (rad).
//!
//! Level flight, stability axes, `q = 0`, `etadot = 0`:
//! - lift = weight: `CL(z) = W / (qbar S)` with
//!   `CL = CL_0 + CL_alpha alpha + sum_j CL_delta_j delta_j + sum_i CL_eta_i eta_i`;
//! - zero pitching moment: `CM(z) = 0`, the same form;
//! - static modal equilibrium (paper Eq. 17 with `etaddot = etadot = 0`, the
//!   residualization of Eqs. 28-30): `M_i omega_i^2 eta_i = qbar S cbar
//!   (CQ_0,i + CQ_alpha,i alpha + sum_j CQ_delta,ij delta_j + sum_k CQ_eta,ik eta_k)`,
//!   i.e. `K eta = CQ_0 + CQ_alpha alpha + CQ_delta delta` with
//!   `K = diag(M_i omega_i^2 / (qbar S cbar)) - CQ_eta`, so eta is eliminated
//!   exactly: `eta = E z + e0`.
//!
//! Drag: without a geometry, the tables' linear drag
//! `CD_0 + CD_alpha alpha + sum_j CD_j delta_j` (an LP). With a geometry
//! (whether the models use its derivatives or the tables), the profile drag
//! `CD_0` plus the aero layer's induced drag `x^T H x` over
//! `x = [alpha, flaps, eta]` (the modes' lift as an equivalent incidence
//! when they have no shapes, [`DragModel::of`]): the tables' `CD_alpha` and the
//! flap controls' `CD` are slopes of that same induced drag at one
//! condition (`2 H[delta, alpha] alpha_0` for a flap), so they are not added
//! again (added, their linear terms would make the drag fall without bound
//! along a deflection); controls without a flap keep their tabulated `CD`.

use super::TrimError;
use crate::aero::AeroDerivatives;
use crate::model::ModelKind;
use crate::vehicle::Vehicle;
use nalgebra::{DMatrix, DVector};

/// The induced-drag model of a vehicle: the quadratic form and where each of
/// its inputs sits in `[alpha, controls, eta]`.
#[derive(Debug, Clone)]
pub struct DragModel {
    /// `H` over the aero layer's inputs `[alpha, flap controls, eta]`.
    pub h: DMatrix<f64>,
    /// Control index of each flap input of `H` (rows `1..=n_flaps`).
    pub flap_controls: Vec<usize>,
    /// Number of mode inputs of `H` (after the flaps).
    pub n_modes: usize,
}

impl DragModel {
    /// The induced-drag model of a vehicle with a geometry, whether its
    /// models use the geometry's derivatives or tables (`None` without a
    /// geometry: drag from the tables only).
    pub fn of(veh: &Vehicle<f64>) -> Result<Option<(DragModel, AeroDerivatives<f64>)>, TrimError> {
        if veh.geometry.is_none() {
            return Ok(None);
        }
        // a tables file with a geometry: the induced drag of its planform
        // and flaps (over [alpha, flaps] when the modes have no shapes)
        let bare = crate::aero::without_shapeless_modes(veh);
        let src = bare.as_ref().unwrap_or(veh);
        let d = crate::aero::derivatives(src, crate::aero::Options::default())?;
        let flap_controls: Vec<usize> = d.controls.iter().map(|c| c.control).collect();
        let h = match &bare {
            None => d.induced_drag.h.clone(),
            // modes without shapes: their lift (the tables' CL_eta) is
            // given the angle-of-attack loading's span distribution, an
            // equivalent incidence r_i eta_i with r_i = CL_eta_i /
            // CL_alpha (the lattice's), so that it costs induced drag
            Some(_) => {
                let (nf, nm) = (flap_controls.len(), veh.n_modes());
                let mut t = DMatrix::<f64>::zeros(1 + nf, 1 + nf + nm);
                for k in 0..=nf {
                    t[(k, k)] = 1.0;
                }
                for (i, m) in veh.modes.iter().enumerate() {
                    t[(0, 1 + nf + i)] = m.cl_eta / d.rigid.cl_alpha;
                }
                t.transpose() * &d.induced_drag.h * &t
            }
        };
        let dm = DragModel {
            h,
            flap_controls,
            n_modes: veh.n_modes(),
        };
        Ok(Some((dm, d)))
    }

    /// Map from `(z, eta)` to the quadratic form's inputs `x`: `x = Pz z + Pe eta`.
    fn selectors(&self, n_z: usize) -> (DMatrix<f64>, DMatrix<f64>) {
        let nf = self.flap_controls.len();
        let nx = 1 + nf + self.n_modes;
        let mut pz = DMatrix::zeros(nx, n_z);
        let mut pe = DMatrix::zeros(nx, self.n_modes);
        pz[(0, 0)] = 1.0;
        for (k, &j) in self.flap_controls.iter().enumerate() {
            pz[(1 + k, 1 + j)] = 1.0;
        }
        for i in 0..self.n_modes {
            pe[(1 + nf + i, i)] = 1.0;
        }
        (pz, pe)
    }
}

/// The trim problem at one speed.
#[derive(Debug, Clone)]
pub struct TrimData {
    /// Variable names: `alpha`, then the controls.
    pub names: Vec<String>,
    /// Bounds (rad): alpha free, controls from `min_deg`, `max_deg`.
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// `CL(z) = cl_row . z + cl_const`.
    pub cl_row: Vec<f64>,
    pub cl_const: f64,
    /// `CM(z) = cm_row . z + cm_const`.
    pub cm_row: Vec<f64>,
    pub cm_const: f64,
    /// Lift = weight: `W / (qbar S)`.
    pub cl_target: f64,
    /// `eta(z) = e_mat z + e_const` (no rows for the rigid model).
    pub e_mat: DMatrix<f64>,
    pub e_const: DVector<f64>,
    /// `CD(z) = z^T p z + q . z + c` (without the regularization).
    pub p: DMatrix<f64>,
    pub q: Vec<f64>,
    pub c: f64,
}

impl TrimData {
    pub fn n(&self) -> usize {
        self.names.len()
    }
    pub fn cl(&self, z: &[f64]) -> f64 {
        dot(&self.cl_row, z) + self.cl_const
    }
    pub fn cm(&self, z: &[f64]) -> f64 {
        dot(&self.cm_row, z) + self.cm_const
    }
    pub fn eta(&self, z: &[f64]) -> Vec<f64> {
        let zv = DVector::from_column_slice(z);
        (&self.e_mat * zv + &self.e_const).iter().copied().collect()
    }
    /// Total drag coefficient at `z`.
    pub fn cd(&self, z: &[f64]) -> f64 {
        let zv = DVector::from_column_slice(z);
        (zv.transpose() * &self.p * &zv)[(0, 0)] + dot(&self.q, z) + self.c
    }
}

pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Build the trim problem of `veh` (at its flight speed) for a model kind:
/// `Rigid` ignores the modes; `Elastic` and `Sea` include the static
/// deformation (the two models share their static equilibrium: the SEA model
/// is the elastic one with `etadot = etaddot = 0`).
pub fn trim_data(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    drag: Option<&DragModel>,
) -> Result<TrimData, TrimError> {
    let nc = veh.n_controls();
    let n = 1 + nc;
    let nm = if kind == ModelKind::Rigid {
        0
    } else {
        veh.n_modes()
    };
    if kind == ModelKind::Sea && veh.n_modes() == 0 {
        return Err(TrimError::Model(crate::model::ModelError::NoModes));
    }
    let speed = veh.flight.speed;
    let qbar = crate::model::dynamic_pressure(veh.density(), speed);
    let (s, cbar) = (veh.reference.area, veh.reference.chord);
    let qsc = qbar * s * cbar;
    let r = &veh.rigid;
    let mut names = vec!["alpha".to_string()];
    names.extend(veh.controls.iter().map(|c| c.name.clone()));
    let mut lower = vec![f64::NEG_INFINITY];
    let mut upper = vec![f64::INFINITY];
    for c in &veh.controls {
        lower.push(c.min_deg.to_radians());
        upper.push(c.max_deg.to_radians());
    }
    // rigid parts of CL and CM
    let mut cl_row = vec![r.cl_alpha];
    let mut cm_row = vec![r.cm_alpha];
    cl_row.extend(veh.controls.iter().map(|c| c.cl));
    cm_row.extend(veh.controls.iter().map(|c| c.cm));
    let (mut cl_const, mut cm_const) = (r.cl_0, r.cm_0);
    // static modal equilibrium: K eta = CQ_0 + [CQ_alpha, CQ_delta] z
    let mut e_mat = DMatrix::zeros(nm, n);
    let mut e_const = DVector::zeros(nm);
    if nm > 0 {
        let mut k = DMatrix::zeros(nm, nm);
        let mut rhs = DMatrix::zeros(nm, n + 1);
        let mut stiffness: f64 = 0.0;
        for (i, m) in veh.modes.iter().enumerate() {
            let w2 = (2.0 * std::f64::consts::PI * m.frequency_hz).powi(2);
            let kd = m.generalized_mass * w2 / qsc;
            stiffness = stiffness.max(kd);
            for j in 0..nm {
                k[(i, j)] = -m.cq_eta[j];
            }
            k[(i, i)] += kd;
            rhs[(i, 0)] = m.cq_alpha;
            for j in 0..nc {
                rhs[(i, 1 + j)] = m.cq_delta.get(j).copied().unwrap_or(0.0);
            }
            rhs[(i, n)] = m.cq_0;
        }
        // same conditioning test as the SEA residualization (Eq. 30)
        let rcond = crate::linalg::relative_min_singular_value(&k, stiffness);
        if rcond.is_nan() || rcond <= 1e-10 {
            return Err(TrimError::Divergence { speed, rcond });
        }
        let sol = k
            .lu()
            .solve(&rhs)
            .ok_or(TrimError::Divergence { speed, rcond })?;
        e_mat = sol.columns(0, n).clone_owned();
        e_const = sol.column(n).clone_owned();
        for (i, m) in veh.modes.iter().enumerate() {
            for j in 0..n {
                cl_row[j] += m.cl_eta * e_mat[(i, j)];
                cm_row[j] += m.cm_eta * e_mat[(i, j)];
            }
            cl_const += m.cl_eta * e_const[i];
            cm_const += m.cm_eta * e_const[i];
        }
    }
    // drag: profile (tables) + induced (geometry)
    let mut q = vec![0.0; n];
    // the tables' CD_alpha is the slope of the induced drag at the tables'
    // condition: with the induced-drag form it is not added again (the
    // profile drag is CD_0)
    q[0] = if drag.is_some() { 0.0 } else { r.cd_alpha };
    let flap = |j: usize| drag.is_some_and(|d| d.flap_controls.contains(&j));
    for (j, c) in veh.controls.iter().enumerate() {
        if !flap(j) {
            q[1 + j] = c.cd;
        }
    }
    let mut p = DMatrix::zeros(n, n);
    let mut c = r.cd_0;
    if let Some(d) = drag {
        // x = Pz z + Pe (E z + e0) = T z + t0
        let (pz, pe) = d.selectors(n);
        // the modes enter the form only when it has them (a tables file
        // whose modes have no shapes: the form is over [alpha, flaps])
        let (t, t0) = if nm > 0 && d.n_modes == nm {
            (&pz + &pe * &e_mat, &pe * &e_const)
        } else {
            (pz, DVector::zeros(d.h.nrows()))
        };
        let hs = (&d.h + d.h.transpose()) * 0.5;
        p = t.transpose() * &hs * &t;
        let lin = t.transpose() * (&hs * &t0) * 2.0;
        for j in 0..n {
            q[j] += lin[j];
        }
        c += (t0.transpose() * &hs * &t0)[(0, 0)];
    }
    Ok(TrimData {
        names,
        lower,
        upper,
        cl_row,
        cl_const,
        cm_row,
        cm_const,
        cl_target: veh.weight() / (qbar * s),
        e_mat,
        e_const,
        p,
        q,
        c,
    })
}
