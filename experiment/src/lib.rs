//! The paper's protocol end to end (Daly et al., "Robustness for Free", RoboSoft 2024, §III-E):
//! optimise on every training terrain with each algorithm, transfer to every other terrain, and
//! test the paper's claims.
//!
//! - [`config`]: the TOML configuration, validated before any work.
//! - [`protocol`]: one run (optimisation + transfer), a pure function of its seed.
//! - [`runner`]: all runs in parallel with checkpoints and resume.
//! - [`outputs`], [`figures`], [`report`]: the results folder.
//! - [`stats`], [`claims`]: Mann–Whitney U, Wilcoxon signed-rank, Holm; the five claims.

pub mod claims;
pub mod config;
pub mod figures;
pub mod outputs;
pub mod protocol;
pub mod report;
pub mod runner;
pub mod stats;

pub use config::{Algorithm, ConfigError, ExperimentConfig, Resolved};
pub use runner::{execute, Executed, Progress, RunnerError, Silent};

/// Run (or resume) the experiment of `resolved` into `out` and write every output.
pub fn run(
    resolved: &Resolved,
    out: &std::path::Path,
    resume: bool,
    progress: &dyn Progress,
) -> Result<Executed, RunnerError> {
    let ex = execute(resolved, out, resume, progress)?;
    outputs::write_all(resolved, &ex, out)?;
    Ok(ex)
}
