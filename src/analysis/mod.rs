//! Analyses on assembled models: poles and mode identification,
//! sensitivities, flutter, impulse residues and transfer functions.
pub mod flutter;
pub mod modes;
pub mod residues;
pub mod response;
pub mod sensitivity;
pub mod transfer;

pub use modes::{identify, modes, Modal, Participation, Pole, PoleKind};
pub use residues::{residues, Residue};
pub use transfer::{transfer_function, TransferFunction};
