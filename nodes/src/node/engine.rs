//! The nodes' domain logic without ROS: request validation, evaluation, optimiser set-up and the
//! conversions between sim-core/optim values and `vsr_msgs` messages.

use optim::{
    CellRule, CmaEs, CmaEsConfig, CmaMe, CmaMeConfig, Direction, Evaluated, GridArchive, MapElites,
    MapElitesConfig, Optimizer,
};
use sim_core::{EvalConfig, Evaluation, GeneMapping, Genome, SimError, Terrain};
use vsr_msgs::{ArchiveSummary, Gait};

/// Largest batch one `evaluate` request may carry.
pub const MAX_BATCH: usize = 10_000;
/// Longest episode a request may ask for, simulated seconds.
pub const MAX_EPISODE_S: f64 = 600.0;
/// Largest optimisation budget.
pub const MAX_BUDGET: u32 = 1_000_000;
/// Largest optimiser batch.
pub const MAX_OPT_BATCH: u32 = 10_000;
/// Archive grid of the paper (squish × wobble).
pub const ARCHIVE_SHAPE: [usize; 2] = [10, 10];
/// QD score offset (fitness is |ΔX|/T ≥ 0).
pub const QD_OFFSET: f64 = 0.0;

/// The evaluation settings for an episode of `duration_s` seconds.
pub fn eval_config(duration_s: f64) -> EvalConfig {
    EvalConfig {
        duration_s,
        ..EvalConfig::default()
    }
}

/// Checks an episode length: finite, > 0, at most [`MAX_EPISODE_S`].
pub fn check_duration(d: f64) -> Result<f64, String> {
    if d.is_finite() && d > 0.0 && d <= MAX_EPISODE_S {
        Ok(d)
    } else {
        Err(format!(
            "duration {d} s is not in (0, {MAX_EPISODE_S}] (0 means the node's default)"
        ))
    }
}

/// Parses a terrain name or spec; the error names it.
pub fn parse_terrain(spec: &str) -> Result<Terrain, String> {
    if spec.trim().is_empty() {
        return Err("terrain is empty".into());
    }
    Terrain::parse(spec.trim()).map_err(|e| format!("terrain {spec:?}: {e}"))
}

/// Validates genes for the configured shape; the error names the gait and the gene.
pub fn genome(genes: &[f64], cfg: &EvalConfig, which: usize) -> Result<Genome, String> {
    Genome::new(genes.to_vec(), &cfg.shape).map_err(|e| format!("gait {which}: {e}"))
}

/// The `Gait` message of a genome (genes and the decoded controller parameters).
pub fn gait_msg(g: &Genome, mapping: GeneMapping) -> Gait {
    let gait = sim_core::Gait::from_genome(g, mapping);
    Gait {
        genes: g.genes().to_vec(),
        amplitude: gait.amplitude,
        frequency_hz: gait.frequency_hz,
        phases_rad: gait.phases_rad.clone(),
    }
}

/// The `Evaluation` message of one outcome.
pub fn evaluation_msg(r: &Result<Evaluation, SimError>) -> vsr_msgs::Evaluation {
    match r {
        Ok(e) => vsr_msgs::Evaluation {
            ok: true,
            message: String::new(),
            fitness: e.fitness,
            delta_x: e.delta_x,
            squish: e.squish,
            wobble: e.wobble,
            steps: u32::try_from(e.steps).unwrap_or(u32::MAX),
        },
        Err(e) => vsr_msgs::Evaluation {
            ok: false,
            message: e.to_string(),
            ..Default::default()
        },
    }
}

/// What the optimiser is told for one evaluation: a failed (blown-up) gait scores 0 at the
/// origin of the descriptor space, as in the experiment protocol.
pub fn told(e: &vsr_msgs::Evaluation) -> Evaluated {
    if e.ok && e.fitness.is_finite() && e.squish.is_finite() && e.wobble.is_finite() {
        Evaluated::new(e.fitness, vec![e.squish, e.wobble])
    } else {
        Evaluated::new(0.0, vec![0.0, 0.0])
    }
}

/// A validated batch evaluation request.
pub struct EvalJob {
    /// Terrain.
    pub terrain: Terrain,
    /// Genomes, in request order.
    pub genomes: Vec<Genome>,
    /// Settings.
    pub cfg: EvalConfig,
}

/// Validates an `Evaluate` request (`default_s` when its duration is 0).
pub fn validate_evaluate(
    req: &vsr_msgs::EvaluateRequest,
    default_s: f64,
    max_batch: usize,
) -> Result<EvalJob, String> {
    let terrain = parse_terrain(&req.terrain)?;
    let d = if req.duration == 0.0 {
        default_s
    } else {
        check_duration(req.duration)?
    };
    if req.gaits.is_empty() {
        return Err("empty batch: no gaits to evaluate".into());
    }
    if req.gaits.len() > max_batch {
        return Err(format!(
            "batch of {} gaits exceeds this node's limit of {max_batch}",
            req.gaits.len()
        ));
    }
    let cfg = eval_config(d);
    let genomes = req
        .gaits
        .iter()
        .enumerate()
        .map(|(i, g)| genome(&g.genes, &cfg, i))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(EvalJob {
        terrain,
        genomes,
        cfg,
    })
}

/// Runs a validated job (in parallel, rayon), one message per genome in order.
pub fn run_eval_job(job: &EvalJob) -> Vec<vsr_msgs::Evaluation> {
    sim_core::evaluate_batch(&job.genomes, &job.terrain, &job.cfg)
        .iter()
        .map(evaluation_msg)
        .collect()
}

/// The optimisation algorithms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Algorithm {
    /// MAP-Elites (the paper's QD algorithm).
    MapElites,
    /// CMA-ES (the paper's baseline), with an archive attached to keep its elites.
    CmaEs,
    /// CMA-ME.
    CmaMe,
}

impl Algorithm {
    /// Parses `map-elites`, `cma-es` or `cma-me` (also with `_`, or without separator).
    pub fn parse(s: &str) -> Result<Algorithm, String> {
        let k: String = s
            .trim()
            .to_ascii_lowercase()
            .chars()
            .filter(|c| c.is_ascii_alphanumeric())
            .collect();
        match k.as_str() {
            "mapelites" | "me" | "qd" => Ok(Algorithm::MapElites),
            "cmaes" => Ok(Algorithm::CmaEs),
            "cmame" => Ok(Algorithm::CmaMe),
            _ => Err(format!(
                "unknown algorithm {s:?} (expected map-elites, cma-es or cma-me)"
            )),
        }
    }

    /// Canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::MapElites => "map-elites",
            Algorithm::CmaEs => "cma-es",
            Algorithm::CmaMe => "cma-me",
        }
    }
}

/// A validated optimisation request.
#[derive(Debug, Clone)]
pub struct OptimSpec {
    /// Algorithm.
    pub algorithm: Algorithm,
    /// Terrain spec as given (trimmed).
    pub terrain_spec: String,
    /// Canonical terrain name.
    pub terrain_name: String,
    /// Evaluations.
    pub budget: u32,
    /// Batch size.
    pub batch: u32,
    /// Seed.
    pub seed: u64,
    /// Episode length, s.
    pub episode_s: f64,
}

/// Validates an `Optimise` request.
pub fn validate_optimise(
    req: &vsr_msgs::OptimiseRequest,
    episode_s: f64,
    max_budget: u32,
) -> Result<OptimSpec, String> {
    let algorithm = Algorithm::parse(&req.algorithm)?;
    let terrain = parse_terrain(&req.terrain)?;
    if req.budget == 0 {
        return Err("budget is 0: at least one evaluation is needed".into());
    }
    if req.budget > max_budget {
        return Err(format!(
            "budget {} exceeds this node's limit of {max_budget}",
            req.budget
        ));
    }
    let batch = if req.batch_size == 0 {
        20
    } else {
        req.batch_size
    };
    if batch > MAX_OPT_BATCH {
        return Err(format!(
            "batch_size {batch} exceeds the limit of {MAX_OPT_BATCH}"
        ));
    }
    if algorithm != Algorithm::MapElites && batch < 2 {
        return Err(format!(
            "batch_size {batch} is too small for {} (at least 2)",
            algorithm.name()
        ));
    }
    Ok(OptimSpec {
        algorithm,
        terrain_spec: req.terrain.trim().to_string(),
        terrain_name: terrain.name().to_string(),
        budget: req.budget,
        batch: batch.min(req.budget.max(2)),
        seed: req.seed,
        episode_s: check_duration(episode_s)?,
    })
}

/// An empty archive over the preset's descriptor bounds.
pub fn new_archive(cfg: &EvalConfig) -> Result<GridArchive, String> {
    let b = cfg.preset.descriptor_bounds;
    GridArchive::new(
        &ARCHIVE_SHAPE,
        &[(b[0][0], b[0][1]), (b[1][0], b[1][1])],
        CellRule::Qdpy,
    )
    .map_err(|e| format!("archive: {e}"))
}

/// Builds the optimiser of a spec.
pub fn build_optimizer(spec: &OptimSpec, cfg: &EvalConfig) -> Result<Box<dyn Optimizer>, String> {
    let n = 2 + cfg.shape.columns();
    let bounds = vec![(0.0, 1.0); n];
    let archive = new_archive(cfg)?;
    let e = |x: optim::OptimError| format!("optimiser: {x}");
    Ok(match spec.algorithm {
        Algorithm::MapElites => {
            let c = MapElitesConfig {
                bounds,
                batch_size: spec.batch as usize,
                budget: u64::from(spec.budget),
                ..MapElitesConfig::paper(n)
            };
            Box::new(MapElites::new(c, archive, spec.seed).map_err(e)?)
        }
        Algorithm::CmaEs => {
            let mut c = CmaEsConfig::paper(n);
            c.lambda = Some(spec.batch as usize);
            c.max_evaluations = u64::from(spec.budget);
            c.direction = Direction::Maximize;
            Box::new(
                CmaEs::new(c, spec.seed)
                    .map_err(e)?
                    .with_archive(archive)
                    .map_err(e)?,
            )
        }
        Algorithm::CmaMe => {
            let mut c = CmaMeConfig::pyribs_default(bounds, 0.25, u64::from(spec.budget));
            c.batch_size = spec.batch as usize;
            Box::new(CmaMe::new(c, archive, spec.seed).map_err(e)?)
        }
    })
}

/// Clamps an asked genome into [0, 1] (last-ulp excursions of transforms) and validates it.
pub fn asked_genome(g: &[f64], cfg: &EvalConfig) -> Result<Genome, String> {
    let v: Vec<f64> = g.iter().map(|x| x.clamp(0.0, 1.0)).collect();
    Genome::new(v, &cfg.shape).map_err(|e| format!("optimiser asked a bad genome: {e}"))
}

/// Summary of an archive.
pub fn summary(
    id: &str,
    terrain: &str,
    algorithm: &str,
    seed: u64,
    evaluations: u64,
    created_ns: i64,
    a: &GridArchive,
) -> ArchiveSummary {
    ArchiveSummary {
        id: id.to_string(),
        terrain: terrain.to_string(),
        algorithm: algorithm.to_string(),
        seed,
        shape: a
            .shape()
            .iter()
            .map(|&s| u32::try_from(s).unwrap_or(u32::MAX))
            .collect(),
        bounds_low: a.bounds().iter().map(|b| b.0).collect(),
        bounds_high: a.bounds().iter().map(|b| b.1).collect(),
        elites: u32::try_from(a.len()).unwrap_or(u32::MAX),
        coverage: a.coverage(),
        qd_score: a.qd_score(QD_OFFSET),
        best_fitness: a.best().map(|e| e.fitness).unwrap_or(0.0),
        evaluations,
        created: vsr_msgs::builtin_interfaces::Time::from_nanos(created_ns),
    }
}

/// The `Elite` message of an archive elite (descriptor = squish, wobble).
pub fn elite_msg(e: &optim::Elite, mapping: GeneMapping) -> vsr_msgs::Elite {
    let gait = match Genome::new(e.genome.clone(), &sim_core::Shape::biped()) {
        Ok(g) => gait_msg(&g, mapping),
        Err(_) => Gait {
            genes: e.genome.clone(),
            ..Default::default()
        },
    };
    vsr_msgs::Elite {
        gait,
        fitness: e.fitness,
        squish: e.descriptor.first().copied().unwrap_or(0.0),
        wobble: e.descriptor.get(1).copied().unwrap_or(0.0),
        cell: u32::try_from(e.cell).unwrap_or(u32::MAX),
        evaluation: e.evaluation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gait(genes: Vec<f64>) -> Gait {
        Gait {
            genes,
            ..Default::default()
        }
    }

    #[test]
    fn algorithms() {
        assert_eq!(Algorithm::parse("MAP-Elites"), Ok(Algorithm::MapElites));
        assert_eq!(Algorithm::parse("cma_es"), Ok(Algorithm::CmaEs));
        assert_eq!(Algorithm::parse("cmame"), Ok(Algorithm::CmaMe));
        let e = Algorithm::parse("simulated-annealing").unwrap_err();
        assert!(e.contains("simulated-annealing"), "{e}");
    }

    #[test]
    fn bad_evaluate_requests_name_the_problem() {
        let ok = vec![0.5; 5];
        let mk = |terrain: &str, duration: f64, gaits: Vec<Gait>| vsr_msgs::EvaluateRequest {
            terrain: terrain.into(),
            duration,
            gaits,
        };
        let err = |r| validate_evaluate(&r, 2.0, 100).err().unwrap_or_default();
        assert!(err(mk("lava", 0.0, vec![gait(ok.clone())])).contains("lava"));
        assert!(err(mk("flat", 0.0, vec![])).contains("empty batch"));
        assert!(err(mk("flat", f64::NAN, vec![gait(ok.clone())])).contains("duration"));
        assert!(err(mk("flat", -1.0, vec![gait(ok.clone())])).contains("duration"));
        assert!(err(mk(
            "flat",
            0.0,
            vec![gait(vec![0.5, f64::NAN, 0.5, 0.5, 0.5])]
        ))
        .contains("gene 1"));
        assert!(err(mk("flat", 0.0, vec![gait(vec![0.5, 0.5, 0.5, 0.5, 7.0])])).contains("gene 4"));
        assert!(err(mk("flat", 0.0, vec![gait(vec![0.5; 3])])).contains("expected 5 genes"));
        assert!(err(mk("flat", 0.0, vec![gait(ok.clone()); 101])).contains("limit"));
        let job = validate_evaluate(&mk("flat", 0.0, vec![gait(ok)]), 2.0, 100).expect("valid");
        assert_eq!(job.cfg.duration_s, 2.0);
        let r = run_eval_job(&job);
        assert_eq!(r.len(), 1);
        assert!(r[0].ok && r[0].fitness.is_finite(), "{:?}", r[0]);
    }

    #[test]
    fn bad_optimise_requests_name_the_problem() {
        let mk = |alg: &str, terrain: &str, budget: u32| vsr_msgs::OptimiseRequest {
            algorithm: alg.into(),
            terrain: terrain.into(),
            budget,
            batch_size: 10,
            seed: 1,
            wait: true,
        };
        let err = |r| validate_optimise(&r, 2.0, 5000).err().unwrap_or_default();
        assert!(err(mk("tabu", "flat", 10)).contains("tabu"));
        assert!(err(mk("map-elites", "mud", 10)).contains("mud"));
        assert!(err(mk("map-elites", "flat", 0)).contains("budget is 0"));
        assert!(err(mk("map-elites", "flat", 4_000_000)).contains("limit"));
        assert!(validate_optimise(&mk("map-elites", "flat", 10), f64::NAN, 5000).is_err());
        let s = validate_optimise(&mk("cma-es", "spiky", 40), 2.0, 5000).expect("valid");
        assert_eq!(s.terrain_name, "spiky");
        for alg in ["map-elites", "cma-es", "cma-me"] {
            let s = validate_optimise(&mk(alg, "flat", 40), 2.0, 5000).expect("valid");
            let mut o = build_optimizer(&s, &eval_config(2.0)).expect("optimiser");
            let b = o.ask().expect("ask");
            assert!(!b.is_empty());
        }
    }
}
