//! `vsr`: evolve, store and serve repertoires of gaits for voxel-based soft robots.

use clap::{Parser, Subcommand};
use vsr_nodes::cli::{self, CliError};

/// vsr: quality-diversity gaits for voxel soft robots (Daly et al., RoboSoft 2024), and a ROS 2 suite
/// that serves them.
#[derive(Debug, Parser)]
#[command(name = "vsr", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Evaluate one genome (or a file of them, in parallel) on a terrain.
    Eval(cli::eval::EvalArgs),
    /// List the built-in and parametric terrains with their parameters.
    Terrains {
        /// One JSON object a line.
        #[arg(long)]
        json: bool,
    },
    /// Sample random genomes on the six paper terrains and print descriptor percentiles.
    Calibrate(cli::calibrate::CalibrateArgs),
    /// Evaluations per second per core on each paper terrain.
    Bench(cli::bench::BenchArgs),
    /// Run the paper's protocol (optimise, transfer, figures, claims) from a TOML config.
    Experiment(cli::experiment::ExperimentArgs),
}

fn main() {
    let args = Cli::parse();
    let result = match &args.command {
        Command::Eval(a) => cli::eval::run(a),
        Command::Terrains { json } => cli::terrains::run(*json),
        Command::Calibrate(a) => cli::calibrate::run(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Experiment(a) => cli::experiment::run(a),
    };
    if let Err(e) = result {
        report(&e);
        std::process::exit(e.exit_code());
    }
}

fn report(e: &CliError) {
    eprintln!("error: {e}");
}
