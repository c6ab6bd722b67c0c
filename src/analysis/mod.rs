//! Analyses on assembled models: poles and mode identification, and (in
//! later modules) flutter, responses, transfer functions and residues.
pub mod flutter;
pub mod modes;
pub mod residues;
pub mod response;
pub mod sensitivity;

pub use modes::{identify, modes, Modal, Participation, Pole, PoleKind};
pub use residues::{residues, Residue};
