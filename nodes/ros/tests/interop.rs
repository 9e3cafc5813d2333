//! vsr-ros against an independent DDS: runs `tests/interop/run_plumbing.sh` (a private network
//! namespace, the `plumbing_demo` example as the node, a Python `cyclonedds` peer with the
//! rmw_cyclonedds conventions). Fails — never skips — when Python, cyclonedds or `unshare` is
//! missing. `VSR_PYTHON` selects the interpreter (default
//! `<workspace>/.venv/bin/python`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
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
fn plumbing_against_cyclone_dds() {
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
    // `cargo test` builds the examples next to the test binary's deps directory.
    let exe = std::env::current_exe().expect("test exe");
    let demo = exe
        .parent()
        .and_then(Path::parent)
        .map(|d| d.join("examples/plumbing_demo"))
        .expect("target dir");
    assert!(
        demo.exists(),
        "{} not built (run via cargo test)",
        demo.display()
    );
    let out = Command::new("timeout")
        .arg("150")
        .arg(workspace().join("tests/interop/run_plumbing.sh"))
        .arg(&demo)
        .env("VSR_PYTHON", &py)
        .env("ROS_DOMAIN_ID", "21")
        .output()
        .expect("run_plumbing.sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "interop run failed");
    assert!(stdout.contains("PASS service-after-bad"), "missing checks");
    assert!(!stdout.contains("FAIL "), "a check failed");
}
