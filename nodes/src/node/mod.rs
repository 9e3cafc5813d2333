//! The ROS 2 nodes of the suite: sim, optimiser and repertoire.
//!
//! Entry points (each takes the process arguments without the program name, `--ros-args …`
//! included, and runs until SIGINT/SIGTERM or `VSR_RUN_SECS`): [`run_sim`], [`run_optimiser`],
//! [`run_repertoire`]; and the `vsr call` client, [`run_call`] (the words after `call`).

pub mod call;
pub mod common;
pub mod engine;
pub mod optimiser;
pub mod repertoire;
pub mod sim;
pub mod store;

pub use call::run_call;
pub use optimiser::run_optimiser;
pub use repertoire::run_repertoire;
pub use sim::run_sim;
