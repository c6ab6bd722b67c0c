//! Reporting: charts and other human-facing output.

pub mod plot;
