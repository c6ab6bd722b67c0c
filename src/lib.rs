//! flexdyn: flight dynamics and aeroelastic stability of flexible aircraft.
pub mod scalar;
pub use scalar::Scalar;
pub mod linalg;
pub mod report;
