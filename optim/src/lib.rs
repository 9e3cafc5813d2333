//! # optim — MAP-Elites grid archive, CMA-ES and CMA-ME with ask/tell
//!
//! Quality-diversity and evolution-strategy optimisers for the vsr project (issue 3), written
//! to reproduce the reference libraries measured in OPTIM-REFERENCE.md: qdpy (grid semantics,
//! `RandomSearchMutPolyBounded`), pyribs (`GridArchive`, `GaussianEmitter`,
//! `EvolutionStrategyEmitter`) and pycma (default strategy parameters, termination, IPOP).
//!
//! * [`archive`]: N-d [`GridArchive`], O(1) insertion, QD metrics, JSON/CSV.
//! * [`map_elites`]: [`MapElites`] with qdpy or Gaussian variation.
//! * [`cmaes`]: [`CmaEs`] (pycma defaults, box bounds, termination, IPOP).
//! * [`cma_me`]: [`CmaMe`] (pyribs CMA-ME: 2imp ranking, filter selection, restarts).
//! * [`benchmarks`], [`weyl`]: benchmark functions and the RNG-free anchor sequence.
//!
//! All optimisers implement [`Optimizer`]: the caller evaluates each asked batch and tells the
//! results back; optim never evaluates, spawns threads or touches files. Every run is
//! reproducible from a `u64` seed (ChaCha8, no global RNG) and bit-identical on rerun.
#![warn(missing_docs)]
// Dense numeric kernels read more clearly with index loops.
#![allow(clippy::needless_range_loop)]

pub mod archive;
pub mod benchmarks;
pub mod cma_me;
pub mod cmaes;
mod linalg;
pub mod map_elites;
pub mod optimizer;
pub mod protocols;
pub mod rng;
pub mod stats;
pub mod weyl;

pub use archive::{AddOutcome, ArchiveError, ArchiveStats, CellRule, Elite, GridArchive};
pub use cma_me::{CmaMe, CmaMeConfig, EsVariant, Ranker, RestartRule, Selection};
pub use cmaes::{
    BoundaryHandling, CmaEs, CmaEsConfig, Direction, StopReason, StrategyParams, Termination,
};
pub use map_elites::{MapElites, MapElitesConfig, Variation};
pub use optimizer::{Evaluated, OptimError, Optimizer};
