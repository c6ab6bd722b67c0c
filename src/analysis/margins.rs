//! Loop transfer function and classical stability margins of one static
//! output feedback loop (`[[feedback]]`, issue 14 part 4), with the loop
//! broken at its blended command.
//!
//! With the loop's gain set to 0 (the other loops closed), `G(s) = e^T (C
//! (sI - A)^-1 B + D) b` from the blended command `b` to the fed-back output
//! `e`; the loop closes `u = gain b y`, so the characteristic equation is
//! `1 - gain G = 0`, i.e. `1 + L = 0` with the return ratio
//!
//! ```text
//! L(j w) = -gain G(j w)
//! ```
//!
//! Gain margin: `1 / |L|` where `arg L = -180 deg` (phase crossover); phase
//! margin: `180 deg + arg L` where `|L| = 1` (gain crossover). Both are
//! refined by bisection between grid frequencies. When the open loop (gain
//! 0) is unstable, the margins are those of the Nyquist plot all the same;
//! stability of the closed loop is read from its poles
//! (`open_loop_unstable` counts the unstable open-loop poles).

use super::AnalysisError;
use crate::model::{assemble, ModelKind, StateSpace};
use crate::vehicle::Vehicle;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex;
use serde::Serialize;

/// One margin: its value and the frequency where it is read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Margin {
    pub value: f64,
    pub omega: f64,
}

/// Margins of one loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopMargins {
    /// Smallest gain margin (dB, `-20 log10 |L|` at a phase crossover);
    /// `None` when the phase never crosses -180 deg on the grid.
    pub gain_margin_db: Option<Margin>,
    /// Smallest phase margin (deg) over the gain crossovers; `None` when
    /// `|L|` never crosses 1.
    pub phase_margin_deg: Option<Margin>,
    /// Unstable poles of the loop opened (gain 0).
    pub open_loop_unstable: usize,
    /// The frequency grid (rad/s) and `L(j w)` on it.
    pub omegas: Vec<f64>,
    #[serde(skip)]
    pub return_ratio: Vec<Complex<f64>>,
}

/// The model with loop `l` opened, and the loop's blend vector and output row.
fn opened(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    l: usize,
) -> Result<(StateSpace<f64>, DVector<f64>, usize, f64), AnalysisError> {
    let Some(fb) = veh.feedback.get(l) else {
        return Err(AnalysisError::InvalidArgument(format!(
            "no feedback loop number {l} (the vehicle has {})",
            veh.feedback.len()
        )));
    };
    let gain = fb.gain;
    let mut open = veh.clone();
    open.feedback[l].gain = 0.0;
    let m = assemble(&open, kind)?;
    let o = m
        .output_index(&fb.output)
        .ok_or_else(|| AnalysisError::UnknownName {
            what: "output",
            name: fb.output.clone(),
            expected: format!("one of {}", m.outputs.join(", ")),
        })?;
    let mut b = DVector::zeros(m.b.ncols());
    for (&j, w) in fb.controls.iter().zip(&fb.blend) {
        b[j] += *w;
    }
    Ok((m, b, o, gain))
}

fn return_ratio(
    m: &StateSpace<f64>,
    b: &DVector<f64>,
    o: usize,
    gain: f64,
    w: f64,
) -> Complex<f64> {
    let n = m.n_states();
    let bb = (&m.b * b).map(|x| Complex::new(x, 0.0));
    let a = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, w)
        - m.a.map(|x| Complex::new(x, 0.0));
    let g = match a.lu().solve(&bb) {
        Some(x) => (0..n).map(|s| x[s] * m.c[(o, s)]).sum::<Complex<f64>>(),
        // on an open-loop pole: |L| infinite (reported as a large number
        // by the caller's grid, never as NaN)
        None => Complex::new(f64::MAX.sqrt(), 0.0),
    };
    let d: f64 = (0..b.len()).map(|j| m.d[(o, j)] * b[j]).sum();
    -(g + d) * gain
}

/// Bisection for a sign change of `f` on `[a, b]` (log-frequency).
fn bisect(mut a: f64, mut b: f64, f: &dyn Fn(f64) -> f64) -> f64 {
    let fa0 = f(a);
    for _ in 0..60 {
        let m = (a * b).sqrt();
        if (f(m) > 0.0) == (fa0 > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    (a * b).sqrt()
}

/// Margins of loop `l` of `veh` on the grid `omegas` (rad/s, increasing).
pub fn loop_margins(
    veh: &Vehicle<f64>,
    kind: ModelKind,
    l: usize,
    omegas: &[f64],
) -> Result<LoopMargins, AnalysisError> {
    if omegas.len() < 2 || omegas.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
        return Err(AnalysisError::InvalidArgument(
            "loop margins need at least 2 positive, finite frequencies".into(),
        ));
    }
    let (m, b, o, gain) = opened(veh, kind, l)?;
    let open_loop_unstable = crate::linalg::eigen(&m.a)?
        .values
        .iter()
        .filter(|z| z.re > 0.0)
        .count();
    let lw = |w: f64| return_ratio(&m, &b, o, gain, w);
    let ls: Vec<Complex<f64>> = omegas.iter().map(|&w| lw(w)).collect();
    let mut gm: Option<Margin> = None;
    let mut pm: Option<Margin> = None;
    for k in 1..omegas.len() {
        let (w0, w1) = (omegas[k - 1], omegas[k]);
        let (l0, l1) = (ls[k - 1], ls[k]);
        // phase crossover: Im L changes sign with Re L < 0
        if (l0.im > 0.0) != (l1.im > 0.0) && (l0.re < 0.0 || l1.re < 0.0) {
            let w = bisect(w0, w1, &|w| lw(w).im);
            let z = lw(w);
            if z.re < 0.0 && z.norm() > 0.0 {
                let g = -20.0 * z.norm().log10();
                if gm.is_none_or(|m| g.abs() < m.value.abs()) {
                    gm = Some(Margin { value: g, omega: w });
                }
            }
        }
        // gain crossover: |L| - 1 changes sign
        if (l0.norm() > 1.0) != (l1.norm() > 1.0) {
            let w = bisect(w0, w1, &|w| lw(w).norm() - 1.0);
            let z = lw(w);
            let p = 180.0 + z.arg().to_degrees();
            let p = if p > 180.0 { p - 360.0 } else { p };
            if pm.is_none_or(|m| p.abs() < m.value.abs()) {
                pm = Some(Margin { value: p, omega: w });
            }
        }
    }
    Ok(LoopMargins {
        gain_margin_db: gm,
        phase_margin_deg: pm,
        open_loop_unstable,
        omegas: omegas.to_vec(),
        return_ratio: ls,
    })
}
