//! flexdyn: flight dynamics and aeroelastic stability of flexible aircraft,
//! after the mean-axis method of Gupta, Love, Kapania and Schmidt (AIAA
//! 2018-3425), with every output differentiable in every input.
//!
//! Layers (each depends only on those above it):
//! [`scalar`] → [`vehicle`] → [`model`] → [`linalg`] → [`analysis`] →
//! [`evaluate`] (the one evaluation path) → [`study`]; [`serve`] (the
//! JSON-lines server) and [`cli`] are front ends.
//!
//! ```
//! use flexdyn::model::{assemble, ModelKind};
//! let v = flexdyn::load("studies/maewing1.toml")?;
//! let elastic = assemble(&v, ModelKind::Elastic)?;
//! let modal = flexdyn::analysis::modes(&elastic)?;
//! let sp = modal.pole("short_period").expect("identified");
//! assert!((sp.wn - 13.94).abs() < 0.3); // paper Table 5: [13.94, 0.68]
//! # Ok::<(), flexdyn::Error>(())
//! ```
pub mod aero;
pub mod analysis;
#[cfg(feature = "cli")]
pub mod cli;
pub mod error;
pub mod evaluate;
pub mod finite;
pub mod fmt;
pub mod linalg;
pub mod loader;
pub mod model;
pub mod optimize;
#[cfg(feature = "python")]
pub mod python;
pub mod report;
pub mod scalar;
pub mod serve;
pub mod study;
#[doc(hidden)]
pub mod testing;
#[cfg(test)]
mod testutil;
pub mod trim;
pub mod vehicle;

pub use error::Error;
pub use loader::{load, parse};
pub use scalar::Scalar;
pub use vehicle::Vehicle;
