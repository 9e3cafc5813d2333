//! `vsr bag info | recover | play`.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use super::player::{play, PlayArgs};
use crate::cli::CliError;

/// `vsr bag …`.
#[derive(Debug, Clone, Parser)]
#[command(name = "bag", about = "Inspect, repair and replay rosbag2 bags")]
pub struct BagArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: BagCommand,
}

/// The `bag` subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum BagCommand {
    /// Topics, types, counts, duration and service calls of a bag.
    Info {
        /// Bag directory or .mcap file.
        bag: PathBuf,
    },
    /// Rebuild the summary and metadata.yaml of a bag whose recorder was killed.
    Recover {
        /// Bag directory or .mcap file.
        bag: PathBuf,
    },
    /// Republish a bag with its recorded timing and QoS.
    Play(PlayArgs),
}

/// Runs `bag` with the words after `bag` (ROS arguments after `--ros-args` are for the player
/// node).
pub fn run_bag(argv: Vec<String>) -> Result<(), CliError> {
    let (ours, ros): (Vec<String>, Vec<String>) = match argv.iter().position(|a| a == "--ros-args")
    {
        Some(i) => (argv[..i].to_vec(), argv[i..].to_vec()),
        None => (argv, Vec::new()),
    };
    let Some(args) = crate::cli::error::parse_words::<BagArgs>("bag", ours)? else {
        return Ok(());
    };
    run_bag_args(&args, &ros)
}

/// Runs parsed `bag` arguments; `ros_argv` are `--ros-args …` for the player node.
pub fn run_bag_args(args: &BagArgs, ros_argv: &[String]) -> Result<(), CliError> {
    match &args.command {
        BagCommand::Info { bag } => {
            let info = vsr_bag::info(bag).map_err(CliError::input)?;
            print!("{info}");
            Ok(())
        }
        BagCommand::Recover { bag } => {
            let r = vsr_bag::recover(bag).map_err(CliError::input)?;
            for f in &r.files {
                println!(
                    "{}: {} ({} chunks, {} messages kept, {} bytes dropped{})",
                    f.path.display(),
                    if f.was_complete {
                        "was complete"
                    } else {
                        "rebuilt"
                    },
                    f.chunks_kept,
                    f.messages,
                    f.bytes_dropped,
                    f.backup
                        .as_ref()
                        .map(|b| format!(", original kept as {}", b.display()))
                        .unwrap_or_default()
                );
            }
            println!(
                "{}: {} messages{}",
                r.dir.display(),
                r.messages(),
                if r.metadata_written {
                    ", metadata.yaml written"
                } else {
                    ""
                }
            );
            Ok(())
        }
        BagCommand::Play(p) => {
            let s = play(p, ros_argv)?;
            println!(
                "{}",
                serde_json::to_string(&s).map_err(|e| CliError::Runtime(e.into()))?
            );
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(argv: &[&str]) -> String {
        match run_bag(argv.iter().map(|s| s.to_string()).collect()) {
            Err(CliError::Input(m)) => m,
            other => panic!("expected an input error, got {other:?}"),
        }
    }

    #[test]
    fn bad_input_is_one_line() {
        let tmp = tempfile::tempdir().expect("tmp");
        let missing = tmp.path().join("nope");
        let m = err(&["info", missing.to_str().expect("utf8")]);
        assert!(m.contains("no such file"), "{m}");
        let junk = tmp.path().join("junk.mcap");
        std::fs::write(&junk, b"this is not an mcap file at all").expect("write");
        let m = err(&["info", junk.to_str().expect("utf8")]);
        assert!(m.contains("not an MCAP file"), "{m}");
        let m = err(&["play", junk.to_str().expect("utf8")]);
        assert!(m.contains("not an MCAP file"), "{m}");
        let m = err(&["play", missing.to_str().expect("utf8"), "--rate", "0"]);
        assert!(m.contains("no such file"), "{m}");
        let m = err(&["frobnicate"]);
        assert!(m.starts_with("bag: "), "{m}");
        assert!(!m.contains('\n'), "{m}");
    }
}
