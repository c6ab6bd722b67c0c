//! Dense linear algebra used by the models and analyses.
//!
//! - [`eigen`](mod@eigen): f64 eigen-decomposition with right and left eigenvectors.
//! - [`lift`]: lift f64 eigenpairs to any [`Scalar`](crate::Scalar) (dual
//!   numbers), giving exact derivatives of eigenvalues and eigenvectors.
pub mod eigen;
pub mod lift;

pub use eigen::{eigen, Eigen, LinalgError};
pub use lift::{
    lift_all, lift_all_with, lift_each, lift_each_with, lift_pair, lift_pair_with,
    pair_conditioning, LiftOptions, LiftedPair, PairConditioning,
};
