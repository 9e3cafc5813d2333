//! One run of the paper's protocol (§III-E): optimise on a training terrain, then transfer.
//!
//! Optimisation phase: the algorithm spends its whole budget on the training terrain; CMA-ES keeps
//! its best genome, the QD algorithms their whole archive. Transfer phase: CMA-ES's best genome is
//! re-evaluated on every other terrain; every elite of the archive is re-evaluated on every other
//! terrain and the best is kept. Everything here is a pure function of the run's seed.

use optim::{
    CellRule, CmaEs, CmaEsConfig, CmaMe, CmaMeConfig, Evaluated, GridArchive, MapElites,
    MapElitesConfig, OptimError, Optimizer, Variation,
};
use serde::{Deserialize, Serialize};
use sim_core::{evaluate_batch, EvalConfig, Evaluation, Genome, SimError, Terrain};

use crate::config::{Algorithm, Resolved, VariationKind};

/// Which run: algorithm × training terrain × trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct RunSpec {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// Index of the training terrain in the config's list.
    pub terrain: usize,
    /// Trial number, from 0.
    pub trial: u32,
}

/// The seed of a run, derived from (master seed, terrain spec, trial, algorithm): runs are
/// independent of each other and of the order they are executed in.
pub fn run_seed(master: u64, terrain: &str, trial: u32, algorithm: Algorithm) -> u64 {
    // FNV-1a over the identifying bytes, then SplitMix64's finaliser to spread the bits.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(&master.to_le_bytes());
    eat(terrain.as_bytes());
    eat(&[0xff]);
    eat(&trial.to_le_bytes());
    eat(algorithm.name().as_bytes());
    let mut z = h.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// State of a run after one told batch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvergencePoint {
    /// Evaluations so far.
    pub evaluations: u64,
    /// Best fitness so far (m/s).
    pub best_fitness: f64,
    /// QD-score (offset 0) of the archive — for CMA-ES, of a grid fed every evaluated point.
    pub qd_score: f64,
    /// Fraction of cells occupied.
    pub coverage: f64,
}

/// The best fitness reached on one test terrain in the transfer phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transfer {
    /// Test terrain spec.
    pub terrain: String,
    /// Best fitness there (m/s): of CMA-ES's genome, or of the best re-evaluated elite.
    pub fitness: f64,
    /// The genome that reached it.
    pub genome: Vec<f64>,
    /// Genomes re-evaluated on this terrain.
    pub evaluated: usize,
}

/// Everything a finished run records (what the checkpoint holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Which run.
    pub spec: RunSpec,
    /// Training terrain spec.
    pub train_terrain: String,
    /// The run's seed.
    pub seed: u64,
    /// Max fitness on the training terrain (m/s): CMA-ES's best, or the archive's best elite.
    pub train_fitness: f64,
    /// The genome that reached it.
    pub best_genome: Vec<f64>,
    /// One entry per other terrain, in config order.
    pub transfers: Vec<Transfer>,
    /// After every batch.
    pub convergence: Vec<ConvergencePoint>,
    /// Evaluations the simulator refused (unstable); they were told as fitness 0.
    pub failed_evaluations: u64,
    /// The final archive (the QD algorithms; for CMA-ES the grid of every evaluated point).
    pub archive: GridArchive,
}

/// Why a run could not be carried out.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    /// The optimiser refused its configuration or a batch.
    #[error("{spec:?}: optimiser: {source}")]
    Optimiser {
        /// Which run.
        spec: RunSpec,
        /// The error.
        source: OptimError,
    },
    /// An optimiser asked for a genome the simulator does not accept.
    #[error("{spec:?}: genome: {reason}")]
    Genome {
        /// Which run.
        spec: RunSpec,
        /// Why.
        reason: String,
    },
}

/// The evaluation settings of the experiment.
pub fn eval_config(r: &Resolved) -> EvalConfig {
    EvalConfig {
        preset: r.preset.clone(),
        duration_s: r.config.episode_s,
        ..EvalConfig::default()
    }
}

/// An empty archive as the config describes it.
pub fn new_archive(r: &Resolved) -> Result<GridArchive, OptimError> {
    let rule = match r.config.archive.cell_rule.as_str() {
        "pyribs" => CellRule::Pyribs,
        _ => CellRule::Qdpy,
    };
    Ok(GridArchive::new(&r.config.archive.shape, &r.bounds, rule)?)
}

fn build_optimiser(
    r: &Resolved,
    spec: RunSpec,
    n: usize,
    seed: u64,
) -> Result<Box<dyn Optimizer>, OptimError> {
    let c = &r.config;
    let bounds = vec![(0.0, 1.0); n];
    Ok(match spec.algorithm {
        Algorithm::MapElites => {
            let variation = match c.map_elites.variation {
                VariationKind::Polynomial => Variation::QDPY_DEFAULT,
                VariationKind::Gaussian => Variation::Gaussian {
                    sigma: c.map_elites.sigma,
                },
            };
            let cfg = MapElitesConfig {
                bounds,
                batch_size: c.batch_size,
                budget: c.evaluations,
                variation,
            };
            Box::new(MapElites::new(cfg, new_archive(r)?, seed)?)
        }
        Algorithm::CmaEs => {
            // The paper runs every algorithm for its complete budget (§III-E), so no early stop.
            let cfg = CmaEsConfig {
                lambda: Some(c.batch_size),
                x0: vec![c.cma_es.x0; n],
                sigma0: c.cma_es.sigma0,
                max_evaluations: c.evaluations,
                bounds: Some(bounds),
                ..CmaEsConfig::paper(n)
            };
            Box::new(CmaEs::new(cfg, seed)?)
        }
        Algorithm::CmaMe => {
            let mut cfg = CmaMeConfig::pyribs_default(bounds, c.cma_es.sigma0, c.evaluations);
            cfg.x0 = vec![c.cma_es.x0; n];
            cfg.batch_size = c.batch_size;
            Box::new(CmaMe::new(cfg, new_archive(r)?, seed)?)
        }
    })
}

fn to_genomes(
    spec: RunSpec,
    batch: Vec<Vec<f64>>,
    cfg: &EvalConfig,
) -> Result<Vec<Genome>, ProtocolError> {
    batch
        .into_iter()
        .map(|g| {
            // Optimisers keep genomes in the box; clamp away last-ulp excursions of a transform.
            let g = g.into_iter().map(|x| x.clamp(0.0, 1.0)).collect();
            Genome::new(g, &cfg.shape).map_err(|e| ProtocolError::Genome {
                spec,
                reason: e.to_string(),
            })
        })
        .collect()
}

fn told(results: &[Result<Evaluation, SimError>], failed: &mut u64) -> Vec<Evaluated> {
    results
        .iter()
        .map(|r| match r {
            Ok(ev) => Evaluated::new(ev.fitness, vec![ev.squish, ev.wobble]),
            Err(_) => {
                *failed += 1;
                Evaluated::new(0.0, vec![0.0, 0.0])
            }
        })
        .collect()
}

/// Carry out one run: optimisation, then transfer. `progress(n)` is called after every `n`
/// evaluations.
pub fn run(
    r: &Resolved,
    spec: RunSpec,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunRecord, ProtocolError> {
    let cfg = eval_config(r);
    let train = &r.terrains[spec.terrain];
    let train_spec = r.config.terrains[spec.terrain].clone();
    let seed = run_seed(
        r.config.master_seed,
        &train_spec,
        spec.trial,
        spec.algorithm,
    );
    let n = 2 + cfg.shape.columns();
    let opt_err = |source| ProtocolError::Optimiser { spec, source };
    let mut opt = build_optimiser(r, spec, n, seed).map_err(opt_err)?;
    // For CMA-ES, a grid fed every evaluated point gives it a QD-score curve too.
    let mut shadow = new_archive(r).map_err(opt_err)?;
    let mut convergence = Vec::new();
    let mut failed = 0u64;
    let mut best: Option<(Vec<f64>, f64)> = None;

    while !opt.is_done() {
        let batch = opt.ask().map_err(opt_err)?;
        let genomes = to_genomes(spec, batch, &cfg)?;
        let results = evaluate_batch(&genomes, train, &cfg);
        let evals = told(&results, &mut failed);
        opt.tell(&evals).map_err(opt_err)?;
        let count = opt.evaluations();
        for (g, e) in genomes.iter().zip(&evals) {
            if best.as_ref().is_none_or(|b| e.fitness > b.1) {
                best = Some((g.genes().to_vec(), e.fitness));
            }
            if !spec.algorithm.is_qd() {
                shadow
                    .add(g.genes(), e.fitness, &e.descriptor, count)
                    .map_err(|e| opt_err(e.into()))?;
            }
        }
        let archive = opt.archive().unwrap_or(&shadow);
        convergence.push(ConvergencePoint {
            evaluations: count,
            best_fitness: best.as_ref().map_or(0.0, |b| b.1),
            qd_score: archive.qd_score(0.0),
            coverage: archive.coverage(),
        });
        progress(genomes.len() as u64);
    }

    let archive = opt.archive().cloned().unwrap_or(shadow);
    // Training fitness: CMA-ES's best genome, or the archive's best elite (the same number for a
    // deterministic simulator, since every elite's fitness is its evaluation).
    let (best_genome, train_fitness) = if spec.algorithm.is_qd() {
        archive
            .best()
            .map(|e| (e.genome.clone(), e.fitness))
            .unwrap_or_default()
    } else {
        best.unwrap_or_default()
    };

    let candidates: Vec<Vec<f64>> = if spec.algorithm.is_qd() {
        archive.elites().map(|e| e.genome.clone()).collect()
    } else {
        vec![best_genome.clone()]
    };
    let candidates = to_genomes(spec, candidates, &cfg)?;
    let mut transfers = Vec::new();
    for (i, test) in r.terrains.iter().enumerate() {
        if i == spec.terrain {
            continue;
        }
        transfers.push(transfer(&candidates, test, &r.config.terrains[i], &cfg));
        progress(candidates.len() as u64);
    }
    Ok(RunRecord {
        spec,
        train_terrain: train_spec,
        seed,
        train_fitness,
        best_genome,
        transfers,
        convergence,
        failed_evaluations: failed,
        archive,
    })
}

/// The transfer step on one test terrain: every candidate re-evaluated, the best kept (ties keep
/// the earlier candidate; an evaluation the simulator refuses counts as fitness 0).
pub fn transfer(candidates: &[Genome], test: &Terrain, spec: &str, cfg: &EvalConfig) -> Transfer {
    let results = evaluate_batch(candidates, test, cfg);
    let mut best = (0usize, f64::NEG_INFINITY);
    for (i, r) in results.iter().enumerate() {
        let f = r.as_ref().map_or(0.0, |e| e.fitness);
        if f > best.1 {
            best = (i, f);
        }
    }
    Transfer {
        terrain: spec.to_string(),
        fitness: best.1.max(0.0),
        genome: candidates
            .get(best.0)
            .map(|g| g.genes().to_vec())
            .unwrap_or_default(),
        evaluated: candidates.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_differ_per_run_and_are_stable() {
        let a = run_seed(1, "flat", 0, Algorithm::CmaEs);
        assert_eq!(a, run_seed(1, "flat", 0, Algorithm::CmaEs));
        assert_ne!(a, run_seed(1, "flat", 1, Algorithm::CmaEs));
        assert_ne!(a, run_seed(1, "spiky", 0, Algorithm::CmaEs));
        assert_ne!(a, run_seed(1, "flat", 0, Algorithm::MapElites));
        assert_ne!(a, run_seed(2, "flat", 0, Algorithm::CmaEs));
    }
}
