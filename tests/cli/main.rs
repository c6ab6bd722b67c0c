//! Command line, studies, the server and the documentation's examples, end to end.
//!
//! One test binary for the group (each file in `tests/` would otherwise link
//! the whole crate on its own): one module per former test file, test names
//! and their doc comments unchanged.

mod bad_input;
mod charts;
mod export;
mod feedback_study;
mod fuzz_inputs;
mod gla_study;
mod gust_command;
mod layers;
mod maewing2_geometry;
mod optimize_study;
mod readme;
mod robust_cli;
mod robust_writes;
mod serve;
mod study_results;
