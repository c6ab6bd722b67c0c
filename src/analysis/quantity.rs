//! Pole (and zero) quantities: one definition for every analysis.
//!
//! For a root `z = re + i im` (rad/s): `wn = |z|`, `zeta = -re / |z|`,
//! `frequency_hz = im / 2 pi`. At `z = 0` the damping ratio is undefined;
//! flexdyn reports `zeta = 0` there, which keeps `sign(zeta) = -sign(re)`
//! and `zeta = 0` exactly on the imaginary axis (and has no derivative:
//! the evaluation path reports that as a typed error). Real roots have
//! `zeta = +1` (stable) or `-1` (unstable).

use crate::Scalar;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A quantity of a pole or zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoleQuantity {
    Re,
    Im,
    Wn,
    Zeta,
    FrequencyHz,
}

impl PoleQuantity {
    pub const ALL: [PoleQuantity; 5] = [
        PoleQuantity::Re,
        PoleQuantity::Im,
        PoleQuantity::Wn,
        PoleQuantity::Zeta,
        PoleQuantity::FrequencyHz,
    ];

    /// The name used in output strings (`short_period.zeta`).
    pub fn name(self) -> &'static str {
        match self {
            PoleQuantity::Re => "re",
            PoleQuantity::Im => "im",
            PoleQuantity::Wn => "wn",
            PoleQuantity::Zeta => "zeta",
            PoleQuantity::FrequencyHz => "frequency_hz",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|q| q.name() == s)
    }

    /// The quantity of `z`, generic in the scalar (exact derivatives when
    /// `z` carries them; see the module docs for `z = 0`).
    pub fn of<T: Scalar>(self, z: &Complex<T>) -> T {
        match self {
            PoleQuantity::Re => z.re.clone(),
            PoleQuantity::Im => z.im.clone(),
            PoleQuantity::Wn => modulus(z),
            PoleQuantity::Zeta => {
                let wn = modulus(z);
                if wn.re() > 0.0 {
                    -z.re.clone() / wn
                } else {
                    T::zero()
                }
            }
            PoleQuantity::FrequencyHz => z.im.clone() / (2.0 * PI),
        }
    }
}

/// `|z|` in `T` (num-dual types have no `Float::hypot`).
pub fn modulus<T: Scalar>(z: &Complex<T>) -> T {
    (z.re.clone() * z.re.clone() + z.im.clone() * z.im.clone()).sqrt()
}

/// `(wn, zeta)` of an f64 root, with the conventions of the module docs.
pub fn wn_zeta(z: Complex<f64>) -> (f64, f64) {
    let wn = z.norm();
    (wn, PoleQuantity::Zeta.of(&z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual64, DualNum};

    #[test]
    fn quantities_and_their_derivatives() {
        let z = Complex::new(-3.0, 4.0);
        assert_eq!(PoleQuantity::Wn.of(&z), 5.0);
        assert_eq!(PoleQuantity::Zeta.of(&z), 0.6);
        assert!((PoleQuantity::FrequencyHz.of(&z) - 4.0 / (2.0 * PI)).abs() < 1e-15);
        assert_eq!(wn_zeta(Complex::new(0.0, 0.0)), (0.0, 0.0));
        assert_eq!(wn_zeta(Complex::new(2.0, 0.0)), (2.0, -1.0));
        // d zeta / d re at (-3, 4): -1/5 + re^2/5^3 = -0.2 + 9/125
        let zd = Complex::new(Dual64::from(-3.0).derivative(), Dual64::from(4.0));
        let d = PoleQuantity::Zeta.of(&zd);
        assert!((d.eps - (-0.2 + 9.0 / 125.0)).abs() < 1e-15);
        let _ = d.sqrt();
        for q in PoleQuantity::ALL {
            assert_eq!(PoleQuantity::parse(q.name()), Some(q));
        }
    }
}
