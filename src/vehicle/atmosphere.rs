//! International Standard Atmosphere (ISO 2533 / ICAO Doc 7488), troposphere
//! (0-11 km, lapse rate -6.5 K/km) and lower stratosphere (11-20 km,
//! isothermal at 216.65 K). Generic over [`Scalar`] so that density is
//! differentiable with respect to altitude.

use crate::Scalar;
use num_dual::DualNum;

/// Sea-level temperature, K.
pub const T0: f64 = 288.15;
/// Sea-level pressure, Pa.
pub const P0: f64 = 101_325.0;
/// Sea-level density, kg/m^3.
pub const RHO0: f64 = 1.225;
/// Standard gravity, m/s^2.
pub const G0: f64 = 9.80665;
/// Specific gas constant of dry air, J/(kg K).
pub const R_AIR: f64 = 287.052_87;
/// Troposphere lapse rate, K/m.
pub const LAPSE: f64 = -0.0065;
/// Tropopause geopotential altitude, m.
pub const H_TROPOPAUSE: f64 = 11_000.0;
/// Upper limit of this model (top of the lower stratosphere), m.
pub const H_MAX: f64 = 20_000.0;
/// Lowest altitude accepted, m (ISA tables start at -5 km; we accept -2 km).
pub const H_MIN: f64 = -2_000.0;

/// Temperature (K), pressure (Pa) and density (kg/m^3) at geopotential
/// altitude `h` in metres. Valid for `H_MIN <= h <= H_MAX`; callers validate.
pub fn isa_si<T: Scalar>(h: T) -> (T, T, T) {
    let g_over_rl = G0 / (R_AIR * LAPSE);
    if h.re() <= H_TROPOPAUSE {
        let t = T::cst(T0) + h * LAPSE;
        let p = DualNum::powf(&(t.clone() / T0), -g_over_rl) * P0;
        let rho = p.clone() / (t.clone() * R_AIR);
        (t, p, rho)
    } else {
        let t11 = T0 + LAPSE * H_TROPOPAUSE;
        let p11 = P0 * (t11 / T0).powf(-g_over_rl);
        let t = T::cst(t11);
        let p = ((h - H_TROPOPAUSE) * (-G0 / (R_AIR * t11))).exp() * p11;
        let rho = p.clone() / (t.clone() * R_AIR);
        (t, p, rho)
    }
}

/// Density at altitude `h` given in the file's length unit.
/// `length_to_m` converts that unit to metres; `density_from_si` converts
/// kg/m^3 to the file's density unit.
pub fn density<T: Scalar>(h: T, length_to_m: f64, density_from_si: f64) -> T {
    let (_, _, rho) = isa_si(h * length_to_m);
    rho * density_from_si
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::units::{FT, SLUG_PER_FT3};

    // ISA table values (ICAO Doc 7488 / US Standard Atmosphere 1976):
    // (h m, T K, p Pa, rho kg/m^3)
    const TABLE: [(f64, f64, f64, f64); 6] = [
        (0.0, 288.15, 101_325.0, 1.2250),
        (1_000.0, 281.65, 89_874.6, 1.111_64),
        (5_000.0, 255.65, 54_019.9, 0.736_116),
        (11_000.0, 216.65, 22_632.1, 0.363_918),
        (15_000.0, 216.65, 12_044.6, 0.193_674),
        (20_000.0, 216.65, 5_474.89, 0.088_035_1),
    ];

    #[test]
    fn matches_tabulated_isa() {
        for (h, t, p, rho) in TABLE {
            let (tc, pc, rc) = isa_si(h);
            assert!((tc - t).abs() < 1e-9, "T at {h}");
            // tables print 6 significant figures
            assert!((pc / p - 1.0).abs() < 2e-5, "p at {h}: {pc} vs {p}");
            assert!((rc / rho - 1.0).abs() < 2e-5, "rho at {h}: {rc} vs {rho}");
        }
    }

    #[test]
    fn thousand_feet_in_slug_per_cubic_foot() {
        // docs/CONVENTIONS.md: rho = 0.0023081 slug/ft^3 at 1000 ft
        let rho = density(1000.0, FT, SLUG_PER_FT3);
        assert!((rho - 0.002_308_1).abs() < 5e-8, "{rho}");
    }

    #[test]
    fn density_is_continuous_at_tropopause_and_differentiable() {
        let below = isa_si(H_TROPOPAUSE - 1e-6).2;
        let above = isa_si(H_TROPOPAUSE + 1e-6).2;
        assert!((below - above).abs() < 1e-9);
        let d = isa_si(num_dual::Dual64::from(3000.0).derivative()).2;
        let h = 0.1;
        let fd = (isa_si(3000.0 + h).2 - isa_si(3000.0 - h).2) / (2.0 * h);
        assert!(
            (d.eps - fd).abs() < 1e-9 * fd.abs().max(1e-6),
            "{} vs {fd}",
            d.eps
        );
    }
}
