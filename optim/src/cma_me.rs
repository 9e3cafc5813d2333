//! CMA-ME (Fontaine et al. 2020): CMA-ES emitters feeding a grid archive, as pyribs'
//! `EvolutionStrategyEmitter(ranker="2imp", selection_rule="filter",
//! restart_rule="no_improvement")` with pyribs' own CMA-ES (OPTIM-REFERENCE §4.5).
//!
//! Per emitter and iteration: sample `batch_size` solutions from N(m, σ²C) (resampling
//! infeasible ones, pyribs style; clipped after 1000 redraws so it can never hang); after the
//! caller evaluates them, every solution gets pyribs' add status against the archive **as it was
//! before the batch** (2 = new cell, 1 = improves its cell, 0 = not added) and its improvement
//! value (objective for a new cell, objective − incumbent otherwise); then all are inserted.
//! The two-stage improvement ranker sorts by (status, value) descending; "filter" selection uses
//! the added solutions (status > 0) as parents with truncation log weights
//! `ln(k + 0.5) − ln(i)`; the ES update uses the tutorial's learning rates for that μ (pyribs'
//! `_calc_strat_params`). An emitter restarts from a uniformly drawn elite with σ0 and C = I
//! when no solution was added, or when its ES stops (condition number > 1e14,
//! `σ·√max eig < 1e-11`, or flat ranking).

use crate::archive::{AddOutcome, GridArchive};
use crate::linalg::{sym_eigen, sym_eigen_warm};
use crate::optimizer::{
    validate_box, validate_results, Evaluated, OptimError, Optimizer, MAX_BATCH,
};
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// How an emitter ranks its solutions (pyribs rankers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Ranker {
    /// pyribs "2imp": by add status (new > improved > not added), then by improvement value.
    #[default]
    TwoStageImprovement,
    /// pyribs "imp": by improvement value only.
    Improvement,
}

/// How many ranked solutions become parents.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Selection {
    /// pyribs "filter": the solutions that entered the archive.
    #[default]
    Filter,
    /// pyribs "mu": the best half.
    Mu,
}

/// When an emitter restarts (besides its ES stop criteria).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RestartRule {
    /// pyribs "no_improvement": when no solution of the batch entered the archive.
    #[default]
    NoImprovement,
    /// pyribs "basic": only when the ES stops.
    Basic,
    /// Every `k` iterations.
    Every(u64),
}

/// Which covariance update the emitters' CMA-ES uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum EsVariant {
    /// Exactly pyribs' `CMAEvolutionStrategy.tell` (≤ 0.12): the rank-one path is accumulated
    /// from the unnormalised mean shift `m' − m` and enters C as `c1²·pc·pcᵀ`, so the rank-one
    /// update is much weaker than the tutorial's. The reference figures were made with this.
    #[default]
    Pyribs,
    /// The tutorial's update: `pc` from `(m' − m)/σ`, rank-one term `c1·pc·pcᵀ`.
    Tutorial,
}

/// Configuration of [`CmaMe`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmaMeConfig {
    /// Initial mean of every emitter (genome length = `x0.len()`); ARM reference: `0.5·1`.
    pub x0: Vec<f64>,
    /// Initial and restart step size (ARM reference: 0.1).
    pub sigma0: f64,
    /// Optional genome box (ARM: `[0,1]ⁿ`), enforced by resampling.
    pub bounds: Option<Vec<(f64, f64)>>,
    /// Solutions per emitter per iteration (20).
    pub batch_size: usize,
    /// Number of emitters (1 in the reference runs).
    pub emitters: usize,
    /// Total evaluations; whole iterations are asked, so a budget that is not a multiple of
    /// `batch_size·emitters` is overrun by less than one iteration.
    pub budget: u64,
    /// Ranker ("2imp").
    pub ranker: Ranker,
    /// Parent selection ("filter").
    pub selection: Selection,
    /// Restart rule ("no_improvement").
    pub restart: RestartRule,
    /// Covariance update of the emitters (pyribs' by default).
    pub es_variant: EsVariant,
}

impl CmaMeConfig {
    /// The pyribs reference setting on a genome box: x0 = box centre, one emitter, batch 20.
    pub fn pyribs_default(bounds: Vec<(f64, f64)>, sigma0: f64, budget: u64) -> Self {
        CmaMeConfig {
            x0: bounds.iter().map(|(l, h)| 0.5 * (l + h)).collect(),
            sigma0,
            bounds: Some(bounds),
            batch_size: 20,
            emitters: 1,
            budget,
            ranker: Ranker::TwoStageImprovement,
            selection: Selection::Filter,
            restart: RestartRule::NoImprovement,
            es_variant: EsVariant::Pyribs,
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), OptimError> {
        let bad =
            |field: &'static str, reason: String| Err(OptimError::InvalidConfig { field, reason });
        if self.x0.is_empty() {
            return bad("x0", "genome must have at least one gene".into());
        }
        if self.x0.iter().any(|v| !v.is_finite()) {
            return bad("x0", "must be finite".into());
        }
        if !(self.sigma0.is_finite() && self.sigma0 > 0.0) {
            return bad(
                "sigma0",
                format!("must be finite and > 0, got {}", self.sigma0),
            );
        }
        if !(2..=MAX_BATCH).contains(&self.batch_size) {
            return bad(
                "batch_size",
                format!("must be in 2..={MAX_BATCH}, got {}", self.batch_size),
            );
        }
        if self.emitters == 0 || self.emitters.saturating_mul(self.batch_size) > MAX_BATCH {
            return bad(
                "emitters",
                format!("need emitters >= 1 and emitters x batch_size <= {MAX_BATCH}"),
            );
        }
        if self.budget == 0 {
            return bad("budget", "must be > 0".into());
        }
        if let RestartRule::Every(0) = self.restart {
            return bad("restart", "Every(k) needs k > 0".into());
        }
        if let Some(b) = &self.bounds {
            validate_box("bounds", b, self.x0.len())?;
            if self
                .x0
                .iter()
                .zip(b)
                .any(|(&x, &(lo, hi))| x < lo || x > hi)
            {
                return bad("x0", "outside the bounds".into());
            }
        }
        Ok(())
    }
}

/// pyribs' CMA-ES (`ribs.emitters.opt.CMAEvolutionStrategy`, truncation weights).
#[derive(Debug, Clone)]
struct EmitterEs {
    variant: EsVariant,
    n: usize,
    batch: usize,
    sigma0: f64,
    mean: Vec<f64>,
    sigma: f64,
    c: Vec<f64>,
    b: Vec<f64>,
    eig: Vec<f64>,
    inv_sqrt: Vec<f64>,
    pc: Vec<f64>,
    ps: Vec<f64>,
    current_eval: u64,
    updated_eval: u64,
    lazy_gap: f64,
    itrs: u64,
    restarts: u64,
    eigen_count: u64,
}

struct Params {
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
}

fn strat_params(n: usize, k: usize) -> Params {
    let nf = n as f64;
    let mut w: Vec<f64> = (1..=k)
        .map(|i| (k as f64 + 0.5).ln() - (i as f64).ln())
        .collect();
    let s: f64 = w.iter().sum();
    w.iter_mut().for_each(|x| *x /= s);
    let sw: f64 = w.iter().sum();
    let mueff = sw * sw / w.iter().map(|x| x * x).sum::<f64>();
    let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
    let cs = (mueff + 2.0) / (nf + mueff + 5.0);
    let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
    let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
    Params {
        weights: w,
        mueff,
        cc,
        cs,
        c1,
        cmu,
    }
}

impl EmitterEs {
    fn new(variant: EsVariant, n: usize, batch: usize, sigma0: f64, x0: &[f64]) -> Self {
        let p = strat_params(n, batch / 2);
        let lazy_gap = 0.5 * n as f64 * batch as f64 / (p.c1 + p.cmu) / (n * n) as f64;
        let mut es = EmitterEs {
            variant,
            n,
            batch,
            sigma0,
            mean: vec![],
            sigma: sigma0,
            c: vec![],
            b: vec![],
            eig: vec![],
            inv_sqrt: vec![],
            pc: vec![],
            ps: vec![],
            current_eval: 0,
            updated_eval: 0,
            lazy_gap,
            itrs: 0,
            restarts: 0,
            eigen_count: 0,
        };
        es.reset(x0);
        es
    }

    fn reset(&mut self, x0: &[f64]) {
        let n = self.n;
        let mut id = vec![0.0; n * n];
        for i in 0..n {
            id[i * n + i] = 1.0;
        }
        self.mean = x0.to_vec();
        self.sigma = self.sigma0;
        self.c = id.clone();
        self.b = id.clone();
        self.inv_sqrt = id;
        self.eig = vec![1.0; n];
        self.pc = vec![0.0; n];
        self.ps = vec![0.0; n];
        self.current_eval = 0;
        self.updated_eval = 0;
    }

    fn update_eigensystem(&mut self) {
        if (self.current_eval as f64) <= self.updated_eval as f64 + self.lazy_gap {
            return;
        }
        let n = self.n;
        // warm start from the previous basis; a cold decomposition every 64th time keeps the
        // basis orthonormal to machine precision
        self.eigen_count += 1;
        let (eig, b) = if self.eigen_count & 63 == 0 {
            sym_eigen(&self.c, n)
        } else {
            sym_eigen_warm(&self.c, n, &self.b)
        };
        self.eig = eig.into_iter().map(|e| e.max(1e-20)).collect();
        self.b = b;
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for k in 0..n {
                    s += self.b[i * n + k] * self.b[j * n + k] / self.eig[k].sqrt();
                }
                self.inv_sqrt[i * n + j] = s;
            }
        }
        self.updated_eval = self.current_eval;
    }

    fn ask(&mut self, rng: &mut Rng, bounds: Option<&[(f64, f64)]>) -> Vec<Vec<f64>> {
        self.update_eigensystem();
        let n = self.n;
        let sq: Vec<f64> = self.eig.iter().map(|e| e.sqrt()).collect();
        let mut out = Vec::with_capacity(self.batch);
        let mut z = vec![0.0; n];
        for _ in 0..self.batch {
            let mut x = vec![0.0; n];
            for _try in 0..1000 {
                for (zi, s) in z.iter_mut().zip(&sq) {
                    *zi = self.sigma * rng.normal() * s;
                }
                for (i, xi) in x.iter_mut().enumerate() {
                    let row = &self.b[i * n..(i + 1) * n];
                    *xi = self.mean[i] + row.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>();
                }
                match bounds {
                    Some(b) if x.iter().zip(b).any(|(&v, &(lo, hi))| v < lo || v > hi) => {}
                    _ => break,
                }
            }
            if let Some(b) = bounds {
                for (v, &(lo, hi)) in x.iter_mut().zip(b) {
                    *v = v.clamp(lo, hi);
                }
            }
            out.push(x);
        }
        out
    }

    fn tell(&mut self, xs: &[Vec<f64>], ranking: &[usize], num_parents: usize) {
        self.current_eval += xs.len() as u64;
        if num_parents == 0 {
            return;
        }
        let n = self.n;
        let p = strat_params(n, num_parents);
        let damps = 1.0 + 2.0 * (((p.mueff - 1.0) / (n as f64 + 1.0)).sqrt() - 1.0).max(0.0) + p.cs;
        let parents: Vec<&Vec<f64>> = ranking[..num_parents].iter().map(|&i| &xs[i]).collect();
        let old_mean = self.mean.clone();
        let mut mean = vec![0.0; n];
        for (w, x) in p.weights.iter().zip(&parents) {
            for k in 0..n {
                mean[k] += w * x[k];
            }
        }
        self.mean = mean;
        let y: Vec<f64> = self
            .mean
            .iter()
            .zip(&old_mean)
            .map(|(a, b)| a - b)
            .collect();
        let mut z = vec![0.0; n];
        for (i, zi) in z.iter_mut().enumerate() {
            let row = &self.inv_sqrt[i * n..(i + 1) * n];
            *zi = row.iter().zip(&y).map(|(a, b)| a * b).sum();
        }
        let f = (p.cs * (2.0 - p.cs) * p.mueff).sqrt() / self.sigma;
        for k in 0..n {
            self.ps[k] = (1.0 - p.cs) * self.ps[k] + f * z[k];
        }
        let ps2: f64 = self.ps.iter().map(|v| v * v).sum();
        let gens = self.current_eval as f64 / self.batch as f64;
        let left = ps2 / n as f64 / (1.0 - (1.0 - p.cs).powf(2.0 * gens));
        let right = 2.0 + 4.0 / (n as f64 + 1.0);
        let hsig = if left < right { 1.0 } else { 0.0 };
        let g = hsig
            * (p.cc * (2.0 - p.cc) * p.mueff).sqrt()
            * match self.variant {
                EsVariant::Pyribs => 1.0,
                EsVariant::Tutorial => 1.0 / self.sigma,
            };
        let c1_rank_one = match self.variant {
            EsVariant::Pyribs => p.c1 * p.c1,
            EsVariant::Tutorial => p.c1,
        };
        for k in 0..n {
            self.pc[k] = (1.0 - p.cc) * self.pc[k] + g * y[k];
        }
        let c1a = p.c1 * (1.0 - (1.0 - hsig * hsig) * p.cc * (2.0 - p.cc));
        let sw: f64 = p.weights.iter().sum();
        let decay = 1.0 - c1a - p.cmu * sw;
        let s2 = self.sigma * self.sigma;
        let ys: Vec<Vec<f64>> = parents
            .iter()
            .map(|x| x.iter().zip(&old_mean).map(|(a, b)| a - b).collect())
            .collect();
        for i in 0..n {
            for j in i..n {
                let mut rmu = 0.0;
                for (w, yv) in p.weights.iter().zip(&ys) {
                    rmu += w * yv[i] * yv[j];
                }
                let v = decay * self.c[i * n + j]
                    + c1_rank_one * self.pc[i] * self.pc[j]
                    + p.cmu * rmu / s2;
                self.c[i * n + j] = v;
                self.c[j * n + i] = v;
            }
        }
        let cn = p.cs / damps;
        self.sigma *= (cn * (ps2 / n as f64 - 1.0) / 2.0).min(1.0).exp();
    }

    /// pyribs `check_stop` on the ranking values in ranked order.
    fn check_stop(&self, ranked_values: &[(f64, f64)]) -> bool {
        let mx = self.eig.iter().cloned().fold(f64::MIN, f64::max);
        let mn = self.eig.iter().cloned().fold(f64::MAX, f64::min);
        if mx / mn > 1e14 {
            return true;
        }
        if self.sigma * mx.sqrt() < 1e-11 {
            return true;
        }
        if ranked_values.len() >= 2 {
            let a = ranked_values[0];
            let b = ranked_values[ranked_values.len() - 1];
            if ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt() < 1e-12 {
                return true;
            }
        }
        false
    }
}

/// CMA-ME: CMA-ES emitters with improvement ranking feeding a [`GridArchive`].
#[derive(Debug, Clone)]
pub struct CmaMe {
    cfg: CmaMeConfig,
    archive: GridArchive,
    emitters: Vec<EmitterEs>,
    rng: Rng,
    pending: Option<Vec<Vec<f64>>>,
    evaluations: u64,
    best: Option<(Vec<f64>, f64)>,
}

impl CmaMe {
    /// A new run on `archive`, seeded by `seed`.
    pub fn new(cfg: CmaMeConfig, archive: GridArchive, seed: u64) -> Result<Self, OptimError> {
        cfg.validate()?;
        let n = cfg.x0.len();
        let archive = match archive.genome_len() {
            Some(m) if m != n => {
                return Err(OptimError::InvalidConfig {
                    field: "archive",
                    reason: format!("archive holds genomes of length {m}, x0 has {n} genes"),
                })
            }
            Some(_) => archive,
            None => archive.with_genome_len(n)?,
        };
        let emitters = (0..cfg.emitters)
            .map(|_| EmitterEs::new(cfg.es_variant, n, cfg.batch_size, cfg.sigma0, &cfg.x0))
            .collect();
        let best = archive.best().map(|e| (e.genome.clone(), e.fitness));
        Ok(CmaMe {
            cfg,
            archive,
            emitters,
            rng: Rng::new(seed),
            pending: None,
            evaluations: 0,
            best,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &CmaMeConfig {
        &self.cfg
    }
    /// Restarts per emitter so far.
    pub fn restarts(&self) -> Vec<u64> {
        self.emitters.iter().map(|e| e.restarts).collect()
    }
    /// Consume the optimiser and return its archive.
    pub fn into_archive(self) -> GridArchive {
        self.archive
    }
}

impl Optimizer for CmaMe {
    fn ask(&mut self) -> Result<Vec<Vec<f64>>, OptimError> {
        if let Some(p) = &self.pending {
            return Ok(p.clone());
        }
        if self.is_done() {
            return Err(OptimError::Done);
        }
        let mut all = Vec::with_capacity(self.cfg.batch_size * self.cfg.emitters);
        let bounds = self.cfg.bounds.as_deref();
        for e in self.emitters.iter_mut() {
            all.extend(e.ask(&mut self.rng, bounds));
        }
        self.pending = Some(all.clone());
        Ok(all)
    }

    fn tell(&mut self, results: &[Evaluated]) -> Result<(), OptimError> {
        let pending = self.pending.as_ref().ok_or(OptimError::TellWithoutAsk)?;
        validate_results(results, pending.len(), Some(self.archive.descriptor_len()))?;
        // status / value against the archive before the batch (pyribs batch add)
        let mut status: Vec<f64> = Vec::with_capacity(results.len());
        let mut value: Vec<f64> = Vec::with_capacity(results.len());
        for r in results {
            let cell = self.archive.cell_of(&r.descriptor)?;
            match self.archive.get(cell) {
                None => {
                    status.push(2.0);
                    value.push(r.fitness);
                }
                Some(e) => {
                    status.push(if r.fitness > e.fitness { 1.0 } else { 0.0 });
                    value.push(r.fitness - e.fitness);
                }
            }
        }
        // Check the whole batch against the archive before changing anything (without bounds a
        // diverged emitter can sample ±∞): a typed error, the state unchanged, and every `add`
        // below succeeds.
        for (x, r) in pending.iter().zip(results) {
            self.archive.check(x, r.fitness, &r.descriptor)?;
        }
        let Some(xs) = self.pending.take() else {
            return Err(OptimError::TellWithoutAsk);
        };
        for (x, r) in xs.iter().zip(results) {
            self.evaluations += 1;
            let out = self
                .archive
                .add(x, r.fitness, &r.descriptor, self.evaluations)?;
            debug_assert!(
                !matches!(out, AddOutcome::Duplicate { .. }) || self.archive.rejects_duplicates()
            );
            if self.best.as_ref().is_none_or(|(_, f)| r.fitness > *f) {
                self.best = Some((x.clone(), r.fitness));
            }
        }
        let bs = self.cfg.batch_size;
        for (k, em) in self.emitters.iter_mut().enumerate() {
            let range = k * bs..(k + 1) * bs;
            let st = &status[range.clone()];
            let va = &value[range.clone()];
            let mut order: Vec<usize> = (0..bs).collect();
            match self.cfg.ranker {
                Ranker::TwoStageImprovement => {
                    order.sort_by(|&a, &b| st[b].total_cmp(&st[a]).then(va[b].total_cmp(&va[a])))
                }
                Ranker::Improvement => order.sort_by(|&a, &b| va[b].total_cmp(&va[a])),
            }
            let new_sols = st.iter().filter(|&&s| s > 0.0).count();
            let num_parents = match self.cfg.selection {
                Selection::Filter => new_sols,
                Selection::Mu => bs / 2,
            };
            em.itrs += 1;
            em.tell(&xs[range], &order, num_parents);
            let ranked: Vec<(f64, f64)> = match self.cfg.ranker {
                Ranker::TwoStageImprovement => order.iter().map(|&i| (st[i], va[i])).collect(),
                Ranker::Improvement => order.iter().map(|&i| (0.0, va[i])).collect(),
            };
            let rule = match self.cfg.restart {
                RestartRule::NoImprovement => new_sols == 0,
                RestartRule::Basic => false,
                RestartRule::Every(k) => em.itrs % k == 0,
            };
            if em.check_stop(&ranked) || rule {
                let x0 = if self.archive.is_empty() {
                    self.cfg.x0.clone()
                } else {
                    let i = self.rng.below(self.archive.len());
                    self.archive.elite_at(i).expect("i < len").genome.clone()
                };
                em.reset(&x0);
                em.restarts += 1;
            }
        }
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
