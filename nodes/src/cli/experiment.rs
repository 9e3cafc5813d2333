//! `vsr experiment`: the paper's protocol from a TOML config, with a progress bar.

use std::path::PathBuf;

use clap::Args;
use experiment::{ExperimentConfig, Progress};
use indicatif::{ProgressBar, ProgressStyle};

use super::error::{CliError, CliResult};
use super::input;

/// Arguments of `vsr experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// The experiment's TOML config (see `experiments/paper.toml`, `experiments/quick.toml`).
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Results folder (default: `results/<name>`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue an interrupted run in the same folder: finished runs are kept.
    #[arg(long)]
    pub resume: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Skip the GIFs of the best gaits in the report.
    #[arg(long)]
    pub no_gifs: bool,
}

/// Render the best gait per training terrain and algorithm as a GIF (10 fps keeps them small)
/// and link them from `report.md`.
fn append_gaits(out: &std::path::Path) -> CliResult {
    let opts = vsr_render::RenderOptions {
        fps: 10.0,
        ..vsr_render::RenderOptions::default()
    };
    let gifs = vsr_render::render_report_gifs(out, &opts).map_err(anyhow::Error::from)?;
    let mut section = String::from(
        "\n## Gaits\n\nThe best gait of each algorithm on its training terrain (best trial), \
         colour = voxel area ratio.\n\n| algorithm | training terrain | trial | fitness (m/s) | gait |\n|---|---|---|---|---|\n",
    );
    for g in &gifs {
        let rel = g.path.strip_prefix(out).unwrap_or(&g.path);
        section.push_str(&format!(
            "| {} | {} | {} | {:.3} | ![{} on {}]({}) |\n",
            g.algorithm,
            g.terrain,
            g.trial,
            g.fitness,
            g.algorithm,
            g.terrain,
            rel.display()
        ));
    }
    let report = out.join("report.md");
    let mut text = std::fs::read_to_string(&report)?;
    text.push_str(&section);
    experiment::runner::write_atomic(&report, text.as_bytes()).map_err(anyhow::Error::from)?;
    Ok(())
}

/// An indicatif bar over evaluations.
struct Bar(ProgressBar);

impl Progress for Bar {
    fn set_total(&self, total: u64) {
        self.0.set_length(total);
    }
    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
    fn message(&self, msg: &str) {
        // `println` is silent when the bar is hidden (not a terminal); news must still show.
        self.0.suspend(|| eprintln!("{msg}"));
    }
}

/// Run `vsr experiment`.
pub fn run(args: &ExperimentArgs) -> CliResult {
    let text = std::fs::read_to_string(&args.config).map_err(|e| {
        CliError::input(format!("cannot read config {}: {e}", args.config.display()))
    })?;
    let config = ExperimentConfig::from_toml(&text)
        .map_err(|e| CliError::input(format!("config {}: {e}", args.config.display())))?;
    let resolved = config
        .validate()
        .map_err(|e| CliError::input(format!("config {}: {e}", args.config.display())))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(&resolved.config.name));
    let pool = input::thread_pool(args.threads)?;

    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} evaluations ({per_sec}, eta {eta})",
        )
        .map_err(anyhow::Error::from)?
        .progress_chars("=> "),
    );
    let progress = Bar(bar);
    let ex = pool
        .install(|| experiment::run(&resolved, &out, args.resume, &progress))
        .map_err(anyhow::Error::from)?;
    progress.0.finish_and_clear();
    if !args.no_gifs {
        append_gaits(&out)?;
    }
    println!(
        "{} runs ({} resumed), {} evaluations in {:.1} s ({:.0} evaluations/s); results in {}",
        ex.records.len(),
        ex.resumed,
        ex.evaluations,
        ex.wall_s,
        ex.evaluations as f64 / ex.wall_s.max(1e-9),
        out.display()
    );
    println!("report: {}", out.join("report.md").display());
    Ok(())
}
