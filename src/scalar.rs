//! The one scalar trait that all numeric code in flexdyn is generic over.
//!
//! `f64` is a [`Scalar`], and so is every forward-mode dual number type of
//! `num-dual` (with f64 as the underlying float) that flexdyn uses for exact
//! derivatives: `Dual64`, `DualSVec64<N>`, `DualDVec64`, `HyperDual64`,
//! `Dual2_64`, ... The real (f64) part of a scalar is read with `x.re()`
//! (from `num_dual::DualStruct`); everything else is plain arithmetic, so an
//! assembly routine written once yields values and derivatives alike.

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, Dim, U1};
use num_dual::{
    Derivative, Dual, Dual2, Dual2Vec, Dual3, DualNum, DualVec, HyperDual, HyperDualVec,
    HyperHyperDual,
};

/// A real scalar that carries optional derivative parts.
///
/// Implemented for `f64` and for every `num-dual` number type over `f64`
/// (nested ones included), each of which is both a `num_dual::DualNum<f64>`
/// and a `nalgebra::RealField`.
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
    /// Whether any derivative part may be non-zero: `false` only when every
    /// derivative part is exactly zero or absent (f64 always). Lets generic
    /// code skip dual work on inputs that carry no derivative (the aero layer
    /// keeps its influence matrix in f64 unless the planform is seeded).
    /// Conservative: a vector dual whose derivative vector is present but
    /// zero answers `true`.
    fn has_derivative(&self) -> bool;
}

impl Scalar for f64 {
    fn has_derivative(&self) -> bool {
        false
    }
}

/// A derivative part of a nested scalar is non-zero.
fn nz<T: Scalar>(x: &T) -> bool {
    x.re() != 0.0 || x.has_derivative()
}

impl<T: Scalar> Scalar for Dual<T, f64>
where
    Dual<T, f64>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative() || nz(&self.eps)
    }
}

impl<T: Scalar> Scalar for Dual2<T, f64>
where
    Dual2<T, f64>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative() || nz(&self.v1) || nz(&self.v2)
    }
}

impl<T: Scalar> Scalar for Dual3<T, f64>
where
    Dual3<T, f64>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative() || nz(&self.v1) || nz(&self.v2) || nz(&self.v3)
    }
}

impl<T: Scalar> Scalar for HyperDual<T, f64>
where
    HyperDual<T, f64>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative() || nz(&self.eps1) || nz(&self.eps2) || nz(&self.eps1eps2)
    }
}

impl<T: Scalar> Scalar for HyperHyperDual<T, f64>
where
    HyperHyperDual<T, f64>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative()
            || [
                &self.eps1,
                &self.eps2,
                &self.eps3,
                &self.eps1eps2,
                &self.eps1eps3,
                &self.eps2eps3,
                &self.eps1eps2eps3,
            ]
            .into_iter()
            .any(nz)
    }
}

impl<T: Scalar, D: Dim> Scalar for DualVec<T, f64, D>
where
    DefaultAllocator: Allocator<D>,
    DualVec<T, f64, D>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative() || self.eps != Derivative::none()
    }
}

impl<T: Scalar, D: Dim> Scalar for Dual2Vec<T, f64, D>
where
    DefaultAllocator: Allocator<U1, D> + Allocator<D, D>,
    Dual2Vec<T, f64, D>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative() || self.v1 != Derivative::none() || self.v2 != Derivative::none()
    }
}

impl<T: Scalar, M: Dim, N: Dim> Scalar for HyperDualVec<T, f64, M, N>
where
    DefaultAllocator: Allocator<M> + Allocator<U1, N> + Allocator<M, N>,
    HyperDualVec<T, f64, M, N>: DualNum<f64> + nalgebra::RealField,
{
    fn has_derivative(&self) -> bool {
        self.re.has_derivative()
            || self.eps1 != Derivative::none()
            || self.eps2 != Derivative::none()
            || self.eps1eps2 != Derivative::none()
    }
}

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

    #[test]
    fn derivative_parts_are_detected() {
        use num_dual::{DualDVec64, DualSVec64, HyperDual64};
        assert!(!1.0_f64.has_derivative());
        assert!(!Dual64::from(2.0).has_derivative());
        assert!(Dual64::from(2.0).derivative().has_derivative());
        assert!(!DualSVec64::<4>::from_re(2.0).has_derivative());
        assert!(DualSVec64::<4>::from_re(2.0).derivative(1).has_derivative());
        assert!(!(DualSVec64::<4>::from_re(2.0) * 3.0).has_derivative());
        assert!(!DualDVec64::from_re(1.0).has_derivative());
        assert!(DualDVec64::from_re(1.0).derivative(3, 0).has_derivative());
        assert!(!HyperDual64::from_re(1.0).has_derivative());
        assert!(HyperDual64::from_re(1.0).derivative2().has_derivative());
    }
}
