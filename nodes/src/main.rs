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
    /// Render a gait (GIF, animated SVG, strobe PNG) or an archive map (PNG).
    Render(cli::render::RenderArgs),
    /// The whole suite on this host: sim nodes, optimiser, repertoire, recorder; bootstraps repertoires.
    Launch(vsr_nodes::launch::LaunchArgs),
    /// Run a ROS 2 node of the suite: `vsr node sim|optimiser|repertoire [--ros-args …]`.
    Node {
        /// Which node.
        kind: NodeKind,
        /// The node's own arguments and `--ros-args …`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Call a service of the suite (for people without ROS): `vsr call get-gait --terrain spiky`, …
    Call {
        /// The subcommand and its arguments (`vsr call --help`).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Record every topic and service call of the suite into a rosbag2 MCAP bag (`bags/<timestamp>/`).
    Record {
        /// Recorder options (`vsr record --help`) and `--ros-args …`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Inspect, recover or replay a bag: `vsr bag info|recover|play BAG …`.
    Bag {
        /// The subcommand and its arguments (`vsr bag --help`).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Run the paper's protocol (optimise, transfer, figures, claims) from a TOML config.
    Experiment(cli::experiment::ExperimentArgs),
}

/// The nodes of the suite.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum NodeKind {
    /// Batch evaluation and the live robot.
    Sim,
    /// MAP-Elites, CMA-ES and CMA-ME as a service.
    Optimiser,
    /// The archive store and `get_gait`.
    Repertoire,
}

fn main() {
    let args = match Cli::try_parse() {
        Ok(args) => args,
        Err(e) => usage_error(e),
    };
    let result = match &args.command {
        Command::Eval(a) => cli::eval::run(a),
        Command::Terrains { json } => cli::terrains::run(*json),
        Command::Calibrate(a) => cli::calibrate::run(a),
        Command::Bench(a) => cli::bench::run(a),
        Command::Experiment(a) => cli::experiment::run(a),
        Command::Render(a) => cli::render::run(a),
        Command::Node { kind, args } => {
            let args = args.clone();
            let r = match kind {
                NodeKind::Sim => vsr_nodes::node::run_sim(args),
                NodeKind::Optimiser => vsr_nodes::node::run_optimiser(args),
                NodeKind::Repertoire => vsr_nodes::node::run_repertoire(args),
            };
            r.map_err(CliError::Runtime)
        }
        Command::Launch(a) => vsr_nodes::launch::run_launch(a).map_err(CliError::Runtime),
        Command::Record { args } => {
            vsr_nodes::record::run_record_cli(args.clone()).map_err(|e| match e {
                CliError::Input(m) => CliError::Input(format!("record: {m}")),
                e => e,
            })
        }
        Command::Bag { args } => vsr_nodes::record::run_bag(args.clone()),
        Command::Call { args } => vsr_nodes::node::run_call(args.clone()),
    };
    if let Err(e) = result {
        report(&e);
        std::process::exit(e.exit_code());
    }
}

fn report(e: &CliError) {
    eprintln!("error: {e}");
}

/// A command-line parse failure. `--help` and `--version` (and a bare `vsr`, which shows the
/// help) keep clap's full text and exit code; every usage error is one line on stderr and exit
/// code 2, like the commands' own input errors.
fn usage_error(e: clap::Error) -> ! {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
        _ => {
            eprintln!("error: {}", vsr_nodes::cli::error::clap_one_line(&e));
            std::process::exit(2);
        }
    }
}
