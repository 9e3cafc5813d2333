//! `vsr bench`: evaluations per second per core on each paper terrain.
//!
//! Each terrain evaluates the same random genomes on one thread, so the figure is per core: in
//! lock-step packs of `sim_core::LANES` as batches are evaluated (`--alone`: one at a time, the
//! single-evaluation path; the outcomes are bit-identical either way). The machine is shared and noisy, so the table also gives every terrain's cost as a ratio
//! to flat ground measured in the same run; `cargo bench -p sim-core` gives the statistically
//! careful numbers.

use std::io::Write;
use std::time::Instant;

use clap::Args;
use sim_core::{evaluate, evaluate_pack, EvalConfig, Terrain, LANES, PAPER_TERRAINS};

use super::error::{CliError, CliResult};
use super::eval::{check_terrain_fits, terrain_label};
use super::input;
use super::sample::uniform_genomes;

/// Arguments of `vsr bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Evaluations per terrain.
    #[arg(long, default_value_t = 60, allow_negative_numbers = true)]
    pub evaluations: usize,
    /// Seed of the random genomes.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Episode length in simulated seconds.
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    pub duration: f64,
    /// Only these terrains (comma-separated specs); default: the six paper terrains.
    #[arg(long, value_delimiter = ',')]
    pub terrains: Vec<String>,
    /// Evaluate one genome at a time instead of in lock-step packs.
    #[arg(long)]
    pub alone: bool,
    /// One JSON object a line.
    #[arg(long)]
    pub json: bool,
}

/// Run `vsr bench`.
pub fn run(args: &BenchArgs) -> CliResult {
    if args.evaluations == 0 {
        return Err(CliError::input("--evaluations must be at least 1"));
    }
    let cfg = EvalConfig {
        duration_s: input::duration(args.duration)?,
        ..EvalConfig::default()
    };
    let names: Vec<String> = if args.terrains.is_empty() {
        PAPER_TERRAINS.iter().map(|s| s.to_string()).collect()
    } else {
        args.terrains.clone()
    };
    let terrains = names
        .iter()
        .map(|n| {
            let t = input::terrain(Some(n), None)?;
            check_terrain_fits(&t, &cfg, &terrain_label(Some(n), None))?;
            Ok(t)
        })
        .collect::<CliResult<Vec<Terrain>>>()?;
    let genomes = uniform_genomes(args.evaluations, &cfg.shape, args.seed)?;

    let mut out = std::io::stdout().lock();
    if !args.json {
        writeln!(
            out,
            "{} evaluations of {} s per terrain, one thread, {}",
            args.evaluations,
            cfg.duration_s,
            if args.alone {
                "one at a time".to_string()
            } else {
                format!("in lock-step packs of {LANES}")
            }
        )?;
        writeln!(
            out,
            "{:>14} {:>12} {:>14} {:>10} {:>8}",
            "terrain", "ms/eval", "evals/s/core", "× first", "errors"
        )?;
    }
    let mut first_ms = None;
    for terrain in &terrains {
        let start = Instant::now();
        let mut errors = 0usize;
        let mut checksum = 0.0;
        let results = if args.alone {
            genomes.iter().map(|g| evaluate(g, terrain, &cfg)).collect()
        } else {
            evaluate_pack(&genomes, terrain, &cfg)
        };
        for r in results {
            match r {
                Ok(ev) => checksum += ev.fitness,
                Err(_) => errors += 1,
            }
        }
        let ms = start.elapsed().as_secs_f64() * 1e3 / genomes.len() as f64;
        let base = *first_ms.get_or_insert(ms);
        if args.json {
            let line = serde_json::json!({
                "terrain": terrain.name(),
                "mode": if args.alone { "alone" } else { "pack" },
                "ms_per_eval": ms,
                "evals_per_s_per_core": 1e3 / ms,
                "ratio_to_first": ms / base,
                "errors": errors,
                "mean_fitness": checksum / genomes.len() as f64,
            });
            writeln!(out, "{line}")?;
        } else {
            writeln!(
                out,
                "{:>14} {:>12.3} {:>14.1} {:>10.2} {:>8}",
                terrain.name(),
                ms,
                1e3 / ms,
                ms / base,
                errors
            )?;
        }
    }
    Ok(())
}
