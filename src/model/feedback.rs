//! Static output feedback (issue 14 part 4): the closed loop of a model
//! under the vehicle's `[[feedback]]` loops, formed generically in the
//! scalar so that poles, flutter speeds and KS damping of the closed loop
//! have exact derivatives with respect to gains and blend weights.
//!
//! With `u = K y + r` (`K = sum_l gain_l b_l e_l^T`, `b_l` the loop's blend
//! vector over the controls, `e_l` selecting its output) and `y = C x + D u`:
//!
//! ```text
//! (I - K D) u = K C x + r,   M = I - K D,   X = M^-1 K C
//! A_cl = A + B X        B_cl = B M^-1
//! C_cl = C + D X        D_cl = D M^-1
//! ```
//!
//! `D` is zero for every output of the rigid and fully elastic models; the
//! SEA model has `D != 0` for `theta_cb` and `eta_i` (paper Eq. 41), which
//! `M` handles. The closed loop keeps the open loop's state, input and
//! output names; its input `r` is the pilot/external command added to the
//! feedback.

use super::{ModelError, StateSpace};
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::DMatrix;

/// The feedback matrix `K` (`inputs x outputs`) of `veh`'s loops for a
/// model with these output names.
pub fn gain_matrix<T: Scalar>(
    veh: &Vehicle<T>,
    outputs: &[String],
    n_inputs: usize,
) -> Result<DMatrix<T>, ModelError> {
    let mut k = DMatrix::<T>::zeros(n_inputs, outputs.len());
    for (l, fb) in veh.feedback.iter().enumerate() {
        let Some(o) = outputs.iter().position(|n| *n == fb.output) else {
            return Err(ModelError::FeedbackOutput {
                index: l,
                output: fb.output.clone(),
                available: outputs.join(", "),
            });
        };
        for (&j, b) in fb.controls.iter().zip(&fb.blend) {
            if j >= n_inputs {
                return Err(ModelError::FeedbackOutput {
                    index: l,
                    output: format!("control number {j}"),
                    available: format!("{n_inputs} inputs"),
                });
            }
            k[(j, o)] += fb.gain.clone() * b.clone();
        }
    }
    Ok(k)
}

/// `open` closed by `veh`'s feedback loops (unchanged when there are none).
pub fn close_loop<T: Scalar>(
    veh: &Vehicle<T>,
    open: StateSpace<T>,
) -> Result<StateSpace<T>, ModelError> {
    if veh.feedback.is_empty() {
        return Ok(open);
    }
    let nu = open.b.ncols();
    let k = gain_matrix(veh, &open.outputs, nu)?;
    let m = DMatrix::<T>::identity(nu, nu) - &k * &open.d;
    // Conditioning of M on the f64 part: algebraic loop (K D = I) makes the
    // closed loop ill-posed. 1e-10 as for the SEA residualization.
    let rc = crate::linalg::relative_min_singular_value(&m.map(|x| x.re()), 1.0);
    if rc.is_nan() || rc <= 1e-10 {
        return Err(ModelError::AlgebraicLoop { rcond: rc });
    }
    let lu = m.clone().lu();
    let kc = &k * &open.c;
    let (Some(x), Some(minv)) = (lu.solve(&kc), lu.try_inverse()) else {
        return Err(ModelError::AlgebraicLoop { rcond: 0.0 });
    };
    Ok(StateSpace {
        a: &open.a + &open.b * &x,
        c: &open.c + &open.d * &x,
        b: &open.b * &minv,
        d: &open.d * &minv,
        ..open
    })
}

#[cfg(test)]
mod tests {
    use crate::model::{assemble, ModelKind};

    /// The closed loop equals `A + B K C` formed by hand for a `q_cb` loop
    /// on two flaps of mAEWing2 with centerbody slopes (D = 0 in the elastic model): exact up to round-off
    /// (1e-12 of the largest entry).
    #[test]
    fn closed_loop_state_matrix_is_a_plus_bkc() {
        let mut v = crate::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing2_calibrated.toml"
        ))
        .unwrap();
        let open = assemble(&v, ModelKind::Elastic).unwrap();
        v.feedback.push(crate::vehicle::Feedback {
            output: "q_cb".into(),
            controls: vec![0, 2],
            control_names: vec![v.controls[0].name.clone(), v.controls[2].name.clone()],
            blend: vec![1.0, -0.4],
            gain: 0.03,
        });
        let cl = assemble(&v, ModelKind::Elastic).unwrap();
        let o = open.output_index("q_cb").unwrap();
        assert!(open.d.iter().all(|x| *x == 0.0));
        let mut want = open.a.clone();
        for i in 0..want.nrows() {
            for s in 0..want.ncols() {
                want[(i, s)] += 0.03 * (open.b[(i, 0)] - 0.4 * open.b[(i, 2)]) * open.c[(o, s)];
            }
        }
        let scale = want.amax();
        assert!((&cl.a - &want).amax() <= 1e-12 * scale);
        assert_eq!(cl.b, open.b);
        // an output the model lacks is a typed error
        v.feedback[0].output = "eta_1".into();
        let e = assemble(&v, ModelKind::Rigid).unwrap_err().to_string();
        assert!(e.contains("feedback[0]") && e.contains("eta_1"), "{e}");
    }
}
