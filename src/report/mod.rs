//! Reporting: charts and other human-facing output.

pub mod aero_plot;
pub mod export;
pub mod flap_layout;
pub mod plot;
