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
//!
//! The loops close over the controls (`B`, `D` above are their columns).
//! The gust input `w` (the last column, `b_w`, `d_w`; [`super::gust`]) is
//! not fed back but reaches the controls through the outputs it moves:
//!
//! ```text
//! u = M^-1 (K C x + r + K d_w w)
//! b_w,cl = b_w + B M^-1 K d_w     d_w,cl = d_w + D M^-1 K d_w
//! ```
//!
//! The closed loop also has an output per fed-back control, named as the
//! control (`delta_4`): its commanded deflection `u_j`, the `j`-th row of
//! `M^-1 (K C x + r + K d_w w)` (rad), for flap-activity RMS bounds and
//! responses.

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
    // the controls' columns (the gust column, last, is not fed back)
    let nu = veh.n_controls();
    let (b, d) = (
        open.b.columns(0, nu).into_owned(),
        open.d.columns(0, nu).into_owned(),
    );
    let k = gain_matrix(veh, &open.outputs, nu)?;
    let m = DMatrix::<T>::identity(nu, nu) - &k * &d;
    // Conditioning of M on the f64 part: algebraic loop (K D = I) makes the
    // closed loop ill-posed. 1e-10 as for the SEA residualization.
    let rc = crate::linalg::relative_min_singular_value(&m.map(|x| x.re()), 1.0);
    if rc.is_nan() || rc <= 1e-10 {
        return Err(ModelError::AlgebraicLoop { rcond: rc });
    }
    let lu = m.clone().lu();
    let kc = &k * &open.c;
    let kd_w = &k * open.d.columns(nu, open.d.ncols() - nu);
    let (Some(x), Some(minv), Some(z)) = (lu.solve(&kc), lu.try_inverse(), lu.solve(&kd_w)) else {
        return Err(ModelError::AlgebraicLoop { rcond: 0.0 });
    };
    let (b_cl, d_cl) = (&b * &minv, &d * &minv);
    // the commands of the fed-back controls, as output rows
    let mut fed: Vec<usize> = veh
        .feedback
        .iter()
        .flat_map(|f| f.controls.clone())
        .collect();
    fed.sort_unstable();
    fed.dedup();
    let b_w = open.b.columns(nu, open.b.ncols() - nu) + &b * &z;
    let d_w = open.d.columns(nu, open.d.ncols() - nu) + &d * &z;
    let join = |ctrl: DMatrix<T>, w: DMatrix<T>| {
        let mut out = DMatrix::<T>::zeros(ctrl.nrows(), ctrl.ncols() + w.ncols());
        out.columns_mut(0, ctrl.ncols()).copy_from(&ctrl);
        out.columns_mut(ctrl.ncols(), w.ncols()).copy_from(&w);
        out
    };
    let c_cl = &open.c + &d * &x;
    let d_all = join(d_cl, d_w);
    let (ny, ns, ni) = (c_cl.nrows(), c_cl.ncols(), d_all.ncols());
    let mut c = DMatrix::<T>::zeros(ny + fed.len(), ns);
    let mut dd = DMatrix::<T>::zeros(ny + fed.len(), ni);
    c.rows_mut(0, ny).copy_from(&c_cl);
    dd.rows_mut(0, ny).copy_from(&d_all);
    for (r, &j) in fed.iter().enumerate() {
        c.row_mut(ny + r).copy_from(&x.row(j));
        for l in 0..nu {
            dd[(ny + r, l)] = minv[(j, l)].clone();
        }
        for l in 0..ni - nu {
            dd[(ny + r, nu + l)] = z[(j, l)].clone();
        }
    }
    let mut outputs = open.outputs.clone();
    outputs.extend(fed.iter().map(|&j| open.inputs[j].clone()));
    Ok(StateSpace {
        a: &open.a + &b * &x,
        c,
        b: join(b_cl, b_w),
        d: dd,
        outputs,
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
        // the fed-back controls' commands: u = K C x + r, rows after the
        // open loop's outputs
        let (c0, c2) = (
            cl.output_index("delta_1").unwrap(),
            cl.output_index("delta_3").unwrap(),
        );
        assert_eq!((c0, c2), (open.outputs.len(), open.outputs.len() + 1));
        for s in 0..want.ncols() {
            assert!((cl.c[(c0, s)] - 0.03 * open.c[(o, s)]).abs() <= 1e-15);
            assert!((cl.c[(c2, s)] + 0.4 * 0.03 * open.c[(o, s)]).abs() <= 1e-15);
        }
        assert_eq!(cl.d[(c0, 0)], 1.0);
        assert_eq!(cl.d[(c2, 2)], 1.0);
        assert_eq!(cl.d[(c0, 2)], 0.0);
        assert_eq!(cl.b, open.b);
        // the gust column (not fed back) is the open loop's: D = 0 here
        let j = cl.inputs.len() - 1;
        assert_eq!(cl.inputs[j], "w_gust");
        assert_eq!(cl.b.column(j), open.b.column(j));
        // an output the model lacks is a typed error
        v.feedback[0].output = "eta_1".into();
        let e = assemble(&v, ModelKind::Rigid).unwrap_err().to_string();
        assert!(e.contains("feedback[0]") && e.contains("eta_1"), "{e}");
    }

    /// In the SEA model the gust reaches `theta_cb` at once (`D != 0`,
    /// paper Eq. 41), so a `theta_cb` loop moves the flaps with the gust:
    /// the closed loop's gust column and feedthrough equal the closed loop
    /// of every input at once with a zero gain row for the gust, `B (I - K
    /// D)^-1` and `D (I - K D)^-1` formed by hand (1e-12 of the largest
    /// entry), and differ from the open loop's.
    #[test]
    fn the_gust_reaches_the_flaps_through_a_feedback_loop() {
        let mut v = crate::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/studies/maewing2_calibrated.toml"
        ))
        .unwrap();
        let open = assemble(&v, ModelKind::Sea).unwrap();
        v.feedback.push(crate::vehicle::Feedback {
            output: "theta_cb".into(),
            controls: vec![1, 3],
            control_names: vec![v.controls[1].name.clone(), v.controls[3].name.clone()],
            blend: vec![1.0, 0.5],
            gain: 0.2,
        });
        let cl = assemble(&v, ModelKind::Sea).unwrap();
        let (nu, o) = (open.inputs.len(), open.output_index("theta_cb").unwrap());
        let j = nu - 1;
        assert!(
            open.d[(o, j)] != 0.0,
            "the SEA gust feedthrough of theta_cb"
        );
        let mut k = nalgebra::DMatrix::<f64>::zeros(nu, open.outputs.len());
        k[(1, o)] = 0.2;
        k[(3, o)] = 0.2 * 0.5;
        let minv = (nalgebra::DMatrix::<f64>::identity(nu, nu) - &k * &open.d)
            .try_inverse()
            .unwrap();
        let (b, d) = (&open.b * &minv, &open.d * &minv);
        let tol = 1e-12 * b.amax().max(d.amax());
        let ny = open.outputs.len();
        assert!((&cl.b - &b).amax() <= tol && (cl.d.rows(0, ny) - &d).amax() <= tol);
        // the flap commands move with the gust: u = M^-1 K d_w w
        let w = (&minv * &k).column(o).into_owned() * open.d[(o, j)];
        for (r, c) in [(ny, 1), (ny + 1, 3)] {
            assert_eq!(cl.outputs[r], v.controls[c].name);
            assert!((cl.d[(r, j)] - w[c]).abs() <= tol, "{r}");
        }
        assert!((cl.b.column(j) - open.b.column(j)).amax() > 1e-6 * open.b.column(j).amax());
    }
}
