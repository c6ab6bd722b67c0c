//! flexdyn: flight dynamics and aeroelastic stability of flexible aircraft,
//! after the mean-axis method of Gupta, Love, Kapania and Schmidt (AIAA
//! 2018-3425), with every output differentiable in every input.
//!
//! The way in is the façade at the root ([`api`]): [`Aircraft`] (load,
//! list and set parameters, evaluate outputs with exact derivatives, sweep
//! for flutter), [`Query`], and [`Study`] (run a study file or its
//! optimization). The command line, the JSON-lines server and the Python
//! extension are adapters over it.
//!
//! ```
//! use flexdyn::{Aircraft, Query};
//! let ac = Aircraft::load("studies/maewing1.toml")?;
//! let out = ac.evaluate(&Query::new(["short_period.wn", "short_period.zeta"]).wrt(["rigid.CM_q"]))?;
//! let (wn, zeta) = (out.value(0)?, out.value(1)?);
//! assert!((wn.value - 13.94).abs() < 0.3 && (zeta.value - 0.68).abs() < 0.05); // paper Table 5
//! // d zeta / d CM_q, exact: more pitch damping, a better damped short period
//! assert!(zeta.gradient[0] < 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Layers, from the base (each depends only on those before it; see
//! `docs/ARCHITECTURE.md`): [`scalar`], [`linalg`] → [`vehicle`] → [`aero`] →
//! [`loader`] → [`model`] → [`analysis`] → [`evaluate`] (the one evaluation
//! path) → [`optimize`] → [`trim`] → [`study`], [`report`] → [`api`] (the
//! façade) → [`serve`], `python`, `cli` (front ends).
pub mod aero;
pub mod analysis;
pub mod api;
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
#[cfg(any(test, feature = "testing"))]
pub mod testing;
#[cfg(test)]
mod testutil;
pub mod trim;
pub mod vehicle;

pub use api::{Aircraft, CallError, Evaluated, Query, Study, StudyOutcome};
pub use error::Error;
pub use loader::{load, parse};
pub use scalar::Scalar;
pub use vehicle::Vehicle;

/// The examples of `docs/library.md` compile and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
pub struct LibraryGuide;
