//! Discrete vertical gusts: the 1-cos gust of 14 CFR 25.341(a),
//! `U(s) = (U_ds / 2) (1 - cos(pi s / H))` over `s = V t` in `[0, 2H]`, on
//! the model's gust input `w_gust`, and the peak of an output's response.
//!
//! The response is exact: the gust is itself the output of a linear
//! generator (`z'' = -W^2 z + W^2 U_ds / 2`, `W = pi V / H`, from rest),
//! so the model and the generator form one autonomous system `X' = M X`
//! whose solution is `e^{M t} X0` during the gust and `e^{M (t - T)} P
//! X(T)` after it (`T = 2H / V`; `P` switches the generator off at the end
//! of the gust, where it is at rest). The peak is found on 400 samples per
//! gust length (f64, the exact sampled exponential) and refined by Newton's
//! method on `dy/dt = 0`; its value in any [`Scalar`] is `y(t*)` at the
//! fixed `t*` ([`crate::linalg::expm_t`]): by the envelope theorem that is
//! the exact first derivative of the peak (`dy/dt = 0` there), and at the
//! horizon's end (no interior maximum) the time is fixed anyway.

use crate::linalg::{expm, expm_t, LinalgError};
use crate::model::StateSpace;
use crate::Scalar;
use nalgebra::{DMatrix, DVector};

/// One 1-cos gust, in the aircraft file's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OneMinusCosine {
    /// Gradient distance `H` (half the gust length).
    pub h: f64,
    /// Design gust velocity `U_ds` (true airspeed, upward positive).
    pub u: f64,
}

/// Why a gust response could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GustError {
    #[error("the model has no gust input `w_gust`")]
    NoGustInput,
    #[error("{0}")]
    Linalg(#[from] LinalgError),
}

/// Samples per gust length (`2H`).
const SAMPLES_PER_GUST: usize = 400;

/// The response horizon: four gust lengths, at least 2 s.
pub fn horizon(gust_time: f64) -> f64 {
    (4.0 * gust_time).max(2.0)
}

/// `M` of the model with the gust generator, `X = [x, z, z', c]`, and the
/// output row `[C_k, D_k,g, 0, 0]`.
fn system<T: Scalar>(
    m: &StateSpace<T>,
    k: usize,
    g: usize,
    omega: &T,
    u: &T,
) -> (DMatrix<T>, DVector<T>) {
    let n = m.n_states();
    let mut mm = DMatrix::<T>::zeros(n + 3, n + 3);
    mm.view_mut((0, 0), (n, n)).copy_from(&m.a);
    for i in 0..n {
        mm[(i, n)] = m.b[(i, g)].clone();
    }
    let w2 = omega.clone() * omega.clone();
    mm[(n, n + 1)] = T::one();
    mm[(n + 1, n)] = -w2.clone();
    mm[(n + 1, n + 2)] = w2 * u.clone() * 0.5;
    let mut c = DVector::<T>::zeros(n + 3);
    for i in 0..n {
        c[i] = m.c[(k, i)].clone();
    }
    c[n] = m.d[(k, g)].clone();
    (mm, c)
}

/// The state at `t` from rest (generator constant `c = 1`), gust of
/// duration `tg`.
fn state_at<T: Scalar>(mm: &DMatrix<T>, t: f64, tg: f64) -> Result<DVector<T>, LinalgError> {
    let n3 = mm.nrows();
    let mut x0 = DVector::<T>::zeros(n3);
    x0[n3 - 1] = T::one();
    if t <= tg {
        return Ok(expm_t(&(mm * T::cst(t)))? * x0);
    }
    let mut xt = expm_t(&(mm * T::cst(tg)))? * x0;
    // the gust is over: the generator at rest and off
    for i in n3 - 3..n3 {
        xt[i] = T::zero();
    }
    Ok(expm_t(&(mm * T::cst(t - tg)))? * xt)
}

/// The response of output `k` of `m` to `gust`, sampled: `(t, y)` over
/// [`horizon`] (f64).
pub fn response(
    m: &StateSpace<f64>,
    k: usize,
    gust: &OneMinusCosine,
) -> Result<(Vec<f64>, Vec<f64>), GustError> {
    let g = m.input_index("w_gust").ok_or(GustError::NoGustInput)?;
    let tg = 2.0 * gust.h / m.speed;
    let omega = std::f64::consts::PI * m.speed / gust.h;
    let (mm, c) = system(m, k, g, &omega, &gust.u);
    let dt = tg / SAMPLES_PER_GUST as f64;
    let steps = (horizon(tg) / dt).ceil() as usize;
    let e = expm(&(&mm * dt))?;
    let n3 = mm.nrows();
    let mut x = DVector::<f64>::zeros(n3);
    x[n3 - 1] = 1.0;
    let (mut ts, mut ys) = (Vec::with_capacity(steps + 1), Vec::with_capacity(steps + 1));
    for s in 0..=steps {
        ts.push(s as f64 * dt);
        ys.push(c.dot(&x));
        if s == SAMPLES_PER_GUST {
            for i in n3 - 3..n3 {
                x[i] = 0.0;
            }
        }
        x = &e * x;
    }
    Ok((ts, ys))
}

/// The time of the largest `|y|` (sampled, then Newton on `dy/dt = 0`
/// when the maximum is interior) and the sign of `y` there.
fn peak_time(
    m: &StateSpace<f64>,
    k: usize,
    gust: &OneMinusCosine,
) -> Result<(f64, f64), GustError> {
    let (ts, ys) = response(m, k, gust)?;
    let (i, _) = ys
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .unwrap_or((0, &0.0));
    let sign = if ys[i] < 0.0 { -1.0 } else { 1.0 };
    if i == 0 || i + 1 == ys.len() {
        return Ok((ts[i], sign));
    }
    let g = m.input_index("w_gust").ok_or(GustError::NoGustInput)?;
    let tg = 2.0 * gust.h / m.speed;
    let omega = std::f64::consts::PI * m.speed / gust.h;
    let (mm, c) = system(m, k, g, &omega, &gust.u);
    let (lo, hi) = (ts[i - 1], ts[i + 1]);
    let mut t = ts[i];
    // the right derivatives (the generator switches off at tg)
    let on = |t: f64| if t <= tg { mm.clone() } else { off(&mm) };
    for _ in 0..8 {
        let x = state_at(&mm, t, tg)?;
        let mt = on(t);
        let d1 = c.dot(&(&mt * &x));
        let d2 = c.dot(&(&mt * (&mt * &x)));
        if d2 == 0.0 {
            break;
        }
        let next = (t - d1 / d2).clamp(lo, hi);
        if (next - t).abs() <= 1e-13 * t.abs().max(1.0) {
            t = next;
            break;
        }
        t = next;
    }
    Ok((t, sign))
}

/// The signed value of output `k` at its largest `|y|` and the time of
/// it (f64): the peak of [`peak`] with its sign and time, for reports.
pub fn peak_response(
    m: &StateSpace<f64>,
    k: usize,
    gust: &OneMinusCosine,
) -> Result<(f64, f64), GustError> {
    let (t, _) = peak_time(m, k, gust)?;
    let g = m.input_index("w_gust").ok_or(GustError::NoGustInput)?;
    let tg = 2.0 * gust.h / m.speed;
    let omega = std::f64::consts::PI * m.speed / gust.h;
    let (mm, c) = system(m, k, g, &omega, &gust.u);
    Ok((t, c.dot(&state_at(&mm, t, tg)?)))
}

/// `M` with the generator off (after the gust).
fn off(mm: &DMatrix<f64>) -> DMatrix<f64> {
    let mut o = mm.clone();
    let n3 = o.nrows();
    for i in 0..n3 {
        for j in n3 - 3..n3 {
            o[(i, j)] = 0.0;
        }
    }
    o
}

/// The peak `max_t |y_k(t)|` of output `k`'s response to the gust of
/// gradient distance `h` and design velocity `u` (in `T`: a velocity from
/// the rule carries the density's derivative), with exact first
/// derivatives through `m` in `T`.
pub fn peak<T: Scalar>(m: &StateSpace<T>, k: usize, h: f64, u: &T) -> Result<T, GustError> {
    let m0 = m.re();
    let gust = OneMinusCosine { h, u: u.re() };
    let (t, sign) = peak_time(&m0, k, &gust)?;
    let g = m.input_index("w_gust").ok_or(GustError::NoGustInput)?;
    let tg = 2.0 * gust.h / m0.speed;
    let omega = T::cst(std::f64::consts::PI) * m.speed.clone() / gust.h;
    let (mm, c) = system(m, k, g, &omega, u);
    // the gust's duration carries V's derivative too; the peak time is
    // fixed (envelope theorem), the switch time tg is the f64 one: the
    // generator is at rest at its end, so its derivative does not enter
    let x = state_at(&mm, t, tg)?;
    Ok(c.dot(&x) * sign)
}

/// Design gust velocity `U_ds = U_ref F_g (H / 350 ft)^(1/6)` (14 CFR
/// 25.341(a)(5)): `U_ref` 56 ft/s EAS at sea level, linearly to 44 ft/s at
/// 15,000 ft and to 20.86 ft/s at 60,000 ft; as true airspeed with the
/// density ratio `sigma`. Lengths in ft, speeds in ft/s.
pub fn design_velocity_ft<T: Scalar>(h_ft: f64, altitude_ft: T, sigma: T, f_g: f64) -> T {
    let a = if altitude_ft.re() < 0.0 {
        T::zero()
    } else if altitude_ft.re() > 60_000.0 {
        T::cst(60_000.0)
    } else {
        altitude_ft
    };
    let u_ref = if a.re() <= 15_000.0 {
        a * ((44.0 - 56.0) / 15_000.0) + 56.0
    } else {
        (a - 15_000.0) * ((20.86 - 44.0) / 45_000.0) + 44.0
    };
    sigma.sqrt().recip() * u_ref * (f_g * (h_ft / 350.0).powf(1.0 / 6.0))
}

/// The rule's tuning range of gradient distances, 30 to 350 ft by 16 ft
/// (21 values), in the file's length unit (`length_to_m` metres each).
pub fn tuning_distances(length_to_m: f64) -> Vec<f64> {
    let ft = crate::vehicle::units::FT / length_to_m;
    (0..=20).map(|i| (30.0 + 16.0 * i as f64) * ft).collect()
}

/// The rule's design velocity ([`design_velocity_ft`]) for gradient
/// distance `h` (file length) at `v`'s ISA altitude, in the file's speed
/// unit and in `T` (the altitude's and density's derivatives); `None` when
/// the file gives a density instead of an altitude.
pub fn rule_velocity<T: Scalar>(v: &crate::vehicle::Vehicle<T>, h: f64, f_g: f64) -> Option<T> {
    // file lengths per ft, file speeds per ft/s, sea-level density
    let ft = crate::vehicle::units::FT / v.units.length_to_m();
    let rho0 = crate::vehicle::atmosphere::RHO0 * v.units.density_from_si();
    let altitude = match &v.flight.air {
        crate::vehicle::Air::Altitude(a) => a.clone() / ft,
        crate::vehicle::Air::Density(_) => return None,
    };
    Some(design_velocity_ft(h / ft, altitude, v.density() / rho0, f_g) * ft)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule's reference velocities at its anchor altitudes, and the
    /// `(H/350)^(1/6)` tuning.
    #[test]
    fn design_velocity_follows_the_rule() {
        assert!((design_velocity_ft(350.0, 0.0, 1.0, 1.0) - 56.0).abs() < 1e-12);
        assert!((design_velocity_ft(350.0, 15_000.0, 1.0, 1.0) - 44.0).abs() < 1e-12);
        assert!((design_velocity_ft(350.0, 60_000.0, 1.0, 1.0) - 20.86).abs() < 1e-12);
        let r = design_velocity_ft(30.0, 0.0, 1.0, 1.0) / 56.0;
        assert!((r - (30.0f64 / 350.0).powf(1.0 / 6.0)).abs() < 1e-15);
        // true airspeed at half the density: sqrt(2) larger
        assert!((design_velocity_ft(350.0, 0.0, 0.5, 1.0) / 56.0 - 2f64.sqrt()).abs() < 1e-12);
    }
}
