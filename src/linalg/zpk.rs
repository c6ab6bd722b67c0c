//! The zero-pole-gain form of SISO transfer functions: the constant `K` of
//! `G(s) = K prod(s - z_i) / prod(s - p_j)` (from the zeros of
//! [`super::transmission_zeros`] and the poles), and polynomial coefficients
//! from roots, formed only where they fit in f64.

use nalgebra::{Complex, DMatrix};

use super::zeros::check_shapes;
use super::LinalgError;

/// The constant `K` in `G(s) = K prod(s - z_i) / prod(s - p_j)` for a SISO
/// system, given its zeros (e.g. from [`transmission_zeros`](super::transmission_zeros)) and poles (the
/// eigenvalues of `A`).
///
/// `G(s0) = C (s0 I - A)^-1 B + D` is evaluated by complex LU at three points
/// `s0` and divided by the product form (summed in logarithms, so high
/// orders do not overflow). The points are the best of a grid in the upper
/// half plane, `|s0| = rho {1/4, 1/2, 3/4, 1, 5/4, 8/5}` with `rho` the
/// spectral radius of `A`, ranked by distance to the nearest pole or zero:
/// not beyond the spectrum, where for a high relative degree `r` the
/// rounding in `G(s0) ~ K / s0^r` grows like `|s0|^(r-1)`, and not near large
/// (possibly spurious) zeros. The three estimates must agree to 1e-5
/// relative and be real to that accuracy (well-conditioned systems reach
/// ~1e-12; the slack is for clustered or far-out ill-conditioned zeros), otherwise the zeros/poles do not
/// belong to the system (or are very inaccurate) and
/// [`LinalgError::GainMismatch`] is returned. `G = 0` gives `K = 0`.
pub fn siso_gain(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    zeros: &[Complex<f64>],
    poles: &[Complex<f64>],
) -> Result<f64, LinalgError> {
    check_shapes("siso_gain", a, b, c, d)?;
    if b.ncols() != 1 || c.nrows() != 1 {
        return Err(LinalgError::InvalidInput {
            what: format!(
                "siso_gain: the system must be SISO, got {} outputs and {} inputs",
                c.nrows(),
                b.ncols()
            ),
        });
    }
    if zeros
        .iter()
        .chain(poles)
        .any(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(LinalgError::NonFinite);
    }
    let points = gain_points(zeros, poles);
    let mut gains = [Complex::new(0.0, 0.0); 3];
    for (k, &s0) in points.iter().enumerate() {
        let g = eval_siso(a, b, c, d, s0)?;
        if g == Complex::new(0.0, 0.0) {
            continue;
        }
        let mut log = g.ln();
        for p in poles {
            log += (s0 - p).ln();
        }
        for z in zeros {
            log -= (s0 - z).ln();
        }
        gains[k] = log.exp();
    }
    if gains
        .iter()
        .any(|g| !(g.re.is_finite() && g.im.is_finite()))
    {
        return Err(LinalgError::Overflow {
            what: "siso_gain".into(),
        });
    }
    let k = gains.iter().map(|g| g.re).sum::<f64>() / 3.0;
    let spread = gains.iter().map(|g| (g - k).norm()).fold(0.0, f64::max);
    if spread == 0.0 {
        return Ok(k);
    }
    let rel = spread / k.abs();
    if rel.is_nan() || rel > 1e-5 {
        return Err(LinalgError::GainMismatch { spread: rel });
    }
    Ok(k)
}

/// Real coefficients, highest power first, of the monic polynomial
/// `prod(s - r_i)`: `[1, c_1, ..., c_n]`. The roots should be closed under
/// conjugation (as [`transmission_zeros`](super::transmission_zeros) and eigenvalues of real matrices
/// are); the imaginary parts of the coefficients, zero for such root sets up
/// to rounding, are dropped.
pub fn poly_from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut coef = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        coef.push(Complex::new(0.0, 0.0));
        for k in (1..coef.len()).rev() {
            let prev = coef[k - 1];
            coef[k] -= r * prev;
        }
    }
    coef.into_iter().map(|z| z.re).collect()
}

/// Why polynomial coefficients were not formed: some nonzero coefficient of
/// `factor * prod(s - r_i)` lies outside the range of normal f64 numbers
/// (about `1e-307..1e308`); `max_log10` and `min_log10` are the decimal
/// exponents of its largest and smallest nonzero coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoefficientRange {
    pub degree: usize,
    pub max_log10: f64,
    pub min_log10: f64,
}

impl std::fmt::Display for CoefficientRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the degree-{} polynomial's coefficients span 1e{:.0} to 1e{:.0}, outside the f64 range",
            self.degree, self.min_log10, self.max_log10
        )
    }
}

/// Decimal exponents `log10 |c_k|` of the coefficients of `factor *
/// prod(s - r_i)`, highest power first, computed without overflow: with
/// `rho = max |r_i|`, `prod(s - r_i) = rho^n q(s / rho)`, where `q` has roots
/// in the unit disk (coefficients at most `2^n` in modulus), so
/// `log10 |c_k| = log10 |q_k| + k log10 rho + log10 |factor|`
/// (`-inf` for a zero coefficient).
pub fn poly_log10_magnitudes(roots: &[Complex<f64>], factor: f64) -> Vec<f64> {
    let rho = roots.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let (q, lrho) = if rho > 0.0 && rho.is_finite() {
        let scaled: Vec<Complex<f64>> = roots.iter().map(|z| z / rho).collect();
        (poly_from_roots(&scaled), rho.log10())
    } else {
        (poly_from_roots(roots), 0.0)
    };
    let lf = factor.abs().log10();
    q.iter()
        .enumerate()
        .map(|(k, c)| c.abs().log10() + k as f64 * lrho + lf)
        .collect()
}

/// Coefficients of `factor * prod(s - r_i)`, highest power first (as
/// [`poly_from_roots`] times `factor`), or, where a nonzero coefficient
/// would overflow f64 or fall below its normal range (high-order models:
/// the constant term of a 204-state denominator is the product of all
/// pole moduli, about 1e400 for a 100-mode aircraft), the range that
/// prevents it. The factored form (roots and `K`) is the representation
/// to use then.
pub fn poly_coefficients(
    roots: &[Complex<f64>],
    factor: f64,
) -> Result<Vec<f64>, CoefficientRange> {
    let logs = poly_log10_magnitudes(roots, factor);
    let nonzero = || logs.iter().copied().filter(|l| l.is_finite());
    let max_log10 = nonzero().fold(f64::NEG_INFINITY, f64::max);
    let min_log10 = nonzero().fold(f64::INFINITY, f64::min);
    let range = CoefficientRange {
        degree: roots.len(),
        max_log10,
        min_log10,
    };
    // (10^307.5 is below f64::MAX ~ 1.8e308; 1e-307 above its smallest
    // normal number ~ 2.2e-308)
    if max_log10 > 307.5 || min_log10 < -307.0 || !factor.is_finite() {
        return Err(range);
    }
    let c: Vec<f64> = poly_from_roots(roots).iter().map(|x| x * factor).collect();
    if c.iter().all(|x| x.is_finite()) {
        Ok(c)
    } else {
        Err(range)
    }
}

/// Three evaluation points for [`siso_gain`] (see there), best first.
fn gain_points(zeros: &[Complex<f64>], poles: &[Complex<f64>]) -> [Complex<f64>; 3] {
    let pmax = poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let zmax = zeros.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let rho = if pmax > 0.0 {
        pmax
    } else if zmax > 0.0 {
        zmax
    } else {
        1.0
    };
    let mut cands: Vec<(f64, Complex<f64>)> = Vec::with_capacity(96);
    for r in [0.25, 0.5, 0.75, 1.0, 1.25, 1.6] {
        for k in 0..16 {
            let s0 = Complex::from_polar(r * rho, (k as f64 + 0.5) * std::f64::consts::PI / 16.0);
            let gap = zeros
                .iter()
                .chain(poles)
                .map(|q| (s0 - q).norm())
                .fold(f64::INFINITY, f64::min);
            cands.push((gap, s0));
        }
    }
    // Stable sort, largest gap first; ties keep the grid order.
    cands.sort_by(|x, y| y.0.partial_cmp(&x.0).unwrap_or(std::cmp::Ordering::Equal));
    [cands[0].1, cands[1].1, cands[2].1]
}

/// `G(s0) = C (s0 I - A)^-1 B + D` for a SISO system (complex LU).
pub(crate) fn eval_siso(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s0: Complex<f64>,
) -> Result<Complex<f64>, LinalgError> {
    let n = a.nrows();
    if n == 0 {
        // (nalgebra's LU solve does not accept 0x0 systems.)
        return Ok(Complex::new(d[(0, 0)], 0.0));
    }
    let m = DMatrix::<Complex<f64>>::from_fn(n, n, |i, j| {
        let diag = if i == j { s0 } else { Complex::new(0.0, 0.0) };
        diag - a[(i, j)]
    });
    let bc = b.map(|x| Complex::new(x, 0.0));
    let x = m.lu().solve(&bc).ok_or_else(|| LinalgError::Singular {
        what: "siso_gain: s0 I - A".into(),
    })?;
    let g = (0..n).map(|i| x[(i, 0)] * c[(0, i)]).sum::<Complex<f64>>() + d[(0, 0)];
    if !(g.re.is_finite() && g.im.is_finite()) {
        return Err(LinalgError::Singular {
            what: "siso_gain: s0 I - A".into(),
        });
    }
    Ok(g)
}

#[cfg(test)]
mod tests;
