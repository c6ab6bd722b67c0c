//! Flap blending for modal isolation (issue 14 part 3).
//!
//! A blend vector `w` over symmetric flaps `j` drives them together from one
//! pitch command: `b_w = sum_j w_j b_j`. Impulse residues (paper Eq. 46)
//! are linear in it: `R_k(w) = (c v_k)(w_k B w) = sum_j R_kj w_j`, complex.
//! The blend maximizes the target mode's residue magnitude (the short
//! period in `q_cb`) with the isolated mode's below a bound (the first
//! aeroelastic mode) and the blend's Euclidean norm at most 1 (a unit
//! command moves the flaps by at most 1 rad in total, so the residues are
//! per rad of command, comparable with a single flap's):
//!
//! ```text
//! maximize |a^T w|   subject to |b^T w| <= beta,  ||w||_2 <= 1
//! ```
//!
//! Maximizing a magnitude is not convex, but `|z| = max_phi Re(e^{-i phi} z)`:
//! for a fixed phase the problem is a second-order cone program (a linear
//! objective, `|b^T w| <= beta` a 3-dimensional cone, `||w|| <= 1` an
//! `(m+1)`-dimensional one), solved by clarabel directly ([`super::conic`]);
//! the optimum over `phi` (in `[0, pi)`: `w -> -w` covers the rest) is
//! the global one. A grid of 180 phases brackets it and a golden-section
//! search refines it.

use super::conic::{Conic, ConicStatus, Soc};
use crate::analysis::AnalysisError;
use crate::analysis::{modes, residues::residues};
use crate::model::StateSpace;

/// Why a flap blend cannot be computed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum BlendError {
    /// The target or isolated mode is not among the model's identified
    /// modes (`have` lists them).
    #[error("blend: no mode `{name}` in the {model} model (modes: {})", have.join(", "))]
    UnknownMode {
        name: String,
        model: &'static str,
        have: Vec<String>,
    },
    /// The isolated mode's residue bound is negative or not finite.
    #[error("blend: the isolated mode's residue bound must be >= 0, got {beta}")]
    Bound { beta: f64 },
    #[error("blend: no inputs to blend")]
    NoInputs,
    /// No phase of the one-dimensional search gave a solvable cone program.
    #[error("blend: every phase's cone program failed")]
    NoSolution,
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
}

impl From<crate::linalg::LinalgError> for BlendError {
    fn from(e: crate::linalg::LinalgError) -> Self {
        BlendError::Analysis(e.into())
    }
}
use nalgebra::{Complex, DMatrix};
use serde::Serialize;

/// The complex residues of the two modes, per input.
#[derive(Debug, Clone)]
pub struct BlendData {
    pub inputs: Vec<String>,
    /// `R_target,j`.
    pub a: Vec<Complex<f64>>,
    /// `R_isolated,j`.
    pub b: Vec<Complex<f64>>,
}

fn dot(r: &[Complex<f64>], w: &[f64]) -> Complex<f64> {
    r.iter().zip(w).map(|(a, x)| a * *x).sum()
}

impl BlendData {
    /// From a model: residues of `output` for `target` and `isolated` modes
    /// (names as the mode identification gives them).
    pub fn of(
        m: &StateSpace<f64>,
        output: &str,
        inputs: &[String],
        target: &str,
        isolated: &str,
    ) -> Result<Self, BlendError> {
        let modal = modes(m)?;
        for name in [target, isolated] {
            if modal.pole(name).is_none() {
                return Err(BlendError::UnknownMode {
                    name: name.to_string(),
                    model: m.kind.name(),
                    have: modal.poles.iter().map(|p| p.mode.clone()).collect(),
                });
            }
        }
        let r = residues(m, &modal, output, inputs)?;
        let pick = |mode: &str| {
            inputs
                .iter()
                .map(|i| {
                    r.iter()
                        .find(|x| x.mode == mode && &x.input == i)
                        .map(|x| Complex::new(x.re, x.im))
                        .unwrap_or_default()
                })
                .collect()
        };
        Ok(BlendData {
            inputs: inputs.to_vec(),
            a: pick(target),
            b: pick(isolated),
        })
    }
    /// `(|R_target(w)|, |R_isolated(w)|)`.
    pub fn magnitudes(&self, w: &[f64]) -> (f64, f64) {
        (dot(&self.a, w).norm(), dot(&self.b, w).norm())
    }
}

/// The blend optimum.
#[derive(Debug, Clone, Serialize)]
pub struct Blend {
    pub inputs: Vec<String>,
    pub weights: Vec<f64>,
    pub target_residue: f64,
    pub isolated_residue: f64,
    pub bound: f64,
    /// Phase of the target residue the optimum aligns with (rad).
    pub phase: f64,
    pub status: String,
}

/// The maximizer of a unimodal `f` on `[lo, hi]` by 40 golden-section
/// steps (the bracket shrinks by 0.618^40, about 4e-9).
fn golden_max(f: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let gr = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (lo, hi);
    let (mut x1, mut x2) = (hi - gr * (hi - lo), lo + gr * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..40 {
        if f1 > f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - gr * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + gr * (hi - lo);
            f2 = f(x2);
        }
    }
    0.5 * (lo + hi)
}

/// One phase's SOCP: maximize `Re(e^{-i phi} a^T w)`; its value and `w`.
fn phase_socp(d: &BlendData, beta: f64, phi: f64) -> Option<(f64, Vec<f64>)> {
    let m = d.a.len();
    let mut c = Conic::new(m);
    let (cs, sn) = (phi.cos(), phi.sin());
    c.q = d.a.iter().map(|a| -(cs * a.re + sn * a.im)).collect();
    let mut gb = DMatrix::zeros(2, m);
    for j in 0..m {
        gb[(0, j)] = -d.b[j].re;
        gb[(1, j)] = -d.b[j].im;
    }
    c.soc.push(Soc {
        g_t: vec![0.0; m],
        h_t: beta,
        g_u: gb,
        h_u: vec![0.0; 2],
    });
    c.soc.push(Soc {
        g_t: vec![0.0; m],
        h_t: 1.0,
        g_u: -DMatrix::identity(m, m),
        h_u: vec![0.0; m],
    });
    let s = c.solve();
    matches!(s.status, ConicStatus::Solved | ConicStatus::Inaccurate)
        .then(|| (-super::linear::dot(&c.q, &s.x), s.x))
}

/// The optimal blend (module docs). `beta >= 0`.
pub fn optimal_blend(d: &BlendData, beta: f64) -> Result<Blend, BlendError> {
    if !(beta.is_finite() && beta >= 0.0) {
        return Err(BlendError::Bound { beta });
    }
    if d.a.is_empty() {
        return Err(BlendError::NoInputs);
    }
    let n = 180;
    let mut best: Option<(f64, f64, Vec<f64>)> = None;
    for k in 0..n {
        let phi = std::f64::consts::PI * k as f64 / n as f64;
        if let Some((v, w)) = phase_socp(d, beta, phi) {
            if best.as_ref().is_none_or(|b| v > b.0) {
                best = Some((v, phi, w));
            }
        }
    }
    let Some((mut bv, mut bphi, mut bw)) = best else {
        return Err(BlendError::NoSolution);
    };
    // golden-section refinement of g(phi) around the best grid phase
    let h = std::f64::consts::PI / n as f64;
    let g = |p: f64| {
        phase_socp(d, beta, p)
            .map(|x| x.0)
            .unwrap_or(f64::NEG_INFINITY)
    };
    let phi = golden_max(&g, bphi - h, bphi + h);
    if let Some((v, w)) = phase_socp(d, beta, phi) {
        if v > bv {
            bv = v;
            bphi = phi;
            bw = w;
        }
    }
    // sign: `w` and `-w` are equally optimal; take the one whose target
    // residue points the way the strongest single flap's does, so the
    // blended command pitches the same way as that flap
    if let Some(jb) = (0..d.a.len()).max_by(|&i, &j| d.a[i].norm().total_cmp(&d.a[j].norm())) {
        if (d.a[jb].conj() * dot(&d.a, &bw)).re < 0.0 {
            bw.iter_mut().for_each(|x| *x = -*x);
        }
    }
    let (t, i) = d.magnitudes(&bw);
    Ok(Blend {
        inputs: d.inputs.clone(),
        weights: bw,
        target_residue: t.max(bv),
        isolated_residue: i,
        bound: beta,
        phase: bphi,
        status: "optimal".into(),
    })
}

/// One phase pair's program for [`isolated_at_fixed_target`]: the target
/// residue fixed at `gamma e^{i phi}` (two linear equations), `||w|| <= 1`,
/// and either the least `|b^T w|` (epigraph `t`, an SOCP) or the largest
/// `Re(e^{-i psi} b^T w)` (a linear objective). Its value (`|b^T w|` or the
/// projection) and `w`.
fn fixed_target_socp(
    d: &BlendData,
    gamma: f64,
    phi: f64,
    maximize: Option<f64>,
) -> Option<(f64, Vec<f64>)> {
    let m = d.a.len();
    let n = if maximize.is_some() { m } else { m + 1 };
    let mut c = Conic::new(n);
    let row = |f: &dyn Fn(&Complex<f64>) -> f64| {
        let mut r: Vec<f64> = d.a.iter().map(f).collect();
        r.resize(n, 0.0);
        r
    };
    c.eq.push((row(&|a| a.re), gamma * phi.cos()));
    c.eq.push((row(&|a| a.im), gamma * phi.sin()));
    let unit = -DMatrix::identity(m, n);
    c.soc.push(Soc {
        g_t: vec![0.0; n],
        h_t: 1.0,
        g_u: unit,
        h_u: vec![0.0; m],
    });
    match maximize {
        Some(psi) => {
            let (cs, sn) = (psi.cos(), psi.sin());
            c.q = d.b.iter().map(|b| -(cs * b.re + sn * b.im)).collect();
        }
        None => {
            let mut gb = DMatrix::zeros(2, n);
            for j in 0..m {
                gb[(0, j)] = -d.b[j].re;
                gb[(1, j)] = -d.b[j].im;
            }
            let mut g_t = vec![0.0; n];
            g_t[m] = -1.0;
            c.soc.push(Soc {
                g_t,
                h_t: 0.0,
                g_u: gb,
                h_u: vec![0.0; 2],
            });
            c.q[m] = 1.0;
        }
    }
    let s = c.solve();
    if !matches!(s.status, ConicStatus::Solved | ConicStatus::Inaccurate) {
        return None;
    }
    let w: Vec<f64> = s.x[..m].to_vec();
    let value = match maximize {
        Some(_) => -super::linear::dot(&c.q, &s.x),
        None => dot(&d.b, &w).norm(),
    };
    Some((value, w))
}

/// The isolated mode's residue at a fixed target residue (fixed control
/// power of the target mode): over blends with `|R_target(w)| = gamma`
/// and `||w||_2 <= 1`, the least (`maximize = false`) or the largest
/// `|R_isolated(w)|`. With the target residue's phase `phi` fixed,
/// `a^T w = gamma e^{i phi}` is linear: the least magnitude is an SOCP per
/// `phi`, the largest `max_psi Re(e^{-i psi} b^T w)` a linear objective per
/// `(phi, psi)`. Grids (180 phases; 72 x 72 for the maximum) bracket the
/// optimum and golden sections refine it (alternating in `phi` and `psi`).
/// Errors: a `gamma` no blend reaches (every phase infeasible), bad input.
pub fn isolated_at_fixed_target(
    d: &BlendData,
    gamma: f64,
    maximize: bool,
) -> Result<Blend, BlendError> {
    if !(gamma.is_finite() && gamma > 0.0) {
        return Err(BlendError::Bound { beta: gamma });
    }
    if d.a.is_empty() {
        return Err(BlendError::NoInputs);
    }
    let pi = std::f64::consts::PI;
    // the score to maximize at (phi, psi)
    let score = |phi: f64, psi: f64| -> Option<(f64, Vec<f64>)> {
        if maximize {
            fixed_target_socp(d, gamma, phi, Some(psi))
        } else {
            fixed_target_socp(d, gamma, phi, None).map(|(v, w)| (-v, w))
        }
    };
    let (nphi, npsi) = if maximize { (72, 72) } else { (180, 1) };
    let mut best: Option<(f64, f64, f64, Vec<f64>)> = None;
    for i in 0..nphi {
        // w -> -w maps phi to phi + pi: [0, pi) is enough for the least
        // magnitude; the largest needs the full circle in phi and psi
        let phi = if maximize { 2.0 * pi } else { pi } * i as f64 / nphi as f64;
        for k in 0..npsi {
            let psi = 2.0 * pi * k as f64 / npsi as f64;
            if let Some((v, w)) = score(phi, psi) {
                if best.as_ref().is_none_or(|b| v > b.0) {
                    best = Some((v, phi, psi, w));
                }
            }
        }
    }
    let Some((mut bv, mut bphi, mut bpsi, mut bw)) = best else {
        return Err(BlendError::NoSolution);
    };
    let hphi = if maximize { 2.0 * pi } else { pi } / nphi as f64;
    let hpsi = 2.0 * pi / 72.0;
    for _ in 0..if maximize { 4 } else { 1 } {
        let psi0 = bpsi;
        let phi = golden_max(
            &|p| score(p, psi0).map_or(f64::NEG_INFINITY, |x| x.0),
            bphi - hphi,
            bphi + hphi,
        );
        if let Some((v, w)) = score(phi, bpsi) {
            if v > bv {
                (bv, bphi, bw) = (v, phi, w);
            }
        }
        if maximize {
            let phi0 = bphi;
            let psi = golden_max(
                &|q| score(phi0, q).map_or(f64::NEG_INFINITY, |x| x.0),
                bpsi - hpsi,
                bpsi + hpsi,
            );
            if let Some((v, w)) = score(bphi, psi) {
                if v > bv {
                    (bv, bpsi, bw) = (v, psi, w);
                }
            }
        }
    }
    let (t, i) = d.magnitudes(&bw);
    Ok(Blend {
        inputs: d.inputs.clone(),
        weights: bw,
        target_residue: t,
        isolated_residue: i,
        bound: gamma,
        phase: bphi,
        status: "optimal".into(),
    })
}

/// The model with one more input, `name`, whose column is `sum_j w_j b_j`
/// (for responses of the blended command).
pub fn with_blended_input(
    m: &StateSpace<f64>,
    inputs: &[String],
    w: &[f64],
    name: &str,
) -> Result<StateSpace<f64>, AnalysisError> {
    let mut col = nalgebra::DVector::zeros(m.n_states());
    for (i, wi) in inputs.iter().zip(w) {
        let j = crate::analysis::residues::input_index(m, i)?;
        col += m.b.column(j) * *wi;
    }
    let mut out = m.clone();
    out.b = m.b.clone().insert_column(m.b.ncols(), 0.0);
    out.b.set_column(m.b.ncols(), &col);
    out.d = m.d.clone().insert_column(m.d.ncols(), 0.0);
    for (k, i) in inputs.iter().enumerate() {
        let j = crate::analysis::residues::input_index(m, i)?;
        for r in 0..m.d.nrows() {
            out.d[(r, m.d.ncols())] += m.d[(r, j)] * w[k];
        }
    }
    out.inputs.push(name.to_string());
    Ok(out)
}
