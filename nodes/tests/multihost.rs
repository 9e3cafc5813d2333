//! Distributed evaluation across network namespaces (tests/launch/run_multihost.sh): an
//! optimisation over three sim nodes on three "hosts", the same seed with one of them SIGKILLed
//! mid-run, and the same seed on one node must store identical archives.

use std::path::Path;
use std::process::Command;

#[test]
fn three_hosts_one_killed_same_archive_as_one_node() {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/launch/run_multihost.sh");
    let out = Command::new(script)
        .arg(env!("CARGO_BIN_EXE_vsr"))
        .output()
        .expect("run tests/launch/run_multihost.sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "run_multihost.sh failed");
    assert!(stdout.contains("PASS all three sim nodes (three namespaces) evaluated"));
    assert!(stdout.contains("PASS archive with a node killed == archive with 1 node"));
    assert!(stdout.contains("0 failed"));
}
