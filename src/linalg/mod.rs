//! Dense linear algebra used by the models and analyses.
//!
//! - [`eigen`](mod@eigen): f64 eigen-decomposition with right and left
//!   eigenvectors: a small-matrix kernel (`hqr`: Hessenberg +
//!   Francis double-shift QR; `eigvec`: eigenvectors from the
//!   Schur form) and faer's blocked `evd_real` for large matrices.
//! - [`first_order`]: the first-order root perturbation `w dA v / (w v)`.
//! - [`lift`]: lift f64 eigenpairs to any [`Scalar`](crate::Scalar) (dual
//!   numbers), giving exact derivatives of eigenvalues and eigenvectors.
//! - [`expm`](mod@expm): matrix exponential (Higham 2005 scaling and squaring) and
//!   exact zero-order-hold discretization (Van Loan 1978).
//! - [`zeros`]: transmission zeros of square systems from the system pencil
//!   (Emami-Naeini & Van Dooren 1982).
//! - [`zpk`]: zero-pole-gain constant, polynomial coefficients from roots
//!   (checked against the f64 range).
pub mod eigen;
mod eigen_faer;
mod eigvec;
pub mod expm;
pub mod first_order;
mod hqr;
pub mod lift;
pub mod lyapunov;
pub mod singular;
pub mod zeros;
pub mod zpk;

pub use eigen::{eigen, Eigen, EigenWorkspace, LinalgError, FAER_CROSSOVER};
pub use expm::{expm, expm_t, zoh};
pub use first_order::{
    eig_derivative, projector_form_cotangent, FirstOrder, LiftFirstOrder, ProjectorForm,
};
pub use lift::{
    lift_all, lift_all_with, lift_each, lift_each_with, lift_pair, lift_pair_with,
    pair_conditioning, LiftOptions, LiftedPair, PairConditioning,
};
pub use lyapunov::{lyapunov, LyapunovError};
pub use singular::relative_min_singular_value;
pub use zeros::{transmission_zeros, transmission_zeros_with_tol};
pub use zpk::{
    poly_coefficients, poly_from_roots, poly_log10_magnitudes, siso_gain, CoefficientRange,
};
