//! The comparison protocols of OPTIM-REFERENCE (run_cma.py, run_qd.py), shared by the tests,
//! the `reference` example and the benchmarks, so every figure can be re-measured.

use thiserror::Error;

use crate::archive::{ArchiveStats, CellRule, GridArchive};
use crate::benchmarks::{arm, rastrigin, rosenbrock, sphere, ARM_BOUNDS};
use crate::cma_me::{CmaMe, CmaMeConfig};
use crate::cmaes::{CmaEs, CmaEsConfig, Termination};
use crate::map_elites::{MapElites, MapElitesConfig, Variation};
use crate::optimizer::{Evaluated, OptimError, Optimizer};

/// Why a protocol could not run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ProtocolError {
    /// [`cma_protocol`] was given a function name it does not know.
    #[error("unknown benchmark function '{0}' (known: sphere, rosenbrock, rastrigin)")]
    UnknownFunction(String),
    /// [`qd_arm_protocol`] was given no checkpoint (the last one is the budget).
    #[error("at least one checkpoint is needed (the last one is the budget)")]
    NoCheckpoints,
    /// The optimiser rejected the configuration or a batch (e.g. `n = 0`, zero bins).
    #[error(transparent)]
    Optim(#[from] OptimError),
}

/// Outcome of one CMA-ES protocol run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmaRun {
    /// Best f < 1e-8 reached.
    pub success: bool,
    /// Evaluations (whole generations, summed over restarts).
    pub evals: u64,
    /// IPOP restarts used.
    pub restarts: usize,
    /// Best f found.
    pub best: f64,
}

/// run_cma.py: minimise `func` ("sphere", "rosenbrock", "rastrigin") in `n` dimensions from
/// `x0 = 3·1`, `σ0 = 2`, λ0 = `lambda` (None = default), IPOP up to 9 restarts with λ doubled,
/// 2e5 evaluations in total, success when the best f < 1e-8.
///
/// Errors on an unknown `func` ([`ProtocolError::UnknownFunction`]) or a configuration CMA-ES
/// rejects (`n = 0`, `lambda = Some(1)`, …).
pub fn cma_protocol(
    func: &str,
    n: usize,
    lambda: Option<usize>,
    seed: u64,
) -> Result<CmaRun, ProtocolError> {
    let fun: fn(&[f64]) -> f64 = match func {
        "sphere" => sphere,
        "rosenbrock" => rosenbrock,
        "rastrigin" => rastrigin,
        _ => return Err(ProtocolError::UnknownFunction(func.to_string())),
    };
    let cfg = CmaEsConfig {
        lambda,
        ipop_restarts: 9,
        termination: Termination {
            target: Some(1e-8),
            ..Termination::default()
        },
        ..CmaEsConfig::new(vec![3.0; n], 2.0, 200_000)
    };
    let mut es = CmaEs::new(cfg, seed)?;
    while !es.is_done() {
        let xs = es.ask()?;
        let rs: Vec<Evaluated> = xs.iter().map(|x| Evaluated::new(fun(x), vec![])).collect();
        es.tell(&rs)?;
    }
    let best = es.best().map_or(f64::INFINITY, |b| b.1);
    Ok(CmaRun {
        success: best < 1e-8,
        evals: es.evaluations(),
        restarts: es.restarts(),
        best,
    })
}

/// Which QD algorithm [`qd_arm_protocol`] runs (OPTIM-REFERENCE §4.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QdAlgo {
    /// MAP-Elites with qdpy's default variation.
    QdpyMe,
    /// MAP-Elites with pyribs' Gaussian emitter (σ = 0.1).
    GaussianMe,
    /// pyribs-style CMA-ME (x0 = 0.5·1, σ0 = 0.1, 2imp, filter, no_improvement).
    CmaMe,
}

/// run_qd.py on ARM-5: `bins × bins` grid, batch 20, stats at each of `checkpoints`
/// (evaluation counts, ascending; the last is the budget). The archive uses the cell rule of
/// the library being mirrored: qdpy's for [`QdAlgo::QdpyMe`], pyribs' (ε = 1e-6) otherwise.
///
/// Errors on no checkpoints ([`ProtocolError::NoCheckpoints`]) or a grid or budget the
/// optimiser rejects (`bins = 0`, a last checkpoint of 0).
pub fn qd_arm_protocol(
    algo: QdAlgo,
    bins: usize,
    seed: u64,
    checkpoints: &[u64],
) -> Result<Vec<ArchiveStats>, ProtocolError> {
    let n = 5;
    let budget = *checkpoints.last().ok_or(ProtocolError::NoCheckpoints)?;
    let rule = if algo == QdAlgo::QdpyMe {
        CellRule::Qdpy
    } else {
        CellRule::Pyribs
    };
    let archive = GridArchive::new(&[bins, bins], &ARM_BOUNDS, rule).map_err(OptimError::from)?;
    let mut opt: Box<dyn Optimizer> = match algo {
        QdAlgo::QdpyMe | QdAlgo::GaussianMe => {
            let variation = if algo == QdAlgo::QdpyMe {
                Variation::QDPY_DEFAULT
            } else {
                Variation::Gaussian { sigma: 0.1 }
            };
            let cfg = MapElitesConfig {
                bounds: vec![(0.0, 1.0); n],
                batch_size: 20,
                budget,
                variation,
            };
            Box::new(MapElites::new(cfg, archive, seed)?)
        }
        QdAlgo::CmaMe => {
            let cfg = CmaMeConfig::pyribs_default(vec![(0.0, 1.0); n], 0.1, budget);
            Box::new(CmaMe::new(cfg, archive, seed)?)
        }
    };
    let mut out = Vec::new();
    let mut next = 0;
    while !opt.is_done() {
        let xs = opt.ask()?;
        let rs: Vec<Evaluated> = xs
            .iter()
            .map(|x| {
                let (f, d) = arm(x);
                Evaluated::new(f, d.to_vec())
            })
            .collect();
        opt.tell(&rs)?;
        while next < checkpoints.len() && opt.evaluations() >= checkpoints[next] {
            // MapElites and CmaMe always have an archive
            if let Some(a) = opt.archive() {
                out.push(a.stats(0.0));
            }
            next += 1;
        }
    }
    Ok(out)
}

/// Outcome of one run of the paper's CMA-ES baseline on ARM-5 ([`cma_arm_protocol`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CmaArmRun {
    /// Best fitness found.
    pub best: f64,
    /// Evaluations until the best fitness exceeded 0.9999 (whole generations).
    pub evals_to_0_9999: Option<u64>,
    /// Stats of a 10×10 reference grid (floor rule) fed every evaluated point.
    pub grid10: ArchiveStats,
    /// Stats of a 100×100 reference grid (floor rule) fed every evaluated point.
    pub grid100: ArchiveStats,
}

/// run_cma_arm.py: the paper's CMA-ES baseline ([`CmaEsConfig::paper`]: maximise ARM-5 over
/// `[0,1]⁵`, x0 = 0.5·1, σ0 = 0.25, λ = 20, 2000 evaluations, no restarts), every evaluated
/// point also inserted into 10×10 and 100×100 reference grids.
pub fn cma_arm_protocol(seed: u64) -> CmaArmRun {
    let g10 = GridArchive::new(&[10, 10], &ARM_BOUNDS, CellRule::Floor).expect("valid grid");
    let g100 = GridArchive::new(&[100, 100], &ARM_BOUNDS, CellRule::Floor).expect("valid grid");
    let mut es = CmaEs::new(CmaEsConfig::paper(5), seed)
        .expect("valid config")
        .with_archive(g10)
        .expect("valid archive");
    let mut g100 = g100;
    let mut hit = None;
    while !es.is_done() {
        let xs = es.ask().expect("not done");
        let rs: Vec<Evaluated> = xs
            .iter()
            .map(|x| {
                let (f, d) = arm(x);
                Evaluated::new(f, d.to_vec())
            })
            .collect();
        for (k, (x, r)) in xs.iter().zip(&rs).enumerate() {
            g100.add(x, r.fitness, &r.descriptor, es.evaluations() + k as u64 + 1)
                .expect("valid point");
        }
        es.tell(&rs).expect("valid results");
        if hit.is_none() && es.best().is_some_and(|b| b.1 > 0.9999) {
            hit = Some(es.evaluations());
        }
    }
    CmaArmRun {
        best: es.best().map_or(f64::NAN, |b| b.1),
        evals_to_0_9999: hit,
        grid10: es.archive().expect("attached").stats(0.0),
        grid100: g100.stats(0.0),
    }
}
