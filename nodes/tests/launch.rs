//! `vsr launch` end to end (tests/launch/run_e2e.sh, in a fresh network namespace), and the entry
//! that runs the launcher when the `vsr` binary has no `launch` subcommand yet.

use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Parser;
use vsr_nodes::launch::{run_launch, LaunchArgs};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `vsr launch` as a command line: the real subcommand if this build of `vsr` has it, else
/// tests/launch/launch_via_test.sh (which re-enters this test binary at [`launch_cli_entry`]).
fn launch_command() -> Vec<String> {
    let vsr = env!("CARGO_BIN_EXE_vsr");
    let has = Command::new(vsr)
        .args(["launch", "--help"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if has {
        vec![vsr.into(), "launch".into()]
    } else {
        let exe = std::env::current_exe().expect("test executable");
        std::env::set_var("VSR_LAUNCH_TEST_EXE", exe);
        std::env::set_var("VSR_LAUNCH_VSR", vsr);
        vec![root()
            .join("tests/launch/launch_via_test.sh")
            .display()
            .to_string()]
    }
}

#[derive(Parser)]
struct Cli {
    #[command(flatten)]
    launch: LaunchArgs,
}

/// Not a test: runs the launcher with the arguments in `VSR_LAUNCH_ARGS` (0x1f-separated) and
/// exits with its status. Used by tests/launch/launch_via_test.sh.
#[test]
#[ignore = "entry point for launch_via_test.sh, not a test"]
fn launch_cli_entry() {
    if std::env::var("VSR_LAUNCH_AS_CLI").as_deref() != Ok("1") {
        return;
    }
    let args = std::env::var("VSR_LAUNCH_ARGS").unwrap_or_default();
    let argv = std::iter::once("vsr-launch".to_string()).chain(
        args.split('\u{1f}')
            .filter(|s| !s.is_empty())
            .map(String::from),
    );
    let mut cli = match Cli::try_parse_from(argv) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    if cli.launch.exe.is_none() {
        cli.launch.exe = std::env::var_os("VSR_LAUNCH_VSR").map(PathBuf::from);
    }
    let code = match run_launch(&cli.launch) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e:#}");
            1
        }
    };
    std::process::exit(code);
}

#[test]
fn launch_end_to_end() {
    let mut cmd = Command::new(root().join("tests/launch/run_e2e.sh"));
    cmd.arg(env!("CARGO_BIN_EXE_vsr")).args(launch_command());
    let out = cmd.output().expect("run tests/launch/run_e2e.sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "run_e2e.sh failed");
    assert!(stdout.contains("PASS rosbags reads the bag"));
    assert!(stdout.contains("0 failed"));
}

#[test]
fn launch_scripts_install_suite_workers() {
    let bin = Path::new(env!("CARGO_BIN_EXE_vsr"))
        .parent()
        .expect("bin dir")
        .to_path_buf();
    let out = Command::new(root().join("tests/launch/run_scripts.sh"))
        .arg(&bin)
        .output()
        .expect("run tests/launch/run_scripts.sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "run_scripts.sh failed");
    assert!(stdout.contains("PASS SIGTERM to suite.sh and workers.sh: no process left"));
    assert!(stdout.contains("0 failed"));
}
