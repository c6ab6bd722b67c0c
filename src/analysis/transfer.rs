//! SISO transfer functions of a model (paper Eq. 42, Table 13): poles
//! (eigenvalues of `A`), transmission zeros from the system pencil
//! (`linalg::transmission_zeros`, not polynomial roots), the gain `K` of
//! `G(s) = K prod(s - z_i) / prod(s - p_i)`, the paper's factored form and
//! the numerator and denominator polynomials where their coefficients fit in
//! f64 (at 100 modes they do not: [`Polynomials::Unavailable`]).

use super::AnalysisError;
use crate::linalg::{eigen, poly_coefficients, siso_gain, transmission_zeros};
use crate::model::StateSpace;
use nalgebra::Complex;
use serde::Serialize;

/// A real root or a complex pair of a factored polynomial.
#[derive(Debug, Clone, Serialize)]
pub struct Factor {
    pub re: f64,
    /// `Im > 0` member of a pair; 0 for a real root.
    pub im: f64,
    /// `|root|`, rad/s.
    pub wn: f64,
    /// `-Re / |root|` (1 or -1 for a real root, 0 at the origin:
    /// [`crate::analysis::quantity`]).
    pub zeta: f64,
}

impl Factor {
    fn new(z: Complex<f64>) -> Self {
        let wn = z.norm();
        Factor {
            re: z.re,
            im: z.im.abs(),
            wn,
            zeta: super::quantity::wn_zeta(z).1,
        }
    }
    /// The paper's notation: `[a]` for `(s + a)`, `[zeta, omega]` for
    /// `(s^2 + 2 zeta omega s + omega^2)` (Table 13 puts zeta first).
    pub fn bracket(&self) -> String {
        if self.im == 0.0 {
            format!("[{}]", sig(-self.re))
        } else {
            format!("[{}, {}]", sig(self.zeta), sig(self.wn))
        }
    }
}

/// Four significant digits, as the paper prints.
fn sig(x: f64) -> String {
    // roots at the origin come out of the pencil at round-off level
    if x.abs() < 1e-10 {
        return "0".into();
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

/// One input-output transfer function.
#[derive(Debug, Clone, Serialize)]
pub struct TransferFunction {
    pub output: String,
    pub input: String,
    /// `K` in `K prod(s - z) / prod(s - p)`: the high-frequency coefficient.
    pub gain: f64,
    pub zeros: Vec<Factor>,
    pub poles: Vec<Factor>,
    /// Numerator coefficients, highest power first (`K prod(s - z)`); empty
    /// (and left out of the JSON) when `polynomials` is `Unavailable`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub numerator: Vec<f64>,
    /// Denominator coefficients, highest power first (monic); empty when
    /// `polynomials` is `Unavailable`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub denominator: Vec<f64>,
    /// Whether `numerator` and `denominator` could be formed.
    pub polynomials: Polynomials,
    /// Steady-state gain `G(0)` (None when `A` has a pole at the origin).
    pub dc_gain: Option<f64>,
}

/// Whether the polynomial coefficients of a [`TransferFunction`] exist in
/// f64. JSON: `{"status": "available"}` or `{"status": "unavailable",
/// "reason": "..."}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Polynomials {
    Available,
    /// A coefficient of the numerator or denominator is outside the f64
    /// range (e.g. the denominator's constant term, the product of all pole
    /// moduli, for a 100-mode aircraft); the factored form is exact.
    Unavailable {
        reason: String,
    },
}

/// Real roots and one member of each conjugate pair, largest `|root|` first.
fn factors(roots: &[Complex<f64>]) -> Vec<Factor> {
    let scale = roots.iter().map(|z| z.norm()).fold(1.0, f64::max);
    let mut f: Vec<Factor> = roots
        .iter()
        .filter(|z| z.im > 1e-12 * scale || z.im.abs() <= 1e-12 * scale)
        .map(|z| {
            Factor::new(if z.im.abs() <= 1e-12 * scale {
                Complex::new(z.re, 0.0)
            } else {
                *z
            })
        })
        .collect();
    f.sort_by(|a, b| b.wn.total_cmp(&a.wn));
    f
}

impl TransferFunction {
    /// `K [z..] / [p..]` in the paper's notation (Table 13).
    pub fn factored(&self) -> String {
        let num: String = self.zeros.iter().map(|f| f.bracket()).collect();
        let den: String = self.poles.iter().map(|f| f.bracket()).collect();
        format!("{}{} / {}", sig(self.gain), num, den)
    }
}

/// The transfer function from `input` to `output` of a model.
pub fn transfer_function(
    m: &StateSpace<f64>,
    output: &str,
    input: &str,
) -> Result<TransferFunction, AnalysisError> {
    let k = m
        .output_index(output)
        .ok_or_else(|| AnalysisError::UnknownSignal {
            what: "output",
            name: output.to_string(),
            message: format!(
                "unknown output `{output}` (valid outputs: {})",
                m.outputs.join(", ")
            ),
        })?;
    let j = m
        .input_index(input)
        .ok_or_else(|| AnalysisError::UnknownSignal {
            what: "input",
            name: input.to_string(),
            message: format!(
                "unknown input `{input}` (valid inputs: {})",
                m.inputs.join(", ")
            ),
        })?;
    let b = m.b.columns(j, 1).clone_owned();
    let c = m.c.rows(k, 1).clone_owned();
    let d = m.d.view((k, j), (1, 1)).clone_owned();
    let poles = eigen(&m.a)?.values;
    let zeros = transmission_zeros(&m.a, &b, &c, &d)?;
    let gain = siso_gain(&m.a, &b, &c, &d, &zeros, &poles)?;
    let (numerator, denominator, polynomials) = match (
        poly_coefficients(&zeros, gain),
        poly_coefficients(&poles, 1.0),
    ) {
        (Ok(num), Ok(den)) => (num, den, Polynomials::Available),
        (num, den) => {
            let reason = [("numerator", num.err()), ("denominator", den.err())]
                .iter()
                .filter_map(|(which, e)| e.map(|e| format!("{which}: {e}")))
                .collect::<Vec<_>>()
                .join("; ");
            (vec![], vec![], Polynomials::Unavailable { reason })
        }
    };
    let dc_gain = m.a.clone().lu().solve(&b).and_then(|x| {
        let g = d[(0, 0)] - (&c * x)[(0, 0)];
        (poles.iter().all(|p| p.norm() > 1e-9) && g.is_finite()).then_some(g)
    });
    Ok(TransferFunction {
        output: output.into(),
        input: input.into(),
        gain,
        zeros: factors(&zeros),
        poles: factors(&poles),
        numerator,
        denominator,
        polynomials,
        dc_gain,
    })
}
