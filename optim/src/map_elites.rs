//! MAP-Elites with batch ask/tell over genomes in a box.
//!
//! [`Variation::Qdpy`] mirrors qdpy's `RandomSearchMutPolyBounded` (its README default;
//! OPTIM-REFERENCE §4.5): per asked genome, if the archive is empty a uniform genome; otherwise
//! with probability `init_pb` (0.5) a uniform genome, else a copy of a uniformly chosen elite
//! mutated gene-wise with probability `mut_pb` (0.2) by DEAP/qdpy polynomial bounded mutation
//! (η = 20, result clamped). [`Variation::Gaussian`] mirrors pyribs' `GaussianEmitter`: a uniform
//! elite plus N(0, σ²) on every gene, clipped to the box (the first batch, with an empty archive,
//! is uniform, as pyribs' `initial_solutions` in the reference runs).
//!
//! The archive is frozen while a batch is asked (qdpy `batch_mode`, pyribs scheduler): all
//! genomes of a batch are generated from the archive as it was after the previous `tell()`.
//! `tell()` then inserts the results one by one in batch order.

use crate::archive::GridArchive;
use crate::optimizer::{
    validate_box, validate_results, Evaluated, OptimError, Optimizer, MAX_BATCH,
};
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// How MAP-Elites produces new genomes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Variation {
    /// qdpy `RandomSearchMutPolyBounded`: uniform with probability `init_pb`, else a random
    /// elite with polynomial bounded mutation (per-gene probability `mut_pb`, index `eta`).
    Qdpy {
        /// Probability of a uniform random genome (qdpy `init_pb`/`sel_pb`: 0.5).
        init_pb: f64,
        /// Per-gene mutation probability (qdpy `mut_pb`: 0.2).
        mut_pb: f64,
        /// Distribution index η of the polynomial mutation (qdpy `eta`: 20).
        eta: f64,
    },
    /// pyribs `GaussianEmitter`: random elite + N(0, σ²) per gene (σ in genome units), clipped.
    Gaussian {
        /// Standard deviation (pyribs ARM reference: 0.1).
        sigma: f64,
    },
}

impl Variation {
    /// qdpy's default: `init_pb = 0.5, mut_pb = 0.2, eta = 20`.
    pub const QDPY_DEFAULT: Variation = Variation::Qdpy {
        init_pb: 0.5,
        mut_pb: 0.2,
        eta: 20.0,
    };
}

impl Default for Variation {
    fn default() -> Self {
        Variation::QDPY_DEFAULT
    }
}

/// Configuration of [`MapElites`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapElitesConfig {
    /// Genome box, one `(lo, hi)` per gene (the paper: `[0, 1]ⁿ`).
    pub bounds: Vec<(f64, f64)>,
    /// Genomes per `ask()` (the paper: 20).
    pub batch_size: usize,
    /// Total evaluations (the paper: 2000). The last batch is shortened to fit.
    pub budget: u64,
    /// Variation operator.
    pub variation: Variation,
}

impl MapElitesConfig {
    /// The paper's setting: genomes in `[0, 1]ⁿ`, batch 20, budget 2000, qdpy variation.
    pub fn paper(n: usize) -> Self {
        MapElitesConfig {
            bounds: vec![(0.0, 1.0); n],
            batch_size: 20,
            budget: 2000,
            variation: Variation::QDPY_DEFAULT,
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), OptimError> {
        if self.bounds.is_empty() {
            return Err(OptimError::InvalidConfig {
                field: "bounds",
                reason: "genome must have at least one gene".into(),
            });
        }
        validate_box("bounds", &self.bounds, self.bounds.len())?;
        if self.batch_size == 0 || self.batch_size > MAX_BATCH {
            return Err(OptimError::InvalidConfig {
                field: "batch_size",
                reason: format!("must be in 1..={MAX_BATCH}, got {}", self.batch_size),
            });
        }
        if self.budget == 0 {
            return Err(OptimError::InvalidConfig {
                field: "budget",
                reason: "must be > 0".into(),
            });
        }
        match self.variation {
            Variation::Qdpy {
                init_pb,
                mut_pb,
                eta,
            } => {
                if !(0.0..=1.0).contains(&init_pb) {
                    return Err(OptimError::InvalidConfig {
                        field: "variation.init_pb",
                        reason: format!("must be in [0, 1], got {init_pb}"),
                    });
                }
                if !(0.0..=1.0).contains(&mut_pb) {
                    return Err(OptimError::InvalidConfig {
                        field: "variation.mut_pb",
                        reason: format!("must be in [0, 1], got {mut_pb}"),
                    });
                }
                if !(eta.is_finite() && eta >= 0.0) {
                    return Err(OptimError::InvalidConfig {
                        field: "variation.eta",
                        reason: format!("must be finite and >= 0, got {eta}"),
                    });
                }
            }
            Variation::Gaussian { sigma } => {
                if !(sigma.is_finite() && sigma > 0.0) {
                    return Err(OptimError::InvalidConfig {
                        field: "variation.sigma",
                        reason: format!("must be finite and > 0, got {sigma}"),
                    });
                }
            }
        }
        Ok(())
    }
}

/// DEAP / qdpy polynomial bounded mutation of one gene `x ∈ [lo, hi]` for the uniform draw `u`
/// (Deb & Agrawal; DEAP `mutPolynomialBounded`), result clamped to `[lo, hi]`:
/// `u < 0.5`: `δ = (2u + (1−2u)(1−δ₁)^(η+1))^(1/(η+1)) − 1`, else
/// `δ = 1 − (2(1−u) + 2(u−0.5)(1−δ₂)^(η+1))^(1/(η+1))`, with `δ₁ = (x−lo)/(hi−lo)`,
/// `δ₂ = (hi−x)/(hi−lo)`; `x' = x + δ(hi−lo)`.
pub fn polynomial_bounded(x: f64, u: f64, eta: f64, lo: f64, hi: f64) -> f64 {
    let d1 = (x - lo) / (hi - lo);
    let d2 = (hi - x) / (hi - lo);
    let p = 1.0 / (eta + 1.0);
    let dq = if u < 0.5 {
        let xy = 1.0 - d1;
        let val = 2.0 * u + (1.0 - 2.0 * u) * xy.powf(eta + 1.0);
        val.powf(p) - 1.0
    } else {
        let xy = 1.0 - d2;
        let val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * xy.powf(eta + 1.0);
        1.0 - val.powf(p)
    };
    (x + dq * (hi - lo)).clamp(lo, hi)
}

/// MAP-Elites (Mouret & Clune 2015) with batch ask/tell, qdpy- or pyribs-style variation.
#[derive(Debug, Clone)]
pub struct MapElites {
    cfg: MapElitesConfig,
    archive: GridArchive,
    rng: Rng,
    pending: Option<Vec<Vec<f64>>>,
    evaluations: u64,
    best: Option<(Vec<f64>, f64)>,
    last_added: usize,
}

impl MapElites {
    /// A new run on `archive` (may already hold elites, e.g. to resume), seeded by `seed`.
    pub fn new(cfg: MapElitesConfig, archive: GridArchive, seed: u64) -> Result<Self, OptimError> {
        cfg.validate()?;
        let n = cfg.bounds.len();
        let archive = match archive.genome_len() {
            Some(m) if m != n => {
                return Err(OptimError::InvalidConfig {
                    field: "archive",
                    reason: format!("archive holds genomes of length {m}, config has {n} genes"),
                })
            }
            Some(_) => archive,
            None => archive.with_genome_len(n)?,
        };
        let best = archive.best().map(|e| (e.genome.clone(), e.fitness));
        Ok(MapElites {
            cfg,
            archive,
            rng: Rng::new(seed),
            pending: None,
            evaluations: 0,
            best,
            last_added: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MapElitesConfig {
        &self.cfg
    }
    /// Consume the optimiser and return its archive.
    pub fn into_archive(self) -> GridArchive {
        self.archive
    }
    /// Number of archive changes (new or improved cells) in the last `tell()`.
    pub fn last_added(&self) -> usize {
        self.last_added
    }

    fn uniform_genome(&mut self) -> Vec<f64> {
        let b = &self.cfg.bounds;
        let mut g = Vec::with_capacity(b.len());
        for &(lo, hi) in b {
            g.push(self.rng.uniform_in(lo, hi));
        }
        g
    }

    fn variant(&mut self) -> Vec<f64> {
        if self.archive.is_empty() {
            return self.uniform_genome();
        }
        match self.cfg.variation {
            Variation::Qdpy {
                init_pb,
                mut_pb,
                eta,
            } => {
                if self.rng.uniform() < init_pb {
                    return self.uniform_genome();
                }
                let i = self.rng.below(self.archive.len());
                let mut g = self
                    .archive
                    .elite_at(i)
                    .expect("index < len")
                    .genome
                    .clone();
                for (x, &(lo, hi)) in g.iter_mut().zip(&self.cfg.bounds) {
                    if self.rng.uniform() < mut_pb {
                        let u = self.rng.uniform();
                        *x = polynomial_bounded(*x, u, eta, lo, hi);
                    }
                }
                g
            }
            Variation::Gaussian { sigma } => {
                let i = self.rng.below(self.archive.len());
                let mut g = self
                    .archive
                    .elite_at(i)
                    .expect("index < len")
                    .genome
                    .clone();
                for (x, &(lo, hi)) in g.iter_mut().zip(&self.cfg.bounds) {
                    *x = (*x + sigma * self.rng.normal()).clamp(lo, hi);
                }
                g
            }
        }
    }
}

impl Optimizer for MapElites {
    fn ask(&mut self) -> Result<Vec<Vec<f64>>, OptimError> {
        if let Some(p) = &self.pending {
            return Ok(p.clone());
        }
        if self.is_done() {
            return Err(OptimError::Done);
        }
        let k = (self.cfg.budget - self.evaluations).min(self.cfg.batch_size as u64) as usize;
        let batch: Vec<Vec<f64>> = (0..k).map(|_| self.variant()).collect();
        self.pending = Some(batch.clone());
        Ok(batch)
    }

    fn tell(&mut self, results: &[Evaluated]) -> Result<(), OptimError> {
        let pending = self.pending.as_ref().ok_or(OptimError::TellWithoutAsk)?;
        validate_results(results, pending.len(), Some(self.archive.descriptor_len()))?;
        // Check the whole batch against the archive before changing anything, so a bad entry
        // (e.g. a non-finite gene bred from an elite outside the box) is a typed error and the
        // state stays as it was; after this every `add` below succeeds.
        for (g, r) in pending.iter().zip(results) {
            self.archive.check(g, r.fitness, &r.descriptor)?;
        }
        let Some(pending) = self.pending.take() else {
            return Err(OptimError::TellWithoutAsk);
        };
        let mut added = 0;
        for (g, r) in pending.iter().zip(results) {
            self.evaluations += 1;
            let out = self
                .archive
                .add(g, r.fitness, &r.descriptor, self.evaluations)?;
            added += out.is_added() as usize;
            if self.best.as_ref().is_none_or(|(_, f)| r.fitness > *f) {
                self.best = Some((g.clone(), r.fitness));
            }
        }
        self.last_added = added;
        Ok(())
    }

    fn evaluations(&self) -> u64 {
        self.evaluations
    }
    fn is_done(&self) -> bool {
        self.evaluations >= self.cfg.budget
    }
    fn best(&self) -> Option<(Vec<f64>, f64)> {
        self.best.clone()
    }
    fn archive(&self) -> Option<&GridArchive> {
        Some(&self.archive)
    }
}
