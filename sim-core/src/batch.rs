//! Batch evaluation across cores with rayon.

use rayon::prelude::*;

use crate::controller::Genome;
use crate::evaluation::{evaluate, EvalConfig, Evaluation, SimError};
use crate::terrain::Terrain;

/// Evaluates many genomes on one terrain in parallel on the caller's rayon pool (wrap the call in
/// `ThreadPool::install` to choose the worker count). Results are in input order and bit-identical
/// to calling [`evaluate`] on each genome serially: every evaluation is independent and
/// deterministic, nothing is shared but the immutable terrain.
pub fn evaluate_batch(
    genomes: &[Genome],
    terrain: &Terrain,
    cfg: &EvalConfig,
) -> Vec<Result<Evaluation, SimError>> {
    genomes
        .par_iter()
        .map(|g| evaluate(g, terrain, cfg))
        .collect()
}
