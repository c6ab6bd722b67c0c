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
use super::AnalysisError;
use crate::linalg::{eigen, zoh};
use crate::model::StateSpace;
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

/// Most time steps one simulation may take: 5e7 steps of a 10-state model
/// take about 10 s on the project's machine (`cargo bench --bench
/// response`: 2 ms per 10^4 steps), so the limit bounds the run time; the
/// streaming path ([`simulate_each`]) keeps memory independent of it.
pub const MAX_SAMPLES: usize = 50_000_000;

/// Most output values a stored [`Response`] ([`simulate`], [`step`],
/// [`impulse`]) may hold: 2e7 values are 160 MB. Longer histories go
/// through [`simulate_each`], which stores nothing.
pub const MAX_STORED: usize = 20_000_000;

/// Why a time response cannot be computed.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ResponseError {
    #[error("time step must be positive and finite, got {dt}")]
    Step { dt: f64 },
    #[error("end time must be non-negative and finite, got {t_end}")]
    End { t_end: f64 },
    #[error(
        "{} samples (t_end / dt + 1, t_end = {} s, dt = {} s) exceed the limit of {} samples \
         per simulation: increase dt or shorten t_end",
        crate::fmt::sig(*samples, 3), crate::fmt::sig(*t_end, 4), crate::fmt::sig(*dt, 4),
        crate::fmt::grouped(*limit)
    )]
    TooManySamples {
        samples: f64,
        t_end: f64,
        dt: f64,
        limit: usize,
    },
    #[error(
        "{} samples x {outputs} outputs exceed the {} values a stored response may hold: \
         use `simulate_each` (streaming) or fewer samples",
        crate::fmt::grouped(*samples), crate::fmt::grouped(*limit)
    )]
    TooManyStored {
        samples: usize,
        outputs: usize,
        limit: usize,
    },
    #[error(
        "the response left the floating-point range at t = {} s (output `{output}`){}",
        crate::fmt::sig(*t, 4),
        if *growth > 0.0 {
            format!(
                ": the model is unstable (largest Re(lambda) = {} 1/s grows like \
                 e^(Re(lambda) t)); shorten t_end",
                crate::fmt::sig(*growth, 3)
            )
        } else {
            String::new()
        }
    )]
    Overflow { output: String, t: f64, growth: f64 },
}

/// The number of samples `t = 0, dt, .., t_end` (`floor(t_end / dt) + 1`),
/// checked against [`MAX_SAMPLES`] before anything is allocated.
pub fn sample_count(t_end: f64, dt: f64) -> Result<usize, ResponseError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ResponseError::Step { dt });
    }
    if !(t_end.is_finite() && t_end >= 0.0) {
        return Err(ResponseError::End { t_end });
    }
    // in f64 first: `t_end / dt` may exceed usize::MAX
    let n = (t_end / dt + 1e-9).floor() + 1.0;
    if n.is_nan() || n > MAX_SAMPLES as f64 {
        return Err(ResponseError::TooManySamples {
            samples: n,
            t_end,
            dt,
            limit: MAX_SAMPLES,
        });
    }
    Ok(n as usize)
}

fn check_stored(model: &StateSpace<f64>, n: usize) -> Result<(), ResponseError> {
    let p = model.outputs.len().max(1);
    if n.saturating_mul(p) > MAX_STORED {
        return Err(ResponseError::TooManyStored {
            samples: n,
            outputs: p,
            limit: MAX_STORED,
        });
    }
    Ok(())
}

/// Simulate from `x(0) = 0` with the input samples `u[s]` (one vector of
/// `model.inputs.len()` values per sample, held constant over each `dt`:
/// zero-order hold). Returns one sample per entry of `u`, at `t = s dt`.
pub fn simulate(
    model: &StateSpace<f64>,
    u: &[Vec<f64>],
    dt: f64,
) -> Result<Response, AnalysisError> {
    let m = model.inputs.len();
    if let Some((s, row)) = u.iter().enumerate().find(|(_, r)| r.len() != m) {
        return Err(AnalysisError::InvalidArgument(format!(
            "input sample {s} has {} values; the model has {m} inputs ({})",
            row.len(),
            model.inputs.join(", ")
        )));
    }
    stored(model, None, u.len(), dt, |s, row| {
        row.copy_from_slice(&u[s])
    })
}

/// Run [`simulate_each`] and keep every sample of every output.
fn stored(
    model: &StateSpace<f64>,
    x0: Option<DVector<f64>>,
    n: usize,
    dt: f64,
    input: impl FnMut(usize, &mut [f64]),
) -> Result<Response, AnalysisError> {
    check_stored(model, n)?;
    let p = model.outputs.len();
    let mut y = vec![Vec::with_capacity(n); p];
    simulate_each(model, x0, n, dt, input, |_, ys| {
        for (k, v) in ys.iter().enumerate() {
            y[k].push(*v);
        }
        Ok::<(), AnalysisError>(())
    })?;
    Ok(Response {
        t: (0..n).map(|s| s as f64 * dt).collect(),
        outputs: model.outputs.clone(),
        y,
    })
}

/// The streaming simulation behind every response: `n` exact-ZOH samples
/// from `x(0) = x0` (default 0), with `input(s, u)` filling the input
/// vector of sample `s` (held over `[s dt, (s+1) dt)`) and `visit(s, y)`
/// receiving all outputs at `t = s dt`. Nothing is stored, so memory does
/// not grow with `n` (checked against [`MAX_SAMPLES`]). A non-finite output
/// (an unstable model simulated past the floating-point range) stops the
/// run with [`ResponseError::Overflow`].
pub fn simulate_each<E: From<AnalysisError>>(
    model: &StateSpace<f64>,
    x0: Option<DVector<f64>>,
    n: usize,
    dt: f64,
    mut input: impl FnMut(usize, &mut [f64]),
    mut visit: impl FnMut(usize, &[f64]) -> Result<(), E>,
) -> Result<(), E> {
    sample_count(dt * n.saturating_sub(1) as f64, dt).map_err(AnalysisError::from)?;
    let ns = model.n_states();
    let m = model.inputs.len();
    let p = model.outputs.len();
    let (ad, bd) = zoh(&model.a, &model.b, dt).map_err(AnalysisError::from)?;
    let mut x = x0.unwrap_or_else(|| DVector::zeros(ns));
    let mut next = DVector::zeros(ns);
    let mut u = DVector::zeros(m);
    let mut y = DVector::zeros(p);
    for s in 0..n {
        u.fill(0.0);
        input(s, u.as_mut_slice());
        // y = C x + D u; x <- Ad x + Bd u (no allocation per step)
        y.gemv(1.0, &model.c, &x, 0.0);
        y.gemv(1.0, &model.d, &u, 1.0);
        if let Some(k) = y.iter().position(|v| !v.is_finite()) {
            let growth = eigen(&model.a)
                .map(|e| {
                    e.values
                        .iter()
                        .map(|l| l.re)
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .unwrap_or(f64::NAN);
            return Err(E::from(AnalysisError::from(ResponseError::Overflow {
                output: model.outputs[k].clone(),
                t: s as f64 * dt,
                growth,
            })));
        }
        visit(s, y.as_slice())?;
        next.gemv(1.0, &ad, &x, 0.0);
        next.gemv(1.0, &bd, &u, 1.0);
        std::mem::swap(&mut x, &mut next);
    }
    Ok(())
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
) -> Result<Response, AnalysisError> {
    let j = input_index(model, input)?;
    let ns = sample_count(t_end, dt)?;
    stored(model, None, ns, dt, |_, u| u[j] = amplitude)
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
) -> Result<Response, AnalysisError> {
    let j = input_index(model, input)?;
    let ns = sample_count(t_end, dt)?;
    let x0 = model.b.column(j) * amplitude;
    stored(model, Some(x0), ns, dt, |_, _| {})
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
) -> Result<Vec<f64>, AnalysisError> {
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
pub fn dc_gain(
    model: &StateSpace<f64>,
    output: &str,
    input: &str,
) -> Result<Option<f64>, AnalysisError> {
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
) -> Result<Vec<Complex<f64>>, AnalysisError> {
    let k = output_index(model, output)?;
    let j = input_index(model, input)?;
    let n = model.n_states();
    let a = model.a.map(|x| Complex::new(x, 0.0));
    let b = model.b.column(j).map(|x| Complex::new(x, 0.0));
    omegas
        .iter()
        .map(|&w| {
            if !w.is_finite() {
                return Err(AnalysisError::InvalidArgument(format!(
                    "frequency must be finite, got {w}"
                )));
            }
            let m = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, w) - &a;
            let x = m.lu().solve(&b).ok_or_else(|| {
                AnalysisError::InvalidArgument(format!(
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
pub fn log_space(wmin: f64, wmax: f64, n: usize) -> Result<Vec<f64>, AnalysisError> {
    if !(wmin.is_finite() && wmax.is_finite() && wmin > 0.0 && wmax > wmin) || n < 2 {
        return Err(AnalysisError::InvalidArgument(format!(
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
