//! Issue 6, DDS side, end to end: each test runs one `tests/record/run_*.sh` in a private network
//! namespace (loopback only) with the sim node, the recorder and a Python `cyclonedds` peer, and
//! fails — never skips — when Python, cyclonedds, rosbags or mcap_ros2 is missing (`VSR_PYTHON`
//! selects the interpreter, default `.venv/bin/python`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn python() -> String {
    std::env::var("VSR_PYTHON").unwrap_or_else(|_| {
        workspace()
            .join(".venv/bin/python")
            .to_string_lossy()
            .into_owned()
    })
}

fn require_python(modules: &str) -> String {
    let py = python();
    let probe = Command::new(&py)
        .args(["-c", &format!("import {modules}")])
        .output()
        .unwrap_or_else(|e| panic!("cannot run {py} (set VSR_PYTHON): {e}"));
    assert!(
        probe.status.success(),
        "{py} lacks one of {modules} (pip install -r tests/requirements.txt): {}",
        String::from_utf8_lossy(&probe.stderr)
    );
    py
}

/// Runs a runner script with the directory of the node executables; returns its stdout.
fn run(script: &str, domain: &str, extra: &[&str]) -> String {
    let py = require_python("cyclonedds, rosbags, mcap, mcap_ros2");
    let recorder = PathBuf::from(env!("CARGO_BIN_EXE_recorder"));
    let bin_dir = recorder.parent().expect("bin dir").to_path_buf();
    assert_eq!(
        Path::new(env!("CARGO_BIN_EXE_sim_node")).parent(),
        Some(bin_dir.as_path())
    );
    let out = Command::new("timeout")
        .arg("400")
        .arg(workspace().join("tests/record").join(script))
        .arg(&bin_dir)
        .args(extra)
        .env("VSR_PYTHON", &py)
        .env("ROS_DOMAIN_ID", domain)
        .output()
        .expect("runner");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    println!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{script} failed");
    assert!(!stdout.contains("FAIL "), "{script}: a check failed");
    stdout
}

#[test]
fn live_run_recorded_and_read_by_rosbags_and_mcap_ros2() {
    let out = run("run_record.sh", "41", &[]);
    for needle in [
        "PASS jazzy-topics",
        "PASS jazzy-service-events",
        "PASS jazzy-vsr-call-evaluate",
        "PASS jazzy-no-drops",
        "PASS jazzy-latched-terrain",
        "PASS AnyReader first message of /vsr/terrain equals what Rust wrote",
        "PASS event kind counts of /vsr/sim_0/evaluate/_service_event",
        "PASS AnyReader decoded",
        "PASS mcap_ros2 decoded",
        "PASS service events decoded",
        "PASS humble-zstd-chunks",
        "PASS metadata version 8 == 8",
    ] {
        assert!(out.contains(needle), "missing check {needle}");
    }
}

#[test]
fn replay_reaches_a_cyclone_subscriber_in_order() {
    let out = run("run_replay.sh", "42", &[]);
    for needle in [
        "PASS replay-robot-state-same-order",
        "PASS replay-markers-same-order",
        "PASS replay-timing",
        "PASS replay-service-requests",
        "PASS replayed-requests-reach-the-server",
        "PASS replayed-calls-client-and-server-events",
        "PASS /vsr/sim_0/evaluate/_service_event: 3 of 3 calls have all four events",
    ] {
        assert!(out.contains(needle), "missing check {needle}");
    }
}

/// Also: SIGINT closes a recorder cleanly, `bag play --loop` until SIGINT, `--clock` at a tiny
/// `--rate` starts and stops at once.
#[test]
fn sigkill_loses_at_most_the_last_second() {
    let out = run("run_kill.sh", "43", &[]);
    for needle in [
        "PASS bag-info-before-recover",
        "PASS bag-info-after-recover",
        "PASS mcap_ros2 decoded",
        "PASS at-most-last-second-lost",
        "PASS last-message-within-1s-of-kill",
        "PASS sigint-closes-the-bag",
        "PASS sigint-bag-read-by-rosbags-and-mcap",
        "PASS bag-play-loop",
        "PASS bag-play-tiny-rate-clock",
    ] {
        assert!(out.contains(needle), "missing check {needle}");
    }
}

#[test]
fn recorder_throughput_without_drops() {
    let out = run("run_bench.sh", "44", &["8"]);
    assert!(out.contains("PASS bench-zero-drops"), "missing bench check");
    assert!(
        out.contains("PASS bench-no-gaps /vsr/markers"),
        "markers not checked for gaps"
    );
    assert!(out.contains("BENCH recorder:"), "no figures");
}
