//! CMA-ES with ask/tell (Hansen's tutorial, arXiv:1604.00772, with pycma 4.x defaults).
//!
//! * Strategy parameters: [`StrategyParams::default_for`] reproduces pycma's `es.sp` /
//!   `es.adapt_sigma` values (log weights with active negative weights finalised as in pycma's
//!   `RecombinationWeights`, `c1`, `cmu` with pycma's rank-μ offset 0.25, `cs` capped at 1/2,
//!   pycma's `damps` with its mueff attenuation), equal to the tabulated values to 1e-12.
//! * Update: weighted recombination, CSA with pycma's `hsig`, rank-one + active rank-μ
//!   covariance update (negative weights rescaled by `n / ‖C^{-1/2} y‖²`), step-size change
//!   `exp(clip(cs/damps·(‖pσ‖/χₙ − 1), ±1))`, lazy eigendecomposition (every
//!   `0.5·λ/((c1+cμ)·n)` evaluations, as pycma / the tutorial).
//! * Box bounds ([`BoundaryHandling`]): by default **resampling** — a candidate outside the box is
//!   redrawn up to `max_tries` times (pyribs / `cmaes` style), then clipped. The point handed out
//!   is the one used in the update (`y = (x − m)/σ`), so a clipped point is accounted for
//!   exactly. `Clip` clips every sample at once (a repair).
//! * Termination ([`Termination`]): pycma's tolfun, tolfunhist, tolx, tolupsigma,
//!   tolconditioncov, noeffectaxis, noeffectcoord, tolstagnation, maxiter, tolflatfitness, plus
//!   max evaluations and an optional target. IPOP (Auger & Hansen 2005): on a restartable stop,
//!   restart from `x0, σ0` with λ multiplied by `ipop_factor` (2), up to `ipop_restarts` times.
//! * [`Direction::Maximize`] negates fitness internally; everything reported (best, history)
//!   is in the caller's sense.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

use crate::archive::GridArchive;
use crate::linalg::{sym_eigen, sym_eigen_warm};
use crate::optimizer::{
    validate_box, validate_results, Evaluated, OptimError, Optimizer, MAX_BATCH,
};
use crate::rng::Rng;

/// Whether smaller or greater fitness is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Direction {
    /// Minimise (pycma's convention).
    #[default]
    Minimize,
    /// Maximise (the experiment maximises speed).
    Maximize,
}

impl Direction {
    #[inline]
    fn internal(self, f: f64) -> f64 {
        match self {
            Direction::Minimize => f,
            Direction::Maximize => -f,
        }
    }
}

/// How samples are kept inside the box bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum BoundaryHandling {
    /// Redraw an infeasible sample up to `max_tries` times, then clip (pyribs, `cmaes`).
    Resample {
        /// Redraws before clipping (100 as in `cmaes`).
        max_tries: usize,
    },
    /// Clip every sample into the box (repair); the update uses the clipped point.
    Clip,
}

impl Default for BoundaryHandling {
    fn default() -> Self {
        BoundaryHandling::Resample { max_tries: 100 }
    }
}

/// Termination criteria (pycma's defaults; `0`/`None`/`false` disables one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Termination {
    /// Stop when the range of the current and recent best fitnesses is below this (1e-11).
    pub tol_fun: f64,
    /// Stop when the range of the recent best fitnesses is below this (1e-12).
    pub tol_fun_hist: f64,
    /// Stop when `σ·max(|pcᵢ|, √Cᵢᵢ) < tol_x` for all i (1e-11).
    pub tol_x: f64,
    /// Stop when `σ/σ0 > tol_up_sigma·√max eig(C)` (1e20).
    pub tol_up_sigma: f64,
    /// Stop when the condition number of C exceeds this (1e14).
    pub tol_condition: f64,
    /// pycma's tolstagnation (`100 + 100·n^1.5/λ` generations without median improvement).
    pub stagnation: bool,
    /// pycma's noeffectaxis / noeffectcoord (a step of 0.1σ along an axis does not move m).
    pub no_effect: bool,
    /// Stop after this many consecutive generations with flat fitness (pycma tolflatfitness 1).
    pub flat_fitness: u32,
    /// Generations per (re)start; `None` = pycma's `100 + 150(n+3)²/√λ`.
    pub max_iterations: Option<u64>,
    /// Stop (no restart) once the best fitness reaches this value, in the caller's sense.
    pub target: Option<f64>,
}

impl Termination {
    /// Every criterion off: the run ends only when the evaluation budget is spent (or a target
    /// is reached). This is how the reference scripts ran the paper's CMA-ES baseline (they
    /// ignore `es.stop()`); pycma's flat-fitness σ increase still applies.
    pub fn budget_only() -> Self {
        Termination {
            tol_fun: 0.0,
            tol_fun_hist: 0.0,
            tol_x: 0.0,
            tol_up_sigma: f64::INFINITY,
            tol_condition: 0.0,
            stagnation: false,
            no_effect: false,
            flat_fitness: 0,
            max_iterations: Some(u64::MAX),
            target: None,
        }
    }
}

impl Default for Termination {
    fn default() -> Self {
        Termination {
            tol_fun: 1e-11,
            tol_fun_hist: 1e-12,
            tol_x: 1e-11,
            tol_up_sigma: 1e20,
            tol_condition: 1e14,
            stagnation: true,
            no_effect: true,
            flat_fitness: 1,
            max_iterations: None,
            target: None,
        }
    }
}

/// Why a (re)start of CMA-ES stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// Evaluation budget spent (never restarted).
    MaxEvaluations,
    /// Target reached (never restarted).
    Target,
    /// tolfun.
    TolFun,
    /// tolfunhist.
    TolFunHist,
    /// tolx.
    TolX,
    /// tolupsigma.
    TolUpSigma,
    /// Condition number of C.
    ConditionCov,
    /// No effect of a step along an axis or a coordinate.
    NoEffect,
    /// tolstagnation.
    Stagnation,
    /// Generation limit of a (re)start.
    MaxIterations,
    /// Flat fitness.
    FlatFitness,
}

/// Default strategy parameters of CMA-ES for dimension `n` and population `λ` (pycma 4.x).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StrategyParams {
    /// Dimension.
    pub n: usize,
    /// Population size λ.
    pub lambda: usize,
    /// Number of positive weights μ.
    pub mu: usize,
    /// All λ recombination weights: μ positive (sum 1), then zero/negative (active CMA).
    pub weights: Vec<f64>,
    /// Variance-effective selection mass `1/Σ wᵢ²` over the positive weights.
    pub mueff: f64,
    /// Learning rate of the conjugate evolution path: `min(1/2, (μeff+2)/(n+μeff+3))`.
    pub cs: f64,
    /// Step-size damping (pycma `compute_damps`).
    pub damps: f64,
    /// Learning rate of the rank-one path: `(4+μeff/n)/(n+4+2μeff/n)`.
    pub cc: f64,
    /// Rank-one learning rate `2·min(1,λ/6)/((n+1.3)²+μeff)`.
    pub c1: f64,
    /// Rank-μ learning rate `min(1−c1, 2(0.25+μeff+1/μeff−2)/((n+2)²+μeff))`.
    pub cmu: f64,
    /// `E‖N(0,I)‖ ≈ √n(1 − 1/(4n) + 1/(21n²))`.
    pub chi_n: f64,
}

impl StrategyParams {
    /// pycma's default population size `4 + ⌊3 ln n⌋`.
    pub fn default_lambda(n: usize) -> usize {
        4 + (3.0 * (n as f64).ln()).floor() as usize
    }

    /// The defaults for `n ≥ 1`, `λ ≥ 2` (pycma 4.x, no mirrored sampling).
    pub fn default_for(n: usize, lambda: usize) -> StrategyParams {
        let nf = n as f64;
        let lam = lambda as f64;
        // raw log weights, pycma RecombinationWeights
        let mut w: Vec<f64> = (1..=lambda)
            .map(|i| ((lam + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let mu = w.iter().filter(|&&x| x > 0.0).count();
        let spos: f64 = w[..mu].iter().sum();
        w.iter_mut().for_each(|x| *x /= spos);
        let mueff = 1.0 / w[..mu].iter().map(|x| x * x).sum::<f64>();
        let sneg: f64 = w[mu..].iter().sum();
        if sneg != 0.0 {
            w[mu..].iter_mut().for_each(|x| *x /= -sneg);
        }
        let c1 = 2.0 * (lam / 6.0).min(1.0) / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(
            2.0 * (0.25 + mueff + 1.0 / mueff - 2.0) / ((nf + 2.0).powi(2) + 2.0 * mueff / 2.0),
        );
        // finalize_negative_weights(n, c1, cmu)
        if *w.last().unwrap() < 0.0 {
            let set_sum = |w: &mut [f64], value: f64| {
                let s: f64 = w[mu..].iter().sum();
                let factor = (value / s).abs();
                w[mu..].iter_mut().for_each(|x| *x *= factor);
            };
            let limit_sum = |w: &mut [f64], value: f64| {
                let s: f64 = w[mu..].iter().sum();
                if s >= -value {
                    return;
                }
                let factor = (value / s).abs();
                if factor < 1.0 {
                    w[mu..].iter_mut().for_each(|x| *x *= factor);
                }
            };
            if cmu > 0.0 {
                set_sum(&mut w, 1.0 + c1 / cmu);
                limit_sum(&mut w, (1.0 - c1 - cmu) / cmu / nf);
            }
            let sn: f64 = w[mu..].iter().sum();
            let sn2: f64 = w[mu..].iter().map(|x| x * x).sum();
            let mueffminus = if sn == 0.0 { 0.0 } else { sn * sn / sn2 };
            limit_sum(&mut w, 1.0 + 2.0 * mueffminus / (mueff + 2.0));
        }
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = 0.5f64.min((mueff + 2.0) / (nf + (mueff + 3.0)));
        let damp_in_eff = 1.0f64.max(3.0 * (1.0 - 0.5f64.powf(nf / 9.0)));
        let lam_mirr = 0.0;
        let damps = 0.5
            + ((lam_mirr / (0.159 * lam) - 1.0f64).powi(2)).min(1.0) / 2.0
            + 2.0 * (damp_in_eff * ((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0)
            + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        StrategyParams {
            n,
            lambda,
            mu,
            weights: w,
            mueff,
            cs,
            damps,
            cc,
            c1,
            cmu,
            chi_n,
        }
    }
}

/// Configuration of [`CmaEs`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CmaEsConfig {
    /// Dimension.
    pub n: usize,
    /// Population size λ; `None` = `4 + ⌊3 ln n⌋` (the paper uses 20).
    pub lambda: Option<usize>,
    /// Initial mean.
    pub x0: Vec<f64>,
    /// Initial step size.
    pub sigma0: f64,
    /// Optional box `(lo, hi)` per coordinate.
    pub bounds: Option<Vec<(f64, f64)>>,
    /// How the box is enforced.
    pub boundary: BoundaryHandling,
    /// Total evaluation budget over all restarts (whole generations are asked, so the last one
    /// may overrun it by less than λ, as pycma's `maxfevals`).
    pub max_evaluations: u64,
    /// Minimise or maximise.
    pub direction: Direction,
    /// Number of IPOP restarts (0 = none).
    pub ipop_restarts: usize,
    /// Population growth factor per restart (2).
    pub ipop_factor: f64,
    /// Termination criteria.
    pub termination: Termination,
}

impl CmaEsConfig {
    /// A config with pycma defaults: given `x0` and `sigma0`, default λ, no bounds, minimise.
    pub fn new(x0: Vec<f64>, sigma0: f64, max_evaluations: u64) -> Self {
        CmaEsConfig {
            n: x0.len(),
            lambda: None,
            x0,
            sigma0,
            bounds: None,
            boundary: BoundaryHandling::default(),
            max_evaluations,
            direction: Direction::Minimize,
            ipop_restarts: 0,
            ipop_factor: 2.0,
            termination: Termination::default(),
        }
    }

    /// The paper's baseline (run_cma_arm.py): maximise over `[0,1]ⁿ`, `x0 = 0.5·1`, `σ0 = 0.25`,
    /// λ = 20, 2000 evaluations, no restarts, no early termination
    /// ([`Termination::budget_only`]).
    pub fn paper(n: usize) -> Self {
        CmaEsConfig {
            lambda: Some(20),
            termination: Termination::budget_only(),
            bounds: Some(vec![(0.0, 1.0); n]),
            direction: Direction::Maximize,
            ..CmaEsConfig::new(vec![0.5; n], 0.25, 2000)
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), OptimError> {
        let bad =
            |field: &'static str, reason: String| Err(OptimError::InvalidConfig { field, reason });
        if self.n == 0 {
            return bad("n", "must be > 0".into());
        }
        if self.x0.len() != self.n {
            return bad("x0", format!("length {} but n = {}", self.x0.len(), self.n));
        }
        if self.x0.iter().any(|x| !x.is_finite()) {
            return bad("x0", "must be finite".into());
        }
        if !(self.sigma0.is_finite() && self.sigma0 > 0.0) {
            return bad(
                "sigma0",
                format!("must be finite and > 0, got {}", self.sigma0),
            );
        }
        if let Some(l) = self.lambda {
            if !(2..=MAX_BATCH).contains(&l) {
                return bad("lambda", format!("must be in 2..={MAX_BATCH}, got {l}"));
            }
        }
        if self.max_evaluations == 0 {
            return bad("max_evaluations", "must be > 0".into());
        }
        if !(self.ipop_factor.is_finite() && (1.0..=100.0).contains(&self.ipop_factor)) {
            return bad(
                "ipop_factor",
                format!("must be in [1, 100], got {}", self.ipop_factor),
            );
        }
        if let Some(b) = &self.bounds {
            validate_box("bounds", b, self.n)?;
        }
        if let BoundaryHandling::Resample { max_tries } = self.boundary {
            if max_tries > 1_000_000 {
                return bad("boundary.max_tries", "must be <= 1e6".into());
            }
        }
        Ok(())
    }
}

/// The state of one CMA-ES (re)start.
#[derive(Debug, Clone)]
struct State {
    p: StrategyParams,
    mean: Vec<f64>,
    sigma: f64,
    c: Vec<f64>,
    b: Vec<f64>,
    d: Vec<f64>,
    inv_sqrt: Vec<f64>,
    pc: Vec<f64>,
    ps: Vec<f64>,
    generation: u64,
    evals: u64,
    evals_at_eigen: u64,
    lazy_gap: f64,
    best_hist: VecDeque<f64>,
    hist_len: usize,
    stag_best: Vec<f64>,
    stag_median: Vec<f64>,
    flat_count: u32,
    eigen_count: u64,
}

impl State {
    fn new(n: usize, lambda: usize, x0: &[f64], sigma0: f64) -> State {
        let p = StrategyParams::default_for(n, lambda);
        let mut id = vec![0.0; n * n];
        for i in 0..n {
            id[i * n + i] = 1.0;
        }
        let lazy_gap = 0.5 * lambda as f64 / ((p.c1 + p.cmu) * n as f64);
        let hist_len = 10 + (30.0 * n as f64 / lambda as f64).ceil() as usize;
        State {
            p,
            mean: x0.to_vec(),
            sigma: sigma0,
            c: id.clone(),
            b: id.clone(),
            d: vec![1.0; n],
            inv_sqrt: id,
            pc: vec![0.0; n],
            ps: vec![0.0; n],
            generation: 0,
            evals: 0,
            evals_at_eigen: 0,
            lazy_gap,
            best_hist: VecDeque::new(),
            hist_len,
            stag_best: Vec::new(),
            stag_median: Vec::new(),
            flat_count: 0,
            eigen_count: 0,
        }
    }

    fn update_eigen(&mut self) {
        let n = self.p.n;
        // warm start from the previous basis; a cold decomposition every 64th time keeps the
        // basis orthonormal to machine precision
        self.eigen_count += 1;
        let (eig, b) = if self.eigen_count & 63 == 0 {
            sym_eigen(&self.c, n)
        } else {
            sym_eigen_warm(&self.c, n, &self.b)
        };
        self.d = eig.iter().map(|&e| e.max(1e-300).sqrt()).collect();
        self.b = b;
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for k in 0..n {
                    s += self.b[i * n + k] * self.b[j * n + k] / self.d[k];
                }
                self.inv_sqrt[i * n + j] = s;
            }
        }
        self.evals_at_eigen = self.evals;
        // σ and the scale of C are redundant. Long flat-fitness phases (σ boosted, C shrinking)
        // can drift them apart until σ overflows; move the scale back into σ (this does not
        // change the sampling distribution N(m, σ²C)).
        let s = self.d.iter().cloned().fold(0.0, f64::max);
        if s > 1e8 || (s < 1e-8 && s > 0.0) {
            self.sigma *= s;
            self.c.iter_mut().for_each(|v| *v /= s * s);
            self.d.iter_mut().for_each(|v| *v /= s);
            self.inv_sqrt.iter_mut().for_each(|v| *v *= s);
            self.pc.iter_mut().for_each(|v| *v /= s);
        }
    }

    fn inv_sqrt_times(&self, y: &[f64], out: &mut [f64]) {
        let n = self.p.n;
        for i in 0..n {
            let row = &self.inv_sqrt[i * n..(i + 1) * n];
            out[i] = row.iter().zip(y).map(|(a, b)| a * b).sum();
        }
    }
}

/// CMA-ES (Hansen) with ask/tell, box bounds, pycma termination and optional IPOP restarts.
#[derive(Debug, Clone)]
pub struct CmaEs {
    cfg: CmaEsConfig,
    lambda0: usize,
    st: State,
    rng: Rng,
    pending: Option<Vec<Vec<f64>>>,
    evaluations: u64,
    restarts: usize,
    best: Option<(Vec<f64>, f64)>,
    last_stop: Option<StopReason>,
    done: bool,
    archive: Option<GridArchive>,
}

impl CmaEs {
    /// A new run seeded by `seed`.
    pub fn new(cfg: CmaEsConfig, seed: u64) -> Result<Self, OptimError> {
        cfg.validate()?;
        let lambda0 = cfg
            .lambda
            .unwrap_or_else(|| StrategyParams::default_lambda(cfg.n));
        let st = State::new(cfg.n, lambda0, &cfg.x0, cfg.sigma0);
        Ok(CmaEs {
            cfg,
            lambda0,
            st,
            rng: Rng::new(seed),
            pending: None,
            evaluations: 0,
            restarts: 0,
            best: None,
            last_stop: None,
            done: false,
            archive: None,
        })
    }

    /// Attach a grid archive: every told result is also inserted (the paper's CMA-ES baseline
    /// is scored this way). `tell()` then also checks descriptor lengths. Fitness is inserted
    /// in the caller's sense (the archive maximises), so use this with
    /// [`Direction::Maximize`].
    pub fn with_archive(mut self, archive: GridArchive) -> Result<Self, OptimError> {
        match archive.genome_len() {
            Some(m) if m != self.cfg.n => Err(OptimError::InvalidConfig {
                field: "archive",
                reason: format!("archive genomes have length {m}, n = {}", self.cfg.n),
            }),
            _ => {
                self.archive = Some(archive.with_genome_len(self.cfg.n)?);
                Ok(self)
            }
        }
    }

    /// The configuration.
    pub fn config(&self) -> &CmaEsConfig {
        &self.cfg
    }
    /// The strategy parameters of the current (re)start.
    pub fn params(&self) -> &StrategyParams {
        &self.st.p
    }
    /// Current population size.
    pub fn lambda(&self) -> usize {
        self.st.p.lambda
    }
    /// Initial population size.
    pub fn lambda0(&self) -> usize {
        self.lambda0
    }
    /// Current mean.
    pub fn mean(&self) -> &[f64] {
        &self.st.mean
    }
    /// Current step size σ.
    pub fn sigma(&self) -> f64 {
        self.st.sigma
    }
    /// Current covariance matrix C of the current (re)start, `n × n` row-major (read-only; the
    /// sampling distribution is N(mean, σ² C)).
    pub fn covariance(&self) -> &[f64] {
        &self.st.c
    }
    /// Generations of the current (re)start.
    pub fn generation(&self) -> u64 {
        self.st.generation
    }
    /// IPOP restarts done so far.
    pub fn restarts(&self) -> usize {
        self.restarts
    }
    /// The last stop criterion that fired (also the one that triggered the last restart).
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.last_stop
    }
    /// Condition number of C (from the last eigendecomposition).
    pub fn condition_number(&self) -> f64 {
        let mx = self.st.d.iter().cloned().fold(f64::MIN, f64::max);
        let mn = self.st.d.iter().cloned().fold(f64::MAX, f64::min);
        (mx / mn).powi(2)
    }

    fn in_box(&self, x: &[f64]) -> bool {
        match &self.cfg.bounds {
            None => true,
            Some(b) => x.iter().zip(b).all(|(&v, &(lo, hi))| v >= lo && v <= hi),
        }
    }

    fn sample_one(&mut self) -> Vec<f64> {
        let n = self.cfg.n;
        let mut z = vec![0.0; n];
        let mut x = vec![0.0; n];
        let tries = match (&self.cfg.bounds, self.cfg.boundary) {
            (Some(_), BoundaryHandling::Resample { max_tries }) => max_tries + 1,
            _ => 1,
        };
        for _ in 0..tries {
            for (zi, di) in z.iter_mut().zip(&self.st.d) {
                *zi = di * self.rng.normal();
            }
            for i in 0..n {
                let row = &self.st.b[i * n..(i + 1) * n];
                let y: f64 = row.iter().zip(&z).map(|(a, b)| a * b).sum();
                x[i] = self.st.mean[i] + self.st.sigma * y;
            }
            if self.in_box(&x) {
                return x;
            }
        }
        if let Some(b) = &self.cfg.bounds {
            for (v, &(lo, hi)) in x.iter_mut().zip(b) {
                *v = v.clamp(lo, hi);
            }
        }
        x
    }

    fn restart_or_finish(&mut self, reason: StopReason) {
        self.last_stop = Some(reason);
        let restartable = !matches!(reason, StopReason::MaxEvaluations | StopReason::Target);
        if restartable && self.restarts < self.cfg.ipop_restarts {
            self.restarts += 1;
            // population capped at MAX_BATCH so that IPOP can never allocate without bound
            let lam = ((self.st.p.lambda as f64) * self.cfg.ipop_factor).round() as usize;
            self.st = State::new(
                self.cfg.n,
                lam.clamp(2, MAX_BATCH),
                &self.cfg.x0,
                self.cfg.sigma0,
            );
        } else {
            self.done = true;
        }
    }

    /// Evaluate the stop criteria after a generation; `fs` sorted ascending (internal sense).
    fn check_stop(&mut self, fs: &[f64]) -> Option<StopReason> {
        let t = self.cfg.termination;
        let st = &self.st;
        let n = self.cfg.n;
        if self.evaluations >= self.cfg.max_evaluations {
            return Some(StopReason::MaxEvaluations);
        }
        if let (Some(target), Some((_, bf))) = (t.target, &self.best) {
            let reached = match self.cfg.direction {
                Direction::Minimize => *bf <= target,
                Direction::Maximize => *bf >= target,
            };
            if reached {
                return Some(StopReason::Target);
            }
        }
        let hist_full = st.best_hist.len() >= st.hist_len;
        let (hmin, hmax) = st
            .best_hist
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        if st.generation > 1
            && t.tol_fun > 0.0
            && fs[fs.len() - 1] - fs[0] < t.tol_fun
            && hmax - hmin < t.tol_fun
        {
            return Some(StopReason::TolFun);
        }
        if hist_full && t.tol_fun_hist > 0.0 && hmax - hmin < t.tol_fun_hist {
            return Some(StopReason::TolFunHist);
        }
        if t.tol_x > 0.0
            && (0..n).all(|i| st.sigma * st.pc[i].abs().max(st.c[i * n + i].sqrt()) < t.tol_x)
        {
            return Some(StopReason::TolX);
        }
        let dmax = st.d.iter().cloned().fold(0.0, f64::max);
        let dmin = st.d.iter().cloned().fold(f64::MAX, f64::min);
        if st.sigma / self.cfg.sigma0 > t.tol_up_sigma * dmax {
            return Some(StopReason::TolUpSigma);
        }
        if t.tol_condition > 0.0 && (dmax / dmin).powi(2) > t.tol_condition {
            return Some(StopReason::ConditionCov);
        }
        if t.no_effect {
            let i = (st.generation as usize) % n;
            let axis_no_effect = (0..n).all(|k| {
                let m = st.mean[k];
                m == m + 0.1 * st.sigma * st.d[i] * st.b[k * n + i]
            });
            let coord_no_effect = (0..n).any(|k| {
                let m = st.mean[k];
                m == m + 0.2 * st.sigma * st.c[k * n + k].sqrt()
            });
            if axis_no_effect || coord_no_effect {
                return Some(StopReason::NoEffect);
            }
        }
        if t.flat_fitness > 0 && st.flat_count > t.flat_fitness {
            return Some(StopReason::FlatFitness);
        }
        if t.stagnation {
            let lim = (100.0 + 100.0 * (n as f64).powf(1.5) / st.p.lambda as f64) as usize;
            let len = st.stag_best.len();
            if len > lim {
                let k = (len / 5).max(20).min(len / 2);
                let med = |v: &[f64]| {
                    let mut s = v.to_vec();
                    s.sort_by(|a, b| a.total_cmp(b));
                    s[s.len() / 2]
                };
                let old_b = med(&st.stag_best[len - lim..len - lim + k]);
                let new_b = med(&st.stag_best[len - k..]);
                let old_m = med(&st.stag_median[len - lim..len - lim + k]);
                let new_m = med(&st.stag_median[len - k..]);
                if new_b >= old_b && new_m >= old_m {
                    return Some(StopReason::Stagnation);
                }
            }
        }
        let max_iter = t.max_iterations.unwrap_or_else(|| {
            (100.0 + 150.0 * ((n + 3) as f64).powi(2) / (st.p.lambda as f64).sqrt()) as u64
        });
        if st.generation >= max_iter {
            return Some(StopReason::MaxIterations);
        }
        None
    }
}

impl Optimizer for CmaEs {
    fn ask(&mut self) -> Result<Vec<Vec<f64>>, OptimError> {
        if let Some(p) = &self.pending {
            return Ok(p.clone());
        }
        if self.is_done() {
            return Err(OptimError::Done);
        }
        let xs: Vec<Vec<f64>> = (0..self.st.p.lambda).map(|_| self.sample_one()).collect();
        self.pending = Some(xs.clone());
        Ok(xs)
    }

    fn tell(&mut self, results: &[Evaluated]) -> Result<(), OptimError> {
        let pending = self.pending.as_ref().ok_or(OptimError::TellWithoutAsk)?;
        let desc_len = self.archive.as_ref().map(|a| a.descriptor_len());
        validate_results(results, pending.len(), desc_len)?;
        // Check the whole batch against the attached archive before changing anything (without
        // bounds a diverged distribution can sample ±∞): a typed error, the state unchanged, and
        // every `add` below succeeds.
        if let Some(a) = &self.archive {
            for (x, r) in pending.iter().zip(results) {
                a.check(x, r.fitness, &r.descriptor)?;
            }
        }
        let Some(xs) = self.pending.take() else {
            return Err(OptimError::TellWithoutAsk);
        };
        let n = self.cfg.n;
        let lambda = xs.len();
        // archive and best-so-far (caller's sense)
        for (i, (x, r)) in xs.iter().zip(results).enumerate() {
            if let Some(a) = self.archive.as_mut() {
                a.add(x, r.fitness, &r.descriptor, self.evaluations + i as u64 + 1)?;
            }
            let better = match &self.best {
                None => true,
                Some((_, bf)) => match self.cfg.direction {
                    Direction::Minimize => r.fitness < *bf,
                    Direction::Maximize => r.fitness > *bf,
                },
            };
            if better {
                self.best = Some((x.clone(), r.fitness));
            }
        }
        self.evaluations += lambda as u64;
        let dir = self.cfg.direction;
        let f: Vec<f64> = results.iter().map(|r| dir.internal(r.fitness)).collect();
        let mut idx: Vec<usize> = (0..lambda).collect();
        idx.sort_by(|&a, &b| f[a].total_cmp(&f[b]));
        let fs: Vec<f64> = idx.iter().map(|&i| f[i]).collect();

        let st = &mut self.st;
        let p = st.p.clone();
        st.generation += 1;
        st.evals += lambda as u64;
        let sigma = st.sigma;
        // y_i = (x_i - m)/sigma in ranked order
        let ys: Vec<Vec<f64>> = idx
            .iter()
            .map(|&i| {
                xs[i]
                    .iter()
                    .zip(&st.mean)
                    .map(|(x, m)| (x - m) / sigma)
                    .collect()
            })
            .collect();
        let mut yw = vec![0.0; n];
        for (w, y) in p.weights[..p.mu].iter().zip(&ys) {
            for k in 0..n {
                yw[k] += w * y[k];
            }
        }
        for k in 0..n {
            st.mean[k] += sigma * yw[k];
        }
        let mut zw = vec![0.0; n];
        st.inv_sqrt_times(&yw, &mut zw);
        let csn = (p.cs * (2.0 - p.cs) * p.mueff).sqrt();
        for k in 0..n {
            st.ps[k] = (1.0 - p.cs) * st.ps[k] + csn * zw[k];
        }
        let ps2: f64 = st.ps.iter().map(|v| v * v).sum();
        let hsig =
            ps2 / (1.0 - (1.0 - p.cs).powi(2 * st.generation.min(1 << 30) as i32)) / n as f64 - 1.0
                < 1.0 + 4.0 / (n as f64 + 1.0);
        let hs = if hsig { 1.0 } else { 0.0 };
        let ccn = (p.cc * (2.0 - p.cc) * p.mueff).sqrt();
        for k in 0..n {
            st.pc[k] = (1.0 - p.cc) * st.pc[k] + hs * ccn * yw[k];
        }
        // active weights
        let mut wc = p.weights.clone();
        let mut tmp = vec![0.0; n];
        for (i, w) in wc.iter_mut().enumerate().skip(p.mu) {
            if *w < 0.0 {
                st.inv_sqrt_times(&ys[i], &mut tmp);
                let z2: f64 = tmp.iter().map(|v| v * v).sum();
                *w *= n as f64 / z2.max(1e-300);
            }
        }
        let sum_w: f64 = p.weights.iter().sum();
        let c1a = p.c1 * (1.0 - (1.0 - hs) * p.cc * (2.0 - p.cc));
        let decay = 1.0 - c1a - p.cmu * sum_w;
        for i in 0..n {
            for j in i..n {
                let mut rmu = 0.0;
                for (w, y) in wc.iter().zip(&ys) {
                    if *w != 0.0 {
                        rmu += w * y[i] * y[j];
                    }
                }
                let v = decay * st.c[i * n + j] + p.c1 * st.pc[i] * st.pc[j] + p.cmu * rmu;
                st.c[i * n + j] = v;
                st.c[j * n + i] = v;
            }
        }
        let ps_norm = ps2.sqrt();
        let s = (p.cs / p.damps * (ps_norm / p.chi_n - 1.0)).clamp(-1.0, 1.0);
        st.sigma *= s.exp();
        // flat fitness (pycma): increase sigma
        // (at least the 2nd best: with λ < 4 pycma's index would be 0, i.e. always "flat")
        let kth = ((0.1 + lambda as f64 / 4.0) as usize).clamp(1, lambda - 1);
        if fs[0] == fs[kth] {
            st.sigma *= (0.2 + p.cs / p.damps).exp();
            st.flat_count += 1;
        } else {
            st.flat_count = 0;
        }
        if (st.evals - st.evals_at_eigen) as f64 >= st.lazy_gap {
            st.update_eigen();
        }
        // Numerical safety net (only reachable with the criteria switched off): if the
        // distribution degenerated, start this run afresh from x0, σ0 with the same λ.
        let degenerate = !st.sigma.is_finite()
            || st.sigma <= 0.0
            || st.c.iter().any(|v| !v.is_finite())
            || st.d.iter().any(|&v| !(v.is_finite() && v > 0.0))
            || st.mean.iter().any(|v| !v.is_finite());
        if degenerate {
            let lam = st.p.lambda;
            self.st = State::new(n, lam, &self.cfg.x0, self.cfg.sigma0);
        }
        let st = &mut self.st;
        st.best_hist.push_back(fs[0]);
        while st.best_hist.len() > st.hist_len {
            st.best_hist.pop_front();
        }
        st.stag_best.push(fs[0]);
        st.stag_median.push(fs[lambda / 2]);
        if let Some(reason) = self.check_stop(&fs) {
            self.restart_or_finish(reason);
        }
        Ok(())
    }

    fn evaluations(&self) -> u64 {
        self.evaluations
    }
    fn is_done(&self) -> bool {
        self.done || self.evaluations >= self.cfg.max_evaluations
    }
    fn best(&self) -> Option<(Vec<f64>, f64)> {
        self.best.clone()
    }
    fn archive(&self) -> Option<&GridArchive> {
        self.archive.as_ref()
    }
}
