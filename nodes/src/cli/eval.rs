//! `vsr eval`: evaluate one genome, or a file of them in parallel, on one terrain.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use sim_core::{
    evaluate, evaluate_batch, EvalConfig, Evaluation, Genome, SimError, Simulation, Terrain, Trace,
};

use super::error::{CliError, CliResult};
use super::input;

/// Arguments of `vsr eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Terrain: a built-in name (`vsr terrains`) or a spec like `triangles:period=3,height=0.4`.
    #[arg(long)]
    pub terrain: Option<String>,
    /// Terrain from a file of `x,y` points, one a line (metres).
    #[arg(long, value_name = "FILE")]
    pub terrain_file: Option<PathBuf>,
    /// Genes in [0,1], comma-separated: amplitude, frequency, one phase per column.
    /// Default: the reference gait 0.8708,0.7708,0.1789,0.0995,0.4145.
    #[arg(long, allow_hyphen_values = true)]
    pub genes: Option<String>,
    /// A file of genomes, one a line; they are evaluated in parallel.
    #[arg(long, value_name = "FILE", conflicts_with = "genes")]
    pub genes_file: Option<PathBuf>,
    /// Episode length in simulated seconds.
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    pub duration: f64,
    /// One JSON object a line instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the trace of the (single) evaluation as CSV to this file.
    #[arg(long, value_name = "FILE", conflicts_with = "genes_file")]
    pub trace: Option<PathBuf>,
    /// Keep every k-th step in the trace.
    #[arg(
        long,
        default_value_t = 1,
        value_name = "K",
        allow_negative_numbers = true
    )]
    pub trace_every: usize,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
}

/// Run `vsr eval`.
pub fn run(args: &EvalArgs) -> CliResult {
    let terrain = input::terrain(args.terrain.as_deref(), args.terrain_file.as_deref())?;
    let mut cfg = EvalConfig {
        duration_s: input::duration(args.duration)?,
        ..EvalConfig::default()
    };
    if args.trace.is_some() {
        if args.trace_every == 0 {
            return Err(CliError::input("--trace-every must be at least 1"));
        }
        cfg.trace_every = Some(args.trace_every);
    }
    check_terrain_fits(
        &terrain,
        &cfg,
        &terrain_label(args.terrain.as_deref(), args.terrain_file.as_deref()),
    )?;
    let pool = input::thread_pool(args.threads)?;

    let genomes = match (&args.genes, &args.genes_file) {
        (_, Some(path)) => input::genomes_file(path, &cfg.shape)?,
        (Some(text), None) => vec![input::genome(text, &cfg.shape)?],
        (None, None) => vec![Genome::new(input::BUILTIN_GAIT.to_vec(), &cfg.shape)
            .map_err(|e| CliError::Runtime(anyhow::anyhow!("built-in gait: {e}")))?],
    };

    let start = Instant::now();
    let results = if genomes.len() == 1 {
        vec![evaluate(&genomes[0], &terrain, &cfg)]
    } else {
        pool.install(|| evaluate_batch(&genomes, &terrain, &cfg))
    };
    let wall_s = start.elapsed().as_secs_f64();

    let mut out = std::io::stdout().lock();
    let mut failures = 0usize;
    // One genome: its own wall time on its line. A batch runs in parallel, so no line has a
    // time of its own: the batch's wall time is the summary line below.
    let own_wall = (genomes.len() == 1).then_some(wall_s);
    for (genome, result) in genomes.iter().zip(&results) {
        match result {
            Ok(ev) => print_evaluation(&mut out, args.json, genome, &terrain, ev, own_wall)?,
            Err(e) => {
                failures += 1;
                print_failure(&mut out, args.json, genome, &e.to_string())?;
            }
        }
    }
    if genomes.len() > 1 && !args.json {
        writeln!(
            out,
            "batch: {} genomes in {:.3} s wall ({:.1} evaluations/s)",
            genomes.len(),
            wall_s,
            genomes.len() as f64 / wall_s
        )?;
    }
    if let (Some(path), Some(Ok(ev))) = (&args.trace, results.first()) {
        if let Some(trace) = &ev.trace {
            write_trace(path, trace)?;
        }
    }
    if failures > 0 {
        return Err(CliError::Runtime(anyhow::anyhow!(
            "{failures} of {} evaluations failed",
            genomes.len()
        )));
    }
    Ok(())
}

fn print_evaluation(
    out: &mut impl Write,
    json: bool,
    genome: &Genome,
    terrain: &Terrain,
    ev: &Evaluation,
    wall_s: Option<f64>,
) -> CliResult {
    if json {
        let line = serde_json::json!({
            "terrain": terrain.name(),
            "genes": genome.genes(),
            "fitness": ev.fitness,
            "delta_x": ev.delta_x,
            "squish": ev.squish,
            "wobble": ev.wobble,
            "steps": ev.steps,
            "sim_time_s": ev.sim_time_s,
        });
        writeln!(out, "{line}")?;
    } else {
        write!(
            out,
            "terrain {}  genes {}\n  fitness {:.6} m/s  ΔX {:+.4} m  squish {:.6} m²  wobble {:.6} rad²  steps {}",
            terrain.name(),
            format_genes(genome.genes()),
            ev.fitness,
            ev.delta_x,
            ev.squish,
            ev.wobble,
            ev.steps,
        )?;
        match wall_s {
            Some(w) => writeln!(out, "  wall {w:.4} s")?,
            None => writeln!(out)?,
        }
    }
    Ok(())
}

/// How the user named the terrain, for error messages: `terrain 'SPEC'` or `terrain file PATH`.
pub fn terrain_label(spec: Option<&str>, file: Option<&Path>) -> String {
    match (spec, file) {
        (_, Some(path)) => format!("terrain file {}", path.display()),
        (spec, None) => format!("terrain '{}'", spec.unwrap_or("flat")),
    }
}

/// Checks, before any evaluation, that the robot of `cfg` can be placed on `terrain`: builds one
/// [`Simulation`] (cheap: nothing is stepped). A terrain whose profile does not cover the robot's
/// start footprint is the user's input error (`bad LABEL: …`, exit code 2), not a failed
/// evaluation; `label` names the terrain as the user gave it ([`terrain_label`]).
pub fn check_terrain_fits(terrain: &Terrain, cfg: &EvalConfig, label: &str) -> CliResult {
    let genome = Genome::new(input::BUILTIN_GAIT.to_vec(), &cfg.shape)
        .map_err(|e| CliError::Runtime(anyhow::anyhow!("built-in gait: {e}")))?;
    match Simulation::new(&genome, terrain, cfg) {
        Ok(_) => Ok(()),
        Err(SimError::InvalidConfig(m)) => Err(CliError::input(format!("bad {label}: {m}"))),
        Err(e) => Err(CliError::Runtime(anyhow::anyhow!("{label}: {e}"))),
    }
}

fn print_failure(out: &mut impl Write, json: bool, genome: &Genome, err: &str) -> CliResult {
    if json {
        let line = serde_json::json!({ "genes": genome.genes(), "error": err });
        writeln!(out, "{line}")?;
    } else {
        writeln!(out, "genes {}  error: {err}", format_genes(genome.genes()))?;
    }
    Ok(())
}

fn format_genes(genes: &[f64]) -> String {
    genes
        .iter()
        .map(|g| format!("{g}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The trace as CSV: one row per kept step and voxel, corners NW, NE, SE, SW (metres).
fn write_trace(path: &Path, trace: &Trace) -> CliResult {
    let file = std::fs::File::create(path).map_err(|e| {
        CliError::input(format!("cannot create trace file {}: {e}", path.display()))
    })?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(
        w,
        "t_s,voxel,centre_x,centre_y,area_ratio,control,nw_x,nw_y,ne_x,ne_y,se_x,se_y,sw_x,sw_y,robot_x,robot_y,pitch_rad"
    )?;
    for frame in &trace.frames {
        for (i, v) in frame.voxels.iter().enumerate() {
            write!(
                w,
                "{},{},{},{},{},{}",
                frame.t_s, i, v.centre[0], v.centre[1], v.area_ratio, v.control
            )?;
            for c in &v.corners {
                write!(w, ",{},{}", c[0], c[1])?;
            }
            writeln!(
                w,
                ",{},{},{}",
                frame.centre[0], frame.centre[1], frame.pitch_rad
            )?;
        }
    }
    w.flush()?;
    Ok(())
}
