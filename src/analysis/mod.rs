//! Analyses on assembled models: poles and mode identification,
//! sensitivities, flutter, impulse residues and transfer functions.
pub mod error;
pub mod flutter;
pub mod gust;
pub mod margins;
pub mod modes;
pub mod quantity;
pub mod repeated;
pub mod residues;
pub mod response;
pub mod reversal;
pub mod transfer;
pub mod turbulence;

pub use error::AnalysisError;
pub use margins::{loop_margins, LoopMargins, Margin};
pub use modes::{identify, modes, Modal, Participation, Pole, PoleKind};
pub use quantity::PoleQuantity;
pub use residues::{residues, Residue};
pub use transfer::{transfer_function, TransferFunction};
