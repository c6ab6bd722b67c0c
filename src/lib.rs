//! flexdyn: flight dynamics and aeroelastic stability of flexible aircraft,
//! after the mean-axis method of Gupta, Love, Kapania and Schmidt (AIAA
//! 2018-3425), with every output differentiable in every input.
//!
//! Layers (each depends only on those above it):
//! [`scalar`] → [`vehicle`] → [`model`] → [`linalg`] → [`analysis`].
pub mod linalg;
pub mod model;
pub mod scalar;
pub mod vehicle;

pub use scalar::Scalar;
pub use vehicle::Vehicle;
