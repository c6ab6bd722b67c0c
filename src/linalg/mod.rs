//! Dense linear algebra used by the models and analyses.
//!
//! - [`eigen`]: f64 eigen-decomposition with right and left eigenvectors.
pub mod eigen;

pub use eigen::{eigen, Eigen, LinalgError};
