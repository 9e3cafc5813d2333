//! The three nodes end to end, against an independent DDS: runs `tests/interop/run_suite.sh`
//! (a private network namespace with loopback only; two sim nodes, the optimiser, an in-process
//! optimiser and the repertoire as separate processes; a Python `cyclonedds` peer with the
//! rmw_cyclonedds conventions as the only client; a corrupt store file; the repertoire killed and
//! restarted). Fails — never skips — when Python, cyclonedds or `unshare` is missing.
//! `VSR_PYTHON` selects the interpreter.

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

#[test]
fn suite_end_to_end_against_cyclone_dds() {
    let py = python();
    let probe = Command::new(&py)
        .args(["-c", "import cyclonedds"])
        .output()
        .unwrap_or_else(|e| panic!("cannot run {py} (set VSR_PYTHON): {e}"));
    assert!(
        probe.status.success(),
        "{py} has no cyclonedds (pip install -r tests/requirements.txt): {}",
        String::from_utf8_lossy(&probe.stderr)
    );
    let sim = PathBuf::from(env!("CARGO_BIN_EXE_sim_node"));
    // The three node executables are built side by side.
    let bin_dir = sim.parent().expect("bin dir").to_path_buf();
    for b in [
        env!("CARGO_BIN_EXE_optimiser_node"),
        env!("CARGO_BIN_EXE_repertoire_node"),
    ] {
        assert_eq!(Path::new(b).parent(), Some(bin_dir.as_path()));
    }
    let out = Command::new("timeout")
        .arg("300")
        .arg(workspace().join("tests/interop/run_suite.sh"))
        .arg(&bin_dir)
        .env("VSR_PYTHON", &py)
        .env("ROS_DOMAIN_ID", "23")
        .output()
        .expect("run_suite.sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "end-to-end run failed");
    for needle in [
        "PASS get-gait-transfer",
        "PASS restart-get-gait",
        "PASS corrupt-file",
        "PASS optimise-same-in-process",
        "PASS bad-store-archive-genes",
        "PASS bad-store-archive-empty",
        "PASS param-cyclone-no-reply",
        "PASS param-mismatch-logged-once",
    ] {
        assert!(stdout.contains(needle), "missing check {needle}");
    }
    assert!(!stdout.contains("FAIL "), "a check failed");
}
