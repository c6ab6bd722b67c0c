//! Time and frequency responses of a [`StateSpace`] model (paper Section VI:
//! the step responses of the centerbody pitch rate `q_cb` to -1 deg flap
//! deflections in Figures 4, 12 and 14-17).
//!
//! - [`simulate`], [`step`], [`impulse`]: exact zero-order-hold
//!   discretization (`linalg::zoh`, Van Loan 1978) of `x' = A x + B u`
//!   (paper Eqs. 18-19): `x[k+1] = Ad x[k] + Bd u[k]`, `y[k] = C x[k] + D u[k]`,
//!   every output returned with its name. For a step (piecewise-constant
//!   input) the samples are exact, not an integration-rule approximation.
//! - [`step_modal`]: the same step response from the eigen-decomposition
//!   `A = V diag(lambda) W` (paper Eqs. 42-46), for verification:
//!   `y_k(t) = sum_i R_kij (e^{lambda_i t} - 1) / lambda_i u + D_kj u` with
//!   `R_kij = (c_k v_i)(w_i b_j)`; for `lambda_i -> 0` (a pure integrator)
//!   the factor tends to `t`.
//! - [`frequency_response`]: `C (j w I - A)^-1 B + D` by a complex LU solve,
//!   with [`magnitude_db`] and the unwrapped [`phase_deg`].
//! - [`dc_gain`]: `-C A^-1 B + D`, where `A` is nonsingular.

use super::residues::{controllability, input_index, observability, output_index};
use crate::linalg::{eigen, zoh};
use crate::model::StateSpace;
use crate::Error;
use nalgebra::{Complex, DMatrix, DVector};

/// Sampled responses of every output of a model.
#[derive(Debug, Clone)]
pub struct Response {
    /// Sample times (s), starting at 0.
    pub t: Vec<f64>,
    /// Output names, as in [`StateSpace::outputs`].
    pub outputs: Vec<String>,
    /// `y[k][s]`: output `k` at sample `s`.
    pub y: Vec<Vec<f64>>,
}

impl Response {
    /// The time history of one output, by name.
    pub fn output(&self, name: &str) -> Option<&[f64]> {
        self.outputs
            .iter()
            .position(|o| o == name)
            .map(|k| self.y[k].as_slice())
    }
}

fn check_dt(dt: f64, t_end: f64) -> Result<usize, Error> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::usage(format!(
            "time step must be positive and finite, got {dt}"
        )));
    }
    if !(t_end.is_finite() && t_end >= 0.0) {
        return Err(Error::usage(format!(
            "end time must be non-negative and finite, got {t_end}"
        )));
    }
    let n = (t_end / dt + 1e-9).floor() as usize + 1;
    if n > 50_000_000 {
        return Err(Error::usage(format!(
            "{n} samples requested (t_end / dt); increase dt or shorten t_end"
        )));
    }
    Ok(n)
}

/// Simulate from `x(0) = 0` with the input samples `u[s]` (one vector of
/// `model.inputs.len()` values per sample, held constant over each `dt`:
/// zero-order hold). Returns one sample per entry of `u`, at `t = s dt`.
pub fn simulate(model: &StateSpace<f64>, u: &[Vec<f64>], dt: f64) -> Result<Response, Error> {
    simulate_from(model, None, u, dt)
}

fn simulate_from(
    model: &StateSpace<f64>,
    x0: Option<DVector<f64>>,
    u: &[Vec<f64>],
    dt: f64,
) -> Result<Response, Error> {
    check_dt(dt, 0.0)?;
    let n = model.n_states();
    let m = model.inputs.len();
    if let Some((s, row)) = u.iter().enumerate().find(|(_, r)| r.len() != m) {
        return Err(Error::usage(format!(
            "input sample {s} has {} values; the model has {m} inputs ({})",
            row.len(),
            model.inputs.join(", ")
        )));
    }
    let (ad, bd) = zoh(&model.a, &model.b, dt)?;
    let p = model.outputs.len();
    let mut y = vec![Vec::with_capacity(u.len()); p];
    let mut x = x0.unwrap_or_else(|| DVector::zeros(n));
    let mut t = Vec::with_capacity(u.len());
    for (s, us) in u.iter().enumerate() {
        let uv = DVector::from_column_slice(us);
        let ys = &model.c * &x + &model.d * &uv;
        for k in 0..p {
            y[k].push(ys[k]);
        }
        t.push(s as f64 * dt);
        x = &ad * &x + &bd * &uv;
    }
    Ok(Response {
        t,
        outputs: model.outputs.clone(),
        y,
    })
}

/// Step response to `amplitude` (input units, rad for a control surface)
/// on `input` from `t = 0` to `t_end` every `dt` (exact ZOH samples).
/// The paper's Figures 4, 12, 14-17 use `amplitude = -1 deg`.
pub fn step(
    model: &StateSpace<f64>,
    input: &str,
    amplitude: f64,
    t_end: f64,
    dt: f64,
) -> Result<Response, Error> {
    let j = input_index(model, input)?;
    let ns = check_dt(dt, t_end)?;
    let mut row = vec![0.0; model.inputs.len()];
    row[j] = amplitude;
    simulate(model, &vec![row; ns], dt)
}

/// Impulse response `y(t) = C e^{A t} B amplitude` (the `D` feedthrough's
/// delta at `t = 0` is not represented), sampled exactly: `x(0+) = B
/// amplitude`, then `x[k+1] = Ad x[k]`.
pub fn impulse(
    model: &StateSpace<f64>,
    input: &str,
    amplitude: f64,
    t_end: f64,
    dt: f64,
) -> Result<Response, Error> {
    let j = input_index(model, input)?;
    let ns = check_dt(dt, t_end)?;
    let x0 = model.b.column(j) * amplitude;
    let zeros = vec![vec![0.0; model.inputs.len()]; ns];
    simulate_from(model, Some(x0), &zeros, dt)
}

/// `(e^{lambda t} - 1) / lambda`, tending to `t` as `lambda t -> 0`.
fn step_factor(lambda: Complex<f64>, t: f64) -> Complex<f64> {
    let z = lambda * t;
    if z.norm() < 1e-6 {
        // Taylor series: t (1 + z/2 + z^2/6).
        Complex::new(t, 0.0) * (Complex::new(1.0, 0.0) + z / 2.0 + z * z / 6.0)
    } else {
        (z.exp() - 1.0) / lambda
    }
}

/// The step response of `output` to `amplitude` on `input` at the times
/// `t`, from the modal expansion (paper Eqs. 42-46):
/// `y(t) = sum_i R_i (e^{lambda_i t} - 1)/lambda_i amplitude + D amplitude`.
/// Independent of the matrix exponential; used to verify [`step`].
pub fn step_modal(
    model: &StateSpace<f64>,
    output: &str,
    input: &str,
    amplitude: f64,
    t: &[f64],
) -> Result<Vec<f64>, Error> {
    let k = output_index(model, output)?;
    let j = input_index(model, input)?;
    let e = eigen(&model.a)?;
    let terms: Vec<(Complex<f64>, Complex<f64>)> = (0..e.len())
        .map(|i| {
            (
                e.values[i],
                observability(model, &e, k, i) * controllability(model, &e, i, j),
            )
        })
        .collect();
    let d = model.d[(k, j)];
    Ok(t.iter()
        .map(|&ti| {
            let s: Complex<f64> = terms.iter().map(|&(l, r)| r * step_factor(l, ti)).sum();
            (s.re + d) * amplitude
        })
        .collect())
}

/// The DC gain `-C A^-1 B + D` from `input` to `output` (output units per
/// input unit), or `None` when `A` is singular (an eigenvalue within
/// `1e-10 max(1, |lambda|max)` of zero: a pure integrator has no DC gain).
/// The steady state of the step response, when every pole is stable.
pub fn dc_gain(model: &StateSpace<f64>, output: &str, input: &str) -> Result<Option<f64>, Error> {
    let k = output_index(model, output)?;
    let j = input_index(model, input)?;
    let e = eigen(&model.a)?;
    let big = e.values.iter().map(|l| l.norm()).fold(1.0, f64::max);
    if e.values.iter().any(|l| l.norm() <= 1e-10 * big) {
        return Ok(None);
    }
    let b = model.b.column(j).clone_owned();
    let Some(x) = model.a.clone().lu().solve(&b) else {
        return Ok(None);
    };
    let y: f64 = (0..model.n_states()).map(|s| model.c[(k, s)] * x[s]).sum();
    Ok(Some(-y + model.d[(k, j)]))
}

/// `C (j w I - A)^-1 B + D` from `input` to `output` at each `w` (rad/s),
/// by a complex LU solve per frequency. A frequency on a pole of `A` is a
/// usage error.
pub fn frequency_response(
    model: &StateSpace<f64>,
    output: &str,
    input: &str,
    omegas: &[f64],
) -> Result<Vec<Complex<f64>>, Error> {
    let k = output_index(model, output)?;
    let j = input_index(model, input)?;
    let n = model.n_states();
    let a = model.a.map(|x| Complex::new(x, 0.0));
    let b = model.b.column(j).map(|x| Complex::new(x, 0.0));
    omegas
        .iter()
        .map(|&w| {
            if !w.is_finite() {
                return Err(Error::usage(format!("frequency must be finite, got {w}")));
            }
            let m = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, w) - &a;
            let x = m.lu().solve(&b).ok_or_else(|| {
                Error::usage(format!(
                    "w = {w} rad/s is a pole of the {} model",
                    model.kind.name()
                ))
            })?;
            let y: Complex<f64> = (0..n).map(|s| x[s] * model.c[(k, s)]).sum();
            Ok(y + model.d[(k, j)])
        })
        .collect()
}

/// `20 log10 |H|` (dB).
pub fn magnitude_db(h: &[Complex<f64>]) -> Vec<f64> {
    h.iter().map(|z| 20.0 * z.norm().log10()).collect()
}

/// Phase `arg H` in degrees, unwrapped along the frequency grid (jumps of
/// more than 180 deg between neighbours are removed by multiples of 360).
pub fn phase_deg(h: &[Complex<f64>]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(h.len());
    for z in h {
        let mut p = z.arg().to_degrees();
        if let Some(&prev) = out.last() {
            p += 360.0 * ((prev - p) / 360.0).round();
        }
        out.push(p);
    }
    out
}

/// `n` frequencies spaced logarithmically from `wmin` to `wmax` (rad/s).
pub fn log_space(wmin: f64, wmax: f64, n: usize) -> Result<Vec<f64>, Error> {
    if !(wmin.is_finite() && wmax.is_finite() && wmin > 0.0 && wmax > wmin) || n < 2 {
        return Err(Error::usage(format!(
            "frequency range: need 0 < wmin < wmax and at least 2 points, got wmin = {wmin}, wmax = {wmax}, n = {n}"
        )));
    }
    let (a, b) = (wmin.ln(), wmax.ln());
    Ok((0..n)
        .map(|i| (a + (b - a) * i as f64 / (n - 1) as f64).exp())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ModelKind;

    fn first_order() -> StateSpace<f64> {
        // x' = -2 x + u, y = [x; x + u]
        StateSpace {
            kind: ModelKind::Rigid,
            a: DMatrix::from_row_slice(1, 1, &[-2.0]),
            b: DMatrix::from_row_slice(1, 1, &[1.0]),
            c: DMatrix::from_row_slice(2, 1, &[1.0, 1.0]),
            d: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            states: vec!["x".into()],
            inputs: vec!["u".into()],
            outputs: vec!["y".into(), "yd".into()],
            speed: 1.0,
            density: 1.0,
        }
    }

    #[test]
    fn first_order_step_is_exact() {
        let m = first_order();
        let r = step(&m, "u", 2.0, 3.0, 0.01).unwrap();
        assert_eq!(r.t.len(), 301);
        for (s, &t) in r.t.iter().enumerate() {
            let exact = 1.0 - (-2.0 * t).exp(); // 2 * (1 - e^-2t)/2
            assert!((r.y[0][s] - exact).abs() < 1e-12);
            assert!((r.y[1][s] - exact - 2.0).abs() < 1e-12);
        }
        let modal = step_modal(&m, "y", "u", 2.0, &r.t).unwrap();
        assert!(modal
            .iter()
            .zip(&r.y[0])
            .all(|(a, b)| (a - b).abs() < 1e-12));
        assert!((dc_gain(&m, "y", "u").unwrap().unwrap() - 0.5).abs() < 1e-14);
        let imp = impulse(&m, "u", 1.0, 1.0, 0.1).unwrap();
        assert!((imp.y[0][10] - (-2.0f64).exp()).abs() < 1e-12);
        let h = frequency_response(&m, "y", "u", &[2.0]).unwrap();
        assert!((h[0] - Complex::new(1.0, 0.0) / Complex::new(2.0, 2.0)).norm() < 1e-14);
        assert!((phase_deg(&h)[0] + 45.0).abs() < 1e-12);
    }

    #[test]
    fn integrator_has_no_dc_gain_and_modal_uses_t() {
        let mut m = first_order();
        m.a[(0, 0)] = 0.0;
        assert!(dc_gain(&m, "y", "u").unwrap().is_none());
        let y = step_modal(&m, "y", "u", 1.0, &[0.0, 1.5]).unwrap();
        assert!((y[1] - 1.5).abs() < 1e-12);
        let r = step(&m, "u", 1.0, 1.5, 0.5).unwrap();
        assert!((r.y[0][3] - 1.5).abs() < 1e-12);
    }

    #[test]
    fn phase_unwraps() {
        let h: Vec<Complex<f64>> = [170.0f64, -170.0, -100.0]
            .iter()
            .map(|d| Complex::from_polar(1.0, d.to_radians()))
            .collect();
        let p = phase_deg(&h);
        assert!((p[1] - 190.0).abs() < 1e-9 && (p[2] - 260.0).abs() < 1e-9);
    }
}
