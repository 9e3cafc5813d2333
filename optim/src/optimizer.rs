//! The ask/tell interface shared by every optimiser, and its error type.
//!
//! The caller evaluates: `ask()` hands out a batch of genomes, the caller computes a fitness
//! (and, for the QD algorithms, a descriptor) for each, in the same order, and passes them to
//! `tell()`. Optimisers never evaluate anything themselves, spawn threads or touch files.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::archive::{ArchiveError, GridArchive};

/// The result of evaluating one asked genome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluated {
    /// Fitness in the optimiser's own sense (QD algorithms maximise; CMA-ES per its
    /// [`crate::Direction`]).
    pub fitness: f64,
    /// Descriptor (behaviour); ignored by a plain CMA-ES without an attached archive.
    pub descriptor: Vec<f64>,
}

impl Evaluated {
    /// Shorthand constructor.
    pub fn new(fitness: f64, descriptor: Vec<f64>) -> Self {
        Evaluated {
            fitness,
            descriptor,
        }
    }
}

/// Errors of the optimisers. A failed `tell()` leaves the optimiser unchanged (the pending
/// batch is still pending and can be told again).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum OptimError {
    /// A configuration value is invalid.
    #[error("invalid configuration: {field}: {reason}")]
    InvalidConfig {
        /// The offending field.
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// `tell()` without a pending `ask()`.
    #[error("tell() without a pending ask()")]
    TellWithoutAsk,
    /// `tell()` with a different number of results than genomes asked.
    #[error("told {got} results but {expected} genomes were asked")]
    ResultCount {
        /// Genomes asked.
        expected: usize,
        /// Results told.
        got: usize,
    },
    /// A fitness is NaN (or infinite).
    #[error("result {index}: fitness is not finite ({value})")]
    NonFiniteFitness {
        /// Index in the batch.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A descriptor has the wrong length.
    #[error("result {index}: descriptor has length {got}, expected {expected}")]
    DescriptorLength {
        /// Index in the batch.
        index: usize,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A descriptor component is NaN or infinite.
    #[error("result {index}: descriptor component {axis} is not finite")]
    NonFiniteDescriptor {
        /// Index in the batch.
        index: usize,
        /// Axis.
        axis: usize,
    },
    /// `ask()` after the budget is spent or the run terminated.
    #[error("the optimiser is done (budget spent or terminated)")]
    Done,
    /// An archive error.
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    /// State could not be (de)serialised.
    #[error("serialisation error: {0}")]
    Serde(String),
}

/// Ask/tell optimiser over genomes in a box.
///
/// Contract: `ask()` returns a non-empty batch (calling it again before `tell()` returns the
/// same pending batch); `tell()` takes one [`Evaluated`] per asked genome, in order. Bad input
/// to `tell()` is a typed error, never a panic, and leaves the state unchanged.
pub trait Optimizer: Send {
    /// The next batch of genomes to evaluate.
    fn ask(&mut self) -> Result<Vec<Vec<f64>>, OptimError>;
    /// Report the evaluations of the last asked batch.
    fn tell(&mut self, results: &[Evaluated]) -> Result<(), OptimError>;
    /// Evaluations told so far.
    fn evaluations(&self) -> u64;
    /// Budget reached (or, for CMA-ES, terminated with no restarts left).
    fn is_done(&self) -> bool;
    /// Best genome and fitness told so far (in the optimiser's own sense).
    fn best(&self) -> Option<(Vec<f64>, f64)>;
    /// The archive, for MAP-Elites and CMA-ME (and a CMA-ES with an attached archive).
    fn archive(&self) -> Option<&GridArchive>;
}

/// Validate a batch of results against the pending batch size and descriptor length
/// (`desc_len = None` skips descriptor checks).
pub(crate) fn validate_results(
    results: &[Evaluated],
    expected: usize,
    desc_len: Option<usize>,
) -> Result<(), OptimError> {
    if results.len() != expected {
        return Err(OptimError::ResultCount {
            expected,
            got: results.len(),
        });
    }
    for (index, r) in results.iter().enumerate() {
        if !r.fitness.is_finite() {
            return Err(OptimError::NonFiniteFitness {
                index,
                value: r.fitness,
            });
        }
        if let Some(m) = desc_len {
            if r.descriptor.len() != m {
                return Err(OptimError::DescriptorLength {
                    index,
                    expected: m,
                    got: r.descriptor.len(),
                });
            }
            if let Some(axis) = r.descriptor.iter().position(|d| !d.is_finite()) {
                return Err(OptimError::NonFiniteDescriptor { index, axis });
            }
        }
    }
    Ok(())
}

/// Largest batch (or population) any optimiser accepts, a guard against absurd allocations.
pub const MAX_BATCH: usize = 1 << 24;

/// Validate a box `[(lo, hi)]` of dimension `n`: finite `lo < hi` whose width `hi - lo` is also
/// finite (a box like `(-1e308, 1e308)` would make uniform draws and mutations overflow to ±∞).
pub(crate) fn validate_box(
    field: &'static str,
    bounds: &[(f64, f64)],
    n: usize,
) -> Result<(), OptimError> {
    if bounds.len() != n {
        return Err(OptimError::InvalidConfig {
            field,
            reason: format!("{} bounds for {} genes", bounds.len(), n),
        });
    }
    for (i, &(lo, hi)) in bounds.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(OptimError::InvalidConfig {
                field,
                reason: format!("gene {i}: need finite lo < hi, got ({lo}, {hi})"),
            });
        }
        if !(hi - lo).is_finite() {
            return Err(OptimError::InvalidConfig {
                field,
                reason: format!("gene {i}: the width hi - lo of ({lo}, {hi}) overflows"),
            });
        }
    }
    Ok(())
}
