//! `vsr launch` end to end (tests/launch/run_e2e.sh, in a fresh network namespace), and the
//! launch scripts.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn launch_end_to_end() {
    let mut cmd = Command::new(root().join("tests/launch/run_e2e.sh"));
    let vsr = env!("CARGO_BIN_EXE_vsr");
    cmd.args([vsr, vsr, "launch"]);
    let out = cmd.output().expect("run tests/launch/run_e2e.sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "run_e2e.sh failed");
    for needle in [
        "PASS bootstrap progress shown",
        "PASS launcher exited 0 on SIGINT",
        "PASS rosbags reads the bag",
        "PASS /vsr/repertoire/get_gait: the server's events of 3 calls",
        "PASS /vsr/optimiser/optimise: our client's events of 2 calls",
        "PASS /vsr/repertoire/get_gait: our client's events of 3 calls",
        "PASS --duration closed the bag",
        "PASS rosbags reads the --duration bag",
        "PASS SIGKILLed launcher: its",
        "0 failed",
    ] {
        assert!(stdout.contains(needle), "missing {needle}");
    }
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
    for needle in [
        "PASS SIGTERM to suite.sh and workers.sh: no process left",
        "PASS the optimiser on host a uses the workers on host b",
        "PASS suite.sh recorded",
        "PASS the bag has the optimisations' progress and the calls to sim nodes on both hosts",
    ] {
        assert!(stdout.contains(needle), "missing {needle}");
    }
    assert!(stdout.contains("0 failed"));
}
