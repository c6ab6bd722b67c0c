//! The one scalar trait that all numeric code in flexdyn is generic over.
//!
//! `f64` is a [`Scalar`], and so is every forward-mode dual number type of
//! `num-dual` that flexdyn uses for exact derivatives: `Dual64`,
//! `DualSVec64<N>`, `DualDVec64`, `HyperDual64`, `Dual2_64`. The real (f64)
//! part of a scalar is read with `x.re()` (from `num_dual::DualStruct`); everything else is plain
//! arithmetic, so an assembly routine written once yields values and
//! derivatives alike.

use num_dual::DualNum;

/// A real scalar that carries optional derivative parts.
///
/// Blanket-implemented for every type that is both a `num_dual::DualNum<f64>`
/// and a `nalgebra::RealField`, which covers `f64` and all `num-dual` types.
///
/// The f64 (value) part is `x.re()` (from `num_dual::DualStruct`). Where a
/// method name exists in both `DualNum` and `nalgebra::ComplexField`
/// (`powf`, `sqrt`, ...), method syntax picks the `ComplexField` one; call
/// `DualNum::powf(&x, n)` for an f64 exponent.
pub trait Scalar: DualNum<f64> + nalgebra::RealField {
    /// A constant (no derivative part).
    fn cst(x: f64) -> Self {
        Self::from(x)
    }
}

impl<T: DualNum<f64> + nalgebra::RealField> Scalar for T {}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual64, DualNum};

    fn square_plus<T: Scalar>(x: T) -> T {
        x.clone() * x + T::cst(1.0)
    }

    #[test]
    fn f64_and_duals_are_scalars() {
        assert_eq!(square_plus(3.0_f64), 10.0);
        let d = square_plus(Dual64::from(3.0).derivative());
        assert_eq!(d.re, 10.0);
        assert_eq!(d.eps, 6.0);
        assert_eq!(num_dual::DualStruct::re(&d), 10.0);
        let _ = d.powi(2);
    }
}
