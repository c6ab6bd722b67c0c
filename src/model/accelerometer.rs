//! Accelerometer outputs `nz(x=<length>,y=<length>)`: the vertical
//! acceleration at a point of the body or the wing, `x` aft of the centre
//! of gravity (the origin of the mean axes) and `y` to the right, both in
//! the file's length unit; in the file's acceleration unit, positive down
//! as body `z`.
//!
//! Linearized about straight flight (body axes `z` down, `theta_dot = q`
//! at a level reference):
//!
//! ```text
//! n_z = wdot - V thetadot + x qdot + y pdot + sum_i phi_i(x, y) etaddot_i
//! phi_i(x, y) = -(plunge_i(y) - twist_i(y) (x_s - x_axis_i(y)))
//! ```
//!
//! with `wdot = V alphadot` in stability axes, `pdot` in six-DOF models
//! only, and `phi_i` the mode shape's displacement down at the point
//! (`plunge` up, `twist` leading edge up about the axis at `x_axis`, all
//! linearly interpolated between the shape's stations; `x_s = x_cg + x`
//! the point in the shapes' frame, aft of the root leading edge). Each
//! term is a row of `A` and `B`, so the output's `C` and `D` rows are the
//! same combination of the rows of the open-loop model (the elastic one
//! for SEA, whose residualization then handles them: the modal
//! accelerations vanish with `etadot = etaddot = 0`). These are the
//! conventions of Schmidt's model of Geri (docs/six-dof.md).
//!
//! `nz_cg` is the acceleration of the mean axes' origin, the centre of
//! gravity: `wdot - V thetadot`, no modal term (by the mean-axis
//! constraints the elastic motion does not move it), so it needs no mode
//! shapes; the elastic modes still reach it through the aerodynamic
//! forces in the `w` row. A sensor on the structure at the centre of
//! gravity is `nz(x=0,y=0)`, which adds the structure's own modal
//! displacement there.

use super::{ModelError, StateSpace};
pub use crate::vehicle::Accelerometer;
use crate::vehicle::Vehicle;
use crate::Scalar;
use nalgebra::DMatrix;

/// The accelerometer an output name asks for: `None` when the name is not
/// of the form `nz(..)`, an error when it is but does not read as
/// `nz(x=<number>,y=<number>)`.
pub fn parse(name: &str) -> Option<Result<Accelerometer, ModelError>> {
    Accelerometer::parse(name).map(|r| {
        r.map_err(|reason| ModelError::Accelerometer {
            name: name.to_string(),
            reason,
        })
    })
}

/// `veh` with the accelerometers that `names` ask for (those of the form
/// `nz(..)`; the others are left to the model's own outputs), or `None`
/// when none does.
pub fn with_requested<S: AsRef<str>>(
    veh: &Vehicle<f64>,
    names: &[S],
) -> Result<Option<Vehicle<f64>>, ModelError> {
    let mut out: Option<Vehicle<f64>> = None;
    for n in names {
        let Some(a) = parse(n.as_ref()) else {
            continue;
        };
        let a = a?;
        let v = out.get_or_insert_with(|| veh.clone());
        if !v.accelerometers.iter().any(|b| b.name == a.name) {
            v.accelerometers.push(a);
        }
    }
    Ok(out)
}

/// `m` (an open-loop rigid or fully elastic model of `veh`) with a row of
/// `C` and `D` per accelerometer of `veh` (unchanged without any).
pub fn append<T: Scalar>(
    veh: &Vehicle<T>,
    mut m: StateSpace<T>,
) -> Result<StateSpace<T>, ModelError> {
    if veh.accelerometers.is_empty() {
        return Ok(m);
    }
    let idx = |s: &str| m.state_index(s);
    let (theta, q) = (idx("theta"), idx("q"));
    let (Some(theta), Some(q)) = (theta, q) else {
        return Ok(m);
    };
    // wdot: the w row (body axes) or V times the alpha row
    let (w, w_scale) = match (idx("w"), idx("alpha")) {
        (Some(w), _) => (w, T::one()),
        (None, Some(a)) => (a, m.speed.clone()),
        (None, None) => return Ok(m),
    };
    let p = idx("p");
    let etadot: Vec<usize> = (0..veh.n_modes())
        .filter_map(|i| idx(&format!("etadot_{}", i + 1)))
        .collect();
    let mut c_rows = Vec::with_capacity(veh.accelerometers.len());
    let mut d_rows = Vec::with_capacity(veh.accelerometers.len());
    for acc in &veh.accelerometers {
        let fail = |reason: String| ModelError::Accelerometer {
            name: acc.name.clone(),
            reason,
        };
        let mut terms: Vec<(usize, T)> = vec![
            (w, w_scale.clone()),
            (theta, -m.speed.clone()),
            (q, T::cst(acc.x)),
        ];
        // a longitudinal model has no roll: y reaches it through the modes
        if let Some(p) = p {
            terms.push((p, T::cst(acc.y)));
        }
        // nz_cg: the mean axes' origin, whose motion the modes leave alone
        // (the mean-axis constraints)
        let modal = if acc.mean_axis { &[][..] } else { &etadot[..] };
        for (i, &row) in modal.iter().enumerate() {
            let mode = &veh.modes[i];
            let Some(sh) = &mode.shape else {
                return Err(fail(format!(
                    "modes[{i}] has no shape: an accelerometer reads the mode shapes \
                     (modes[{i}].shape)"
                )));
            };
            let x_cg = veh.x_cg().ok_or_else(|| {
                fail(
                    "the mode shapes' contribution needs the centre of gravity in their frame: \
                     give mass.x_cg (aft of the root leading edge), or geometry.x_ref"
                        .into(),
                )
            })?;
            {
                let y = if sh.is_half_span() {
                    acc.y.abs()
                } else {
                    acc.y
                };
                let (lo, hi) = (sh.y[0], sh.y[sh.y.len() - 1]);
                if y < lo - 1e-12 || y > hi + 1e-12 {
                    return Err(fail(format!(
                        "y = {} is outside the stations of modes[{i}].shape ({lo} to {hi}{})",
                        acc.y,
                        if sh.is_half_span() { ", mirrored" } else { "" }
                    )));
                }
                let at = |v: &[T]| crate::vehicle::geometry::interpolate(&sh.y, v, &T::cst(y));
                let x_s = x_cg.clone() + acc.x;
                let up = at(&sh.plunge) - at(&sh.twist) * (x_s - at(&sh.x_axis));
                terms.push((row, -up));
            }
        }
        let combine = |mat: &DMatrix<T>| -> Vec<T> {
            (0..mat.ncols())
                .map(|k| {
                    terms
                        .iter()
                        .fold(T::zero(), |s, (r, f)| s + f.clone() * mat[(*r, k)].clone())
                })
                .collect()
        };
        c_rows.push(combine(&m.a));
        d_rows.push(combine(&m.b));
    }
    let extend = |mat: &DMatrix<T>, rows: &[Vec<T>]| {
        let mut out = DMatrix::<T>::zeros(mat.nrows() + rows.len(), mat.ncols());
        out.rows_mut(0, mat.nrows()).copy_from(mat);
        for (k, r) in rows.iter().enumerate() {
            for (j, x) in r.iter().enumerate() {
                out[(mat.nrows() + k, j)] = x.clone();
            }
        }
        out
    };
    m.c = extend(&m.c, &c_rows);
    m.d = extend(&m.d, &d_rows);
    m.outputs
        .extend(veh.accelerometers.iter().map(|a| a.name.clone()));
    Ok(m)
}
