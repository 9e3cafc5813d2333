//! `vsr calibrate`: descriptor percentiles of random genomes on the six paper terrains, and the
//! 10×10 archive bounds they suggest.
//!
//! The paper does not give its descriptor bounds (SIM-REFERENCE §9.7); ours are chosen so that the
//! bulk of random gaits spreads over the grid and the heavy tail (robots that pitch past 90°) is
//! clipped into the edge cells.

use std::io::Write;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use sim_core::{evaluate_batch, EvalConfig, Terrain, PAPER_TERRAINS};

use super::error::{CliError, CliResult};
use super::input;
use super::sample::{percentile, uniform_genomes};

/// Arguments of `vsr calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Random genomes per terrain.
    #[arg(long, default_value_t = 500, allow_negative_numbers = true)]
    pub samples: usize,
    /// Seed of the genome sampler.
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Episode length in simulated seconds.
    #[arg(long, default_value_t = 25.0, allow_hyphen_values = true)]
    pub duration: f64,
    /// Upper percentile used for the suggested upper bounds.
    #[arg(long, default_value_t = 95.0, allow_negative_numbers = true)]
    pub upper_percentile: f64,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

const PERCENTILES: [f64; 8] = [1.0, 5.0, 25.0, 50.0, 75.0, 95.0, 99.0, 100.0];

/// Run `vsr calibrate`.
pub fn run(args: &CalibrateArgs) -> CliResult {
    if args.samples == 0 {
        return Err(CliError::input("--samples must be at least 1"));
    }
    if !(args.upper_percentile > 0.0 && args.upper_percentile <= 100.0) {
        return Err(CliError::input("--upper-percentile must be in (0, 100]"));
    }
    let cfg = EvalConfig {
        duration_s: input::duration(args.duration)?,
        ..EvalConfig::default()
    };
    let pool = input::thread_pool(args.threads)?;
    let genomes = uniform_genomes(args.samples, &cfg.shape, args.seed)?;

    let bar = ProgressBar::new((args.samples * PAPER_TERRAINS.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} eta {eta}")
            .map_err(anyhow::Error::from)?
            .progress_chars("=> "),
    );

    let mut per_terrain = Vec::new();
    let (mut all_squish, mut all_wobble) = (Vec::new(), Vec::new());
    let mut failures = 0usize;
    for name in PAPER_TERRAINS {
        bar.set_message(name);
        let terrain = Terrain::parse(name).map_err(anyhow::Error::from)?;
        let (mut squish, mut wobble) = (Vec::new(), Vec::new());
        for chunk in genomes.chunks(40) {
            let results = pool.install(|| evaluate_batch(chunk, &terrain, &cfg));
            for (g, r) in chunk.iter().zip(results) {
                match r {
                    Ok(ev) => {
                        squish.push(ev.squish);
                        wobble.push(ev.wobble);
                    }
                    Err(e) => {
                        failures += 1;
                        bar.suspend(|| eprintln!("{name}: genes {:?}: {e}", g.genes()));
                    }
                }
            }
            bar.inc(chunk.len() as u64);
        }
        all_squish.extend_from_slice(&squish);
        all_wobble.extend_from_slice(&wobble);
        per_terrain.push((name, sorted(squish), sorted(wobble)));
    }
    bar.finish_and_clear();
    let all_squish = sorted(all_squish);
    let all_wobble = sorted(all_wobble);
    let upper = [
        round_up_2sig(percentile(&all_squish, args.upper_percentile)),
        round_up_2sig(percentile(&all_wobble, args.upper_percentile)),
    ];

    let mut out = std::io::stdout().lock();
    if args.json {
        let rows: Vec<_> = per_terrain
            .iter()
            .map(|(name, s, w)| {
                serde_json::json!({
                    "terrain": name,
                    "squish": pct_row(s),
                    "wobble": pct_row(w),
                })
            })
            .collect();
        let doc = serde_json::json!({
            "samples_per_terrain": args.samples,
            "seed": args.seed,
            "duration_s": cfg.duration_s,
            "percentiles": PERCENTILES,
            "terrains": rows,
            "all": { "squish": pct_row(&all_squish), "wobble": pct_row(&all_wobble) },
            "failures": failures,
            "suggested_bounds": { "squish": [0.0, upper[0]], "wobble": [0.0, upper[1]] },
            "preset_bounds": cfg.preset.descriptor_bounds,
        });
        writeln!(out, "{doc:#}")?;
    } else {
        writeln!(
            out,
            "{} random genomes per terrain (seed {}), {} s episodes; percentiles {:?}",
            args.samples, args.seed, cfg.duration_s, PERCENTILES
        )?;
        for (label, idx) in [("squish (m²)", 1usize), ("wobble (rad²)", 2)] {
            writeln!(out, "\n{label}")?;
            for (name, s, w) in &per_terrain {
                let data = if idx == 1 { s } else { w };
                writeln!(out, "  {name:>13} {}", fmt_row(data))?;
            }
            let data = if idx == 1 { &all_squish } else { &all_wobble };
            writeln!(out, "  {:>13} {}", "all", fmt_row(data))?;
        }
        writeln!(out, "\nfailed evaluations: {failures}")?;
        writeln!(
            out,
            "suggested 10×10 bounds (p{}): squish [0, {}] m², wobble [0, {}] rad²",
            args.upper_percentile, upper[0], upper[1]
        )?;
        let b = cfg.preset.descriptor_bounds;
        writeln!(
            out,
            "preset bounds:             squish [{}, {}] m², wobble [{}, {}] rad²",
            b[0][0], b[0][1], b[1][0], b[1][1]
        )?;
    }
    Ok(())
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

fn pct_row(sorted: &[f64]) -> Vec<f64> {
    PERCENTILES.iter().map(|&p| percentile(sorted, p)).collect()
}

fn fmt_row(sorted: &[f64]) -> String {
    pct_row(sorted)
        .iter()
        .map(|v| format!("{v:>9.4}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Round up to two significant digits, so the bounds read well and still cover the percentile.
fn round_up_2sig(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return x;
    }
    // Dividing by an exact power of ten gives the double nearest the short decimal.
    let digits = 1 - x.log10().floor() as i32;
    if digits >= 0 {
        let m = 10f64.powi(digits);
        (x * m).ceil() / m
    } else {
        let m = 10f64.powi(-digits);
        (x / m).ceil() * m
    }
}

#[cfg(test)]
mod tests {
    use super::round_up_2sig;

    #[test]
    fn rounding_covers_the_value() {
        for x in [0.0123, 1.234, 0.09, 17.0, 0.1, 1.3584, 1234.5] {
            let r = round_up_2sig(x);
            assert!(r >= x && r <= x * 1.1 + 1e-12, "{x} -> {r}");
        }
        assert_eq!(round_up_2sig(1.3584).to_string(), "1.4");
        assert_eq!(round_up_2sig(0.1590).to_string(), "0.16");
    }
}
