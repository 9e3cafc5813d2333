//! The offline command-line tools (`vsr eval`, `vsr terrains`, `vsr calibrate`, `vsr bench`, …).
//!
//! Each command is a module with an `Args` struct (clap) and a `run` function; `main.rs` only
//! dispatches.

pub mod bench;
pub mod calibrate;
pub mod error;
pub mod eval;
pub mod experiment;
pub mod input;
pub mod render;
pub mod sample;
pub mod terrains;

pub use error::{CliError, CliResult};
