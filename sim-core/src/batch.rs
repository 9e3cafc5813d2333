//! Batch evaluation across cores with rayon, [`LANES`] genomes per lock-step pack.

use rayon::prelude::*;

use crate::controller::Genome;
use crate::evaluation::{evaluate_pack, EvalConfig, Evaluation, SimError};
use crate::physics::lanes::LANES;
use crate::terrain::Terrain;

/// Evaluates many genomes on one terrain in parallel on the caller's rayon pool (wrap the call in
/// `ThreadPool::install` to choose the worker count), in packs of up to [`LANES`] stepped in
/// lock-step. The packs are as even as the worker count allows (20 genomes on 2 workers: 7, 7, 6).
/// Results are in input order and bit-identical to calling [`crate::evaluate`] on each genome
/// serially: lanes never mix and nothing is shared but the immutable terrain.
pub fn evaluate_batch(
    genomes: &[Genome],
    terrain: &Terrain,
    cfg: &EvalConfig,
) -> Vec<Result<Evaluation, SimError>> {
    let packs = genomes
        .len()
        .div_ceil(LANES)
        .max(rayon::current_num_threads().min(genomes.len()))
        .max(1);
    let size = genomes.len().div_ceil(packs).max(1);
    genomes
        .par_chunks(size)
        .flat_map_iter(|chunk| evaluate_pack(chunk, terrain, cfg))
        .collect()
}
