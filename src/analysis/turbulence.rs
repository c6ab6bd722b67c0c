//! Continuous vertical turbulence: a shaping filter driven by unit white
//! noise feeds the model's gust input `w_gust`, and the stationary
//! covariance of the augmented system follows from the Lyapunov equation
//! `A P + P A^T + B B^T = 0` ([`crate::linalg::lyapunov`]). The RMS of an
//! output is `sqrt(C P C^T)`; its mean zero-crossing rate (Rice) is `N0 =
//! (1 / 2 pi) sqrt(C A P A^T C^T / C P C^T)` when the output has no
//! white-noise part in its rate (`C B = 0`).
//!
//! Spectra (one-sided, of the temporal frequency `w`, `tau = L / V`; both
//! filters are scaled so that the gust velocity's own RMS is `sigma`):
//! - Dryden (MIL-F-8785C vertical): `Phi(w) = sigma^2 (tau / pi) (1 + 3
//!   (tau w)^2) / (1 + (tau w)^2)^2`, exactly the filter `H(s) = sigma
//!   sqrt(tau) (1 + sqrt(3) tau s) / (1 + tau s)^2`;
//! - von Karman: the third-order rational approximation of MIL-HDBK-1797,
//!   `H(s) = K (1 + 2.7478 tau s + 0.3398 (tau s)^2) / (1 + 2.9958 tau s +
//!   1.9754 (tau s)^2 + 0.1539 (tau s)^3)`, within 1 % of the von Karman
//!   spectrum `sigma^2 (tau / pi) (1 + (8/3) (1.339 tau w)^2) / (1 + (1.339
//!   tau w)^2)^(11/6)` up to `tau w = 3`, 3 % to 10, 10 % to 30; above, it
//!   falls as `w^-2` instead of `w^-5/3` (0.64 of the spectrum at `tau w =
//!   100`, 0.44 at 300). Its raw variance is 0.962 `sigma^2`; `K` scales it
//!   to `sigma^2`.
//!
//! Gradients: the evaluation path computes `P` (and the adjoint `Q` of
//! `A^T Q + Q A + C^T C = 0`) in f64, and the first derivative of `J = C P
//! C^T` from the derivative parts of `A`, `B`, `C` as
//! `tr(Q (dA P + P dA^T + dB B^T + B dB^T)) + 2 C P dC^T`
//! ([`quadratic_cost`]): one extra solve for all parameters.

use crate::linalg::{lyapunov, LyapunovError};
use crate::model::StateSpace;
use crate::Scalar;
use nalgebra::DMatrix;

/// The turbulence spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spectrum {
    Dryden,
    VonKarman,
}

impl Spectrum {
    pub fn name(self) -> &'static str {
        match self {
            Spectrum::Dryden => "dryden",
            Spectrum::VonKarman => "von_karman",
        }
    }
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "dryden" => Some(Spectrum::Dryden),
            "von_karman" | "vonkarman" | "karman" => Some(Spectrum::VonKarman),
            _ => None,
        }
    }
    /// `(numerator, denominator)` coefficients of the normalized filter in
    /// `x = tau s`, ascending powers.
    fn coefficients(self) -> (&'static [f64], &'static [f64]) {
        match self {
            Spectrum::Dryden => (&[1.0, SQRT3], &[1.0, 2.0, 1.0]),
            Spectrum::VonKarman => (&[1.0, 2.7478, 0.3398], &[1.0, 2.9958, 1.9754, 0.1539]),
        }
    }
}

const SQRT3: f64 = 1.732_050_807_568_877_2;

/// Default scale length: 2,500 ft (762 m), MIL-F-8785C above 2,000 ft.
pub const DEFAULT_SCALE_FT: f64 = 2500.0;

/// The turbulence of an `rms(..)` / `n0(..)` output, in the aircraft
/// file's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Turbulence {
    pub spectrum: Spectrum,
    /// RMS gust velocity (file speed unit).
    pub sigma: f64,
    /// Scale length `L` (file length unit).
    pub scale: f64,
}

/// Why a turbulence response is not defined.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TurbulenceError {
    #[error(
        "the flight condition is unstable (a pole at {re:.4e} {im:+.4e}i): the response to \
         stationary turbulence grows without bound, so its RMS is undefined"
    )]
    Unstable { re: f64, im: f64 },
    #[error(
        "`{output}` responds directly to the gust (D != 0 for w_gust): its rate has a white-noise \
         part, so its zero-crossing rate is infinite"
    )]
    Feedthrough { output: String },
    #[error("the model has no gust input `w_gust`")]
    NoGustInput,
    #[error(
        "`{output}` does not respond to the gust (its variance is 0): its zero-crossing rate is \
         undefined"
    )]
    NoResponse { output: String },
    #[error("{0}")]
    Lyapunov(#[from] LyapunovError),
}

/// The normalized filter `g(x)`'s variance per unit white noise at `tau =
/// 1`: `(1 / 2 pi) int |g(j x)|^2 dx` (1 for Dryden).
fn unit_variance(spectrum: Spectrum) -> Result<f64, LyapunovError> {
    let (a, b, c) = realization(spectrum, 1.0, 1.0);
    let p = lyapunov(&a, &(&b * b.transpose()))?;
    Ok((&c * p * c.transpose())[(0, 0)])
}

/// A controllable-canonical realization of `gain g(tau s)` in f64.
fn realization(
    spectrum: Spectrum,
    tau: f64,
    gain: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (a, b, c) = realization_t(spectrum, &tau, &gain);
    (a, b, c)
}

/// The same in `T` (tau and the gain carry the speed's derivatives).
fn realization_t<T: Scalar>(
    spectrum: Spectrum,
    tau: &T,
    gain: &T,
) -> (DMatrix<T>, DMatrix<T>, DMatrix<T>) {
    let (num, den) = spectrum.coefficients();
    let n = den.len() - 1;
    // monic denominator in s: den_k tau^k / (den_n tau^n)
    let lead = tau.clone().powi(n as i32) * den[n];
    let mut a = DMatrix::<T>::zeros(n, n);
    for k in 0..n - 1 {
        a[(k, k + 1)] = T::one();
    }
    for k in 0..n {
        a[(n - 1, k)] = -(tau.clone().powi(k as i32) * den[k]) / lead.clone();
    }
    let mut b = DMatrix::<T>::zeros(n, 1);
    b[(n - 1, 0)] = T::one();
    let mut c = DMatrix::<T>::zeros(1, n);
    for (k, nk) in num.iter().enumerate() {
        c[(0, k)] = gain.clone() * tau.clone().powi(k as i32) * *nk / lead.clone();
    }
    (a, b, c)
}

/// A model with its turbulence filter, driven by unit white noise.
#[derive(Debug, Clone)]
pub struct Augmented<T> {
    pub a: DMatrix<T>,
    pub b: DMatrix<T>,
    pub c: DMatrix<T>,
    /// Per output, the gust feedthrough `D[:, w_gust]` (the augmented `D`
    /// is zero: the filters are strictly proper).
    pub d_gust: Vec<T>,
    /// The filter's output row `c_f` (the gust velocity is `c_f x_f`).
    pub cf: Vec<T>,
}

/// The model with the shaping filter of `turb` on its input `w_gust`.
pub fn augment<T: Scalar>(
    m: &StateSpace<T>,
    turb: &Turbulence,
) -> Result<Augmented<T>, TurbulenceError> {
    let g = m
        .input_index("w_gust")
        .ok_or(TurbulenceError::NoGustInput)?;
    let tau = T::cst(turb.scale) / m.speed.clone();
    let c0 = unit_variance(turb.spectrum)?;
    // variance of gain g(tau s) = gain^2 c0 / tau: the gain for sigma^2
    let gain = (tau.clone() / c0).sqrt() * turb.sigma;
    let (af, bf, cf) = realization_t(turb.spectrum, &tau, &gain);
    let (n, nf, ny) = (m.n_states(), af.nrows(), m.c.nrows());
    let mut a = DMatrix::<T>::zeros(n + nf, n + nf);
    let mut b = DMatrix::<T>::zeros(n + nf, 1);
    let mut c = DMatrix::<T>::zeros(ny, n + nf);
    a.view_mut((0, 0), (n, n)).copy_from(&m.a);
    a.view_mut((n, n), (nf, nf)).copy_from(&af);
    for i in 0..n {
        for k in 0..nf {
            a[(i, n + k)] = m.b[(i, g)].clone() * cf[(0, k)].clone();
        }
    }
    for k in 0..nf {
        b[(n + k, 0)] = bf[(k, 0)].clone();
    }
    c.view_mut((0, 0), (ny, n)).copy_from(&m.c);
    for r in 0..ny {
        for k in 0..nf {
            c[(r, n + k)] = m.d[(r, g)].clone() * cf[(0, k)].clone();
        }
    }
    let d_gust: Vec<T> = (0..ny).map(|r| m.d[(r, g)].clone()).collect();
    let cf = (0..nf).map(|k| cf[(0, k)].clone()).collect();
    Ok(Augmented {
        a,
        b,
        c,
        d_gust,
        cf,
    })
}

/// `J = c P c^T` of the stable `(a, b)` (P from `a P + P a^T + b b^T = 0`)
/// with its first derivatives: the value from the f64 parts, the
/// derivative parts by the adjoint `Q` (`a^T Q + Q a + c^T c = 0`).
pub fn quadratic_cost<T: Scalar>(
    a: &DMatrix<T>,
    b: &DMatrix<T>,
    c: &DMatrix<T>,
) -> Result<T, TurbulenceError> {
    let (a0, b0, c0) = (a.map(|x| x.re()), b.map(|x| x.re()), c.map(|x| x.re()));
    let p = lyapunov(&a0, &(&b0 * b0.transpose()))?;
    let j0 = (&c0 * &p * c0.transpose())[(0, 0)];
    if T::NDERIV == 0 || !(a.iter().chain(b.iter()).chain(c.iter())).any(Scalar::has_derivative) {
        return Ok(T::cst(j0));
    }
    let q = lyapunov(&a0.transpose(), &(c0.transpose() * &c0))?;
    // E(T) = tr(Q (A P + P A^T + B B^T)) + C P C^T: value j0 (the first
    // two terms cancel), first derivatives those of J
    let pt = p.map(T::cst);
    let qt = q.map(T::cst);
    let ap = a * &pt;
    let inner = &ap + ap.transpose() + b * b.transpose();
    let mut e = T::zero();
    for i in 0..inner.nrows() {
        for k in 0..inner.ncols() {
            e += qt[(i, k)].clone() * inner[(k, i)].clone();
        }
    }
    e += (c * &pt * c.transpose())[(0, 0)].clone();
    Ok(e.clone() - T::cst(e.re()) + T::cst(j0))
}

/// Cotangents of a value `y` on the matrices of a stable `(a, b)` with
/// output row `c`: `dy = <G_a, da> + <G_b, db> + <G_c, dc>` (Frobenius).
#[derive(Debug, Clone)]
pub struct CostCotangent {
    pub value: f64,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
}

/// The cotangents of the RMS `sqrt(c P c^T)` (`zero_crossings = false`)
/// or of `N0 = (1 / 2 pi) sqrt(c a P a^T c^T / c P c^T)` of the stable
/// `(a, b)` with output row `c` (1 x n), in f64, for the reverse pass:
///
/// - `J = c P c^T`: `dJ = <2 Q P, da> + <2 Q B, db> + <2 c P, dc>` with
///   `a^T Q + Q a + c^T c = 0` (P and Q symmetric);
/// - the rate `J_r` of `c_r = c a`: the same with `Q_r` of `c_r`, plus the
///   terms of `dc_r = dc a + c da`: `<2 c^T c_r P, da>` and
///   `<2 c_r P a^T, dc>`;
/// - `d sqrt(J) = dJ / (2 sqrt J)`, `dN0 = (N0 / 2)(dJ_r / J_r - dJ / J)`.
pub fn cost_cotangent(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    zero_crossings: bool,
) -> Result<CostCotangent, TurbulenceError> {
    let p = lyapunov(a, &(b * b.transpose()))?;
    let q = lyapunov(&a.transpose(), &(c.transpose() * c))?;
    let cp = c * &p;
    let j = (&cp * c.transpose())[(0, 0)];
    let (ga, gb, gc) = (&q * &p * 2.0, &q * b * 2.0, &cp * 2.0);
    if !zero_crossings {
        let s = 0.5 / j.sqrt();
        return Ok(CostCotangent {
            value: j.sqrt(),
            a: ga * s,
            b: gb * s,
            c: gc * s,
        });
    }
    let cr = c * a;
    let qr = lyapunov(&a.transpose(), &(cr.transpose() * &cr))?;
    let crp = &cr * &p;
    let jr = (&crp * cr.transpose())[(0, 0)];
    let gar = &qr * &p * 2.0 + c.transpose() * &crp * 2.0;
    let gbr = &qr * b * 2.0;
    let gcr = &crp * a.transpose() * 2.0;
    let n0 = (jr / j).sqrt() / (2.0 * std::f64::consts::PI);
    let (sr, sv) = (0.5 * n0 / jr, -0.5 * n0 / j);
    Ok(CostCotangent {
        value: n0,
        a: gar * sr + ga * sv,
        b: gbr * sr + gb * sv,
        c: gcr * sr + gc * sv,
    })
}

/// The largest real part of `a`'s eigenvalues, or the error of an
/// unstable one (f64 check before any solve).
pub fn check_stable(a: &DMatrix<f64>) -> Result<(), TurbulenceError> {
    let e = a.complex_eigenvalues();
    if let Some(z) = e.iter().max_by(|x, y| x.re.total_cmp(&y.re)) {
        if z.re >= 0.0 {
            return Err(TurbulenceError::Unstable { re: z.re, im: z.im });
        }
    }
    Ok(())
}

/// The RMS of output `k` of `m` in `turb` and, if asked, its mean
/// zero-crossing rate (Hz).
pub fn rms<T: Scalar>(
    m: &StateSpace<T>,
    k: usize,
    turb: &Turbulence,
    zero_crossings: bool,
) -> Result<T, TurbulenceError> {
    let Augmented {
        a, b, c, d_gust: d, ..
    } = augment(m, turb)?;
    check_stable(&a.map(|x| x.re()))?;
    let ck = c.rows(k, 1).into_owned();
    let var = quadratic_cost(&a, &b, &ck)?;
    if !zero_crossings {
        return Ok(var.sqrt());
    }
    if var.re() <= 0.0 {
        return Err(TurbulenceError::NoResponse {
            output: m.outputs[k].clone(),
        });
    }
    // the rate C (A x + B w): finite only without white noise, C B = 0
    let cb = (&ck * &b)[(0, 0)].re();
    if d[k].re() != 0.0 || cb.abs() > 1e-12 * (ck.norm().re() * b.norm().re()).max(1e-300) {
        return Err(TurbulenceError::Feedthrough {
            output: m.outputs[k].clone(),
        });
    }
    let rate = quadratic_cost(&a, &b, &(&ck * &a))?;
    Ok((rate / var).sqrt() / (2.0 * std::f64::consts::PI))
}

/// The one-sided power spectral density of output `k` of `m` in `turb`
/// at each `w` (rad/s): `Phi_y(w) = |G(j w)|^2 / pi`, `G` the transfer
/// function from unit white noise through the filter to the output, so
/// that `int_0^inf Phi_y dw` is the variance `C P C^T` (output unit^2 per
/// rad/s). A frequency on a pole is an error.
pub fn psd(
    m: &StateSpace<f64>,
    k: usize,
    turb: &Turbulence,
    omegas: &[f64],
) -> Result<Vec<f64>, TurbulenceError> {
    use nalgebra::Complex;
    let Augmented { a, b, c, .. } = augment(m, turb)?;
    // stable: no frequency is a pole
    check_stable(&a)?;
    let n = a.nrows();
    let ac = a.map(|x| Complex::new(x, 0.0));
    let bc = b.map(|x| Complex::new(x, 0.0));
    omegas
        .iter()
        .map(|&w| {
            let s = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, w) - &ac;
            let x = s
                .lu()
                .solve(&bc)
                .ok_or(TurbulenceError::Lyapunov(LyapunovError::Singular))?;
            let g: Complex<f64> = (0..n).map(|i| x[(i, 0)] * c[(k, i)]).sum();
            Ok(g.norm_sqr() / std::f64::consts::PI)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The filters' own variance is sigma^2 at any tau (Lyapunov of the
    /// filter alone); Dryden's unnormalized variance is exactly 1.
    #[test]
    fn filters_have_the_variance_sigma_squared() {
        assert!((unit_variance(Spectrum::Dryden).unwrap() - 1.0).abs() < 1e-12);
        let c0 = unit_variance(Spectrum::VonKarman).unwrap();
        assert!((c0 - 0.9623).abs() < 1e-3, "{c0}");
        for s in [Spectrum::Dryden, Spectrum::VonKarman] {
            for tau in [0.1, 2.0, 30.0] {
                let gain = (tau / unit_variance(s).unwrap()).sqrt() * 3.0;
                let (a, b, c) = realization(s, tau, gain);
                let p = lyapunov(&a, &(&b * b.transpose())).unwrap();
                let v = (&c * p * c.transpose())[(0, 0)];
                assert!((v - 9.0).abs() < 1e-10, "{s:?} {tau}: {v}");
            }
        }
    }
}
