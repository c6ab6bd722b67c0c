//! Verification against the seed paper's tables and independent references.
//!
//! One test binary for the group (each file in `tests/` would otherwise link
//! the whole crate on its own): one module per former test file, test names
//! and their doc comments unchanged.

mod aero_aircraft;
mod flutter_verification;
mod geri_six_dof;
mod verification_maewing1;
mod verification_maewing2;
