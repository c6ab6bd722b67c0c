//! Dense linear algebra used by the models and analyses.
//!
//! - [`eigen`]: f64 eigen-decomposition with right and left eigenvectors.
//! - [`expm`]: matrix exponential (Higham 2005 scaling and squaring) and
//!   exact zero-order-hold discretization (Van Loan 1978).
//! - [`zeros`]: transmission zeros of square systems from the system pencil
//!   (Emami-Naeini & Van Dooren 1982), zero-pole-gain constant, polynomial
//!   from roots.
pub mod eigen;
pub mod expm;
pub mod zeros;

pub use eigen::{eigen, Eigen, LinalgError};
pub use expm::{expm, zoh};
pub use zeros::{poly_from_roots, siso_gain, transmission_zeros, transmission_zeros_with_tol};
