//! Kernel tests: models, eigen-decomposition, gradients, flutter, responses, residues, trim, optimizer.
//!
//! One test binary for the group (each file in `tests/` would otherwise link
//! the whole crate on its own): one module per former test file, test names
//! and their doc comments unchanged.

#[path = "../common/mod.rs"]
mod common;

mod accelerometer;
mod adjoint_gradients;
mod aero_closed_forms;
mod aero_consistency;
mod aero_convergence;
mod aero_gradients;
mod aero_lateral;
mod blend;
mod eigen_kernel;
mod evaluate;
mod feedback;
mod flap_placement;
mod flutter_continuation;
mod flutter_gradients;
mod flutter_predictor;
mod flutter_tracking;
mod gradients;
mod gradients_random;
mod gust_input;
mod gust_peak;
mod loads;
mod optimize_design;
mod optimize_hs;
mod optimize_lsq;
mod optimize_resume;
mod repeated_modes;
mod residue_adjoint;
mod residues;
mod response;
mod six_dof;
mod transfer;
mod trim;
mod turbulence;
