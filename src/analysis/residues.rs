//! Impulse residues: modal controllability and observability (paper
//! Section IV, Eqs. 42-46).
//!
//! With `M = V` the right eigenvectors of `A` (columns `v_i`) and
//! `M^-1 = W` (rows `w_i`, the left eigenvectors), the transfer function
//! from input `j` to output `k` is the partial-fraction expansion
//! (Eqs. 42-45)
//!
//! ```text
//! TF_kj(s) = c_k (sI - A)^-1 b_j + D_kj = sum_i R_kij / (s - lambda_i) + D_kj,
//! R_kij = (c_k v_i)(w_i b_j) = O_ki C_ij                           (Eq. 46)
//! ```
//!
//! The paper's Eq. 42 assumes `D = 0`; the residues do not depend on `D`.
//! One residue is reported per identified pole: for a conjugate pair the
//! member with `Im > 0`, NOT doubled for the pair (docs/CONVENTIONS.md, the
//! convention of the paper's Table 11); real poles as they are.
//!
//! **Scaling.** The residue `R_kij` is invariant to eigenvector scaling, but
//! its split into observability `O_ki = c_k v_i` and controllability
//! `C_ij = w_i b_j` is not: scaling `v_i` by `a` scales `w_i` by `1/a`.
//! flexdyn's right eigenvectors are unit 2-norm with their largest entry
//! real and positive (see [`crate::linalg::Eigen`]), and `W = V^-1`; the
//! reported `controllability` and `observability` magnitudes hold for that
//! scaling only. Compare them between inputs (or between outputs) of one
//! model, not across scalings or tools.

use super::modes::Modal;
use super::AnalysisError;
use crate::linalg::Eigen;
use crate::model::StateSpace;
use nalgebra::Complex;
use serde::Serialize;

/// The impulse residue of one mode, from one input to one output (Eq. 46).
#[derive(Debug, Clone, Serialize)]
pub struct Residue {
    /// Mode name, as in [`crate::analysis::Pole::mode`].
    pub mode: String,
    pub input: String,
    pub output: String,
    /// Real part of `R_kij` (output unit per input unit per second).
    pub re: f64,
    /// Imaginary part of `R_kij`.
    pub im: f64,
    /// `|R_kij|`, not doubled for a conjugate pair (Table 11 convention).
    pub magnitude: f64,
    /// `|C_ij| = |w_i b_j|` (depends on eigenvector scaling, module docs).
    pub controllability: f64,
    /// `|O_ki| = |c_k v_i|` (depends on eigenvector scaling, module docs).
    pub observability: f64,
}

/// Observability `O_ki = c_k v_i` of eigenvalue `i` in output row `k`.
pub fn observability(model: &StateSpace<f64>, e: &Eigen, k: usize, i: usize) -> Complex<f64> {
    (0..model.n_states())
        .map(|s| e.right[(s, i)] * model.c[(k, s)])
        .sum()
}

/// Controllability `C_ij = w_i b_j` of eigenvalue `i` from input column `j`.
pub fn controllability(model: &StateSpace<f64>, e: &Eigen, i: usize, j: usize) -> Complex<f64> {
    (0..model.n_states())
        .map(|s| e.left[(i, s)] * model.b[(s, j)])
        .sum()
}

/// The full partial-fraction expansion of `TF_kj` (Eq. 45): every eigenvalue
/// (both members of each pair) with its residue `R_kij`. Indices are into
/// `model.outputs` and `model.inputs`; `e` must be the decomposition of
/// `model.a`.
pub fn expansion(
    model: &StateSpace<f64>,
    e: &Eigen,
    k: usize,
    j: usize,
) -> Vec<(Complex<f64>, Complex<f64>)> {
    (0..e.len())
        .map(|i| {
            (
                e.values[i],
                observability(model, e, k, i) * controllability(model, e, i, j),
            )
        })
        .collect()
}

/// Look up an output by name, with the valid names in the error.
pub fn output_index(model: &StateSpace<f64>, name: &str) -> Result<usize, AnalysisError> {
    model.output_index(name).ok_or_else(|| {
        let shown = crate::fmt::printable(name, 60);
        let centerbody = name == "q_cb" || name == "theta_cb" || name.starts_with("q_cb_elastic_");
        let why = if centerbody && !model.outputs.iter().any(|o| o == "q_cb") {
            " (the centerbody outputs q_cb, theta_cb and q_cb_elastic_i, Eq. 48, need \
             `pitch_slope`, the mode's pitch rotation at the centerbody sensor in rad per unit \
             eta, on every [[modes]] entry of the aircraft file; this file gives none)"
                .to_string()
        } else if name.starts_with("q_cb_elastic_")
            && model.kind != crate::model::ModelKind::Elastic
        {
            format!(
                " (elastic contributions exist only in the fully elastic model: the {} model has \
                 no elastic rates)",
                model.kind.name()
            )
        } else if name.starts_with("eta_") && model.kind == crate::model::ModelKind::Rigid {
            " (modal coordinates exist only in the elastic and SEA models)".to_string()
        } else {
            String::new()
        };
        AnalysisError::UnknownSignal {
            what: "output",
            name: name.to_string(),
            message: format!(
                "unknown output `{shown}` for the {} model{why}; valid outputs: {}",
                model.kind.name(),
                model.outputs.join(", ")
            ),
        }
    })
}

/// Look up an input by name, with the valid names in the error.
pub fn input_index(model: &StateSpace<f64>, name: &str) -> Result<usize, AnalysisError> {
    model
        .input_index(name)
        .ok_or_else(|| AnalysisError::UnknownSignal {
            what: "input",
            name: name.to_string(),
            message: format!(
                "unknown input `{}`; valid inputs: {}",
                crate::fmt::printable(name, 60),
                if model.inputs.is_empty() {
                    "none (the aircraft file has no [[controls]])".to_string()
                } else {
                    model.inputs.join(", ")
                }
            ),
        })
}

/// Impulse residues (Eq. 46) of every identified pole of `modal` (one per
/// conjugate pair, `Im > 0`; real poles too), for output `output` and each
/// of `inputs`, in the order: input, then mode as in `modal.poles`.
///
/// Unknown output or input names are [`AnalysisError::UnknownSignal`], listing
/// the valid names.
pub fn residues(
    model: &StateSpace<f64>,
    modal: &Modal,
    output: &str,
    inputs: &[String],
) -> Result<Vec<Residue>, AnalysisError> {
    let k = output_index(model, output)?;
    let js = inputs
        .iter()
        .map(|n| input_index(model, n))
        .collect::<Result<Vec<_>, _>>()?;
    let e = &modal.eigen;
    let mut out = Vec::new();
    for (name, &j) in inputs.iter().zip(&js) {
        for p in &modal.poles {
            let o = observability(model, e, k, p.index);
            let c = controllability(model, e, p.index, j);
            let r = o * c;
            out.push(Residue {
                mode: p.mode.clone(),
                input: name.clone(),
                output: output.to_string(),
                re: r.re,
                im: r.im,
                magnitude: r.norm(),
                controllability: c.norm(),
                observability: o.norm(),
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::modes;
    use crate::model::ModelKind;
    use nalgebra::DMatrix;

    #[test]
    fn second_order_residue_is_known() {
        // x'' + 2 x' + 5 x = u, y = x: poles -1 +- 2i, residue 1/(4i) at -1+2i.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -5.0, -2.0]);
        let m = StateSpace {
            kind: ModelKind::Rigid,
            a,
            b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
            states: vec!["u".into(), "theta".into()],
            inputs: vec!["d".into()],
            outputs: vec!["y".into()],
            speed: 1.0,
            density: 1.0,
        };
        let modal = modes(&m).unwrap();
        let r = residues(&m, &modal, "y", &["d".to_string()]).unwrap();
        assert_eq!(r.len(), 1);
        assert!((r[0].re - 0.0).abs() < 1e-12 && (r[0].im + 0.25).abs() < 1e-12);
        assert!((r[0].magnitude - 0.25).abs() < 1e-12);
        let err = residues(&m, &modal, "q", &["d".to_string()]).unwrap_err();
        assert!(err.to_string().contains("valid outputs: y"), "{err}");
        let err = residues(&m, &modal, "y", &["x".to_string()]).unwrap_err();
        assert!(err.to_string().contains("valid inputs: d"), "{err}");
    }
}
