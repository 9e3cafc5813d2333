//! `vsr call` (`vsr_nodes::node::run_call`) against the three nodes, Rust to Rust with the
//! Enhanced service mapping (the ROS default). The test re-runs itself inside a private network
//! namespace (`tests/interop/in_netns.sh`, loopback only), starts a sim node, the optimiser and
//! the repertoire as child processes (each also exits by itself after `VSR_RUN_SECS`), and calls
//! every service: bad requests must fail with a message naming the problem, good ones succeed;
//! the first `get-gait` on the empty store is served through the repertoire's bootstrap
//! optimisation.

use std::path::{Path, PathBuf};
use std::process::{Child, Command};

const TEST: &str = "vsr_call_against_the_nodes";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

struct Nodes(Vec<Child>);

impl Drop for Nodes {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn spawn(exe: &str, args: &[&str]) -> Child {
    Command::new(exe)
        .args(args)
        .env("VSR_RUN_SECS", "150")
        .env("VSR_SERVICE_MAPPING", "enhanced")
        .env("ROS_DOMAIN_ID", "25")
        .env("VSR_LOOPBACK_ONLY", "1")
        .spawn()
        .unwrap_or_else(|e| panic!("{exe}: {e}"))
}

fn call(words: &[&str]) -> Result<(), String> {
    vsr_nodes::node::run_call(words.iter().map(|s| s.to_string()).collect())
        .map_err(|e| format!("{e:#}"))
}

fn fails_with(words: &[&str], needle: &str) {
    match call(words) {
        Ok(()) => panic!("{words:?} succeeded, expected an error naming {needle:?}"),
        Err(e) => assert!(
            e.contains(needle),
            "{words:?}: {e:?} does not name {needle:?}"
        ),
    }
}

fn succeeds(words: &[&str]) {
    if let Err(e) = call(words) {
        panic!("{words:?} failed: {e}");
    }
}

#[test]
fn vsr_call_against_the_nodes() {
    if std::env::var("VSR_IN_NETNS").as_deref() != Ok("1") {
        let exe = std::env::current_exe().expect("test exe");
        let status = Command::new("timeout")
            .arg("240")
            .arg(workspace().join("tests/interop/in_netns.sh"))
            .arg(exe)
            .args(["--exact", TEST, "--nocapture", "--test-threads=1"])
            .status()
            .expect("in_netns.sh");
        assert!(
            status.success(),
            "the test failed inside the network namespace"
        );
        return;
    }
    std::env::set_var("VSR_SERVICE_MAPPING", "enhanced");
    std::env::set_var("ROS_DOMAIN_ID", "25");
    std::env::set_var("VSR_LOOPBACK_ONLY", "1");
    let store = std::env::temp_dir().join(format!("vsr-call-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&store);
    let store_arg = format!("store:={}", store.display());
    let _nodes = Nodes(vec![
        spawn(
            env!("CARGO_BIN_EXE_sim_node"),
            &["--id", "7", "--ros-args", "-p", "episode_s:=2.0"],
        ),
        spawn(
            env!("CARGO_BIN_EXE_optimiser_node"),
            &["--ros-args", "-p", "episode_s:=2.0"],
        ),
        spawn(
            env!("CARGO_BIN_EXE_repertoire_node"),
            &["--ros-args", "-p", &store_arg, "-p", "bootstrap_budget:=20"],
        ),
    ]);

    succeeds(&["list-archives", "--timeout", "30"]);
    // The store is empty: the repertoire first asks the optimiser for an archive (bootstrap).
    succeeds(&["get-gait", "--terrain", "flat", "--timeout", "90"]);
    fails_with(&["get-gait", "--terrain", "quicksand"], "quicksand");
    fails_with(
        &[
            "optimise",
            "--terrain",
            "flat",
            "--algorithm",
            "hill-climbing",
        ],
        "hill-climbing",
    );
    fails_with(
        &["optimise", "--terrain", "flat", "--budget", "0"],
        "budget is 0",
    );
    succeeds(&[
        "optimise",
        "--terrain",
        "flat",
        "--budget",
        "20",
        "--batch",
        "10",
        "--seed",
        "2",
        "--timeout",
        "90",
    ]);
    succeeds(&["get-gait", "--terrain", "flat", "--json"]);
    succeeds(&["get-gait", "--terrain", "spiky", "--timeout", "60"]);
    // No --sim: the first sim node on the graph.
    succeeds(&[
        "evaluate",
        "--terrain",
        "flat",
        "--duration",
        "2",
        "--genes",
        "0.87,0.77,0.18,0.10,0.41",
        "--genes",
        "0.5,0.5,0.5,0.5,0.5",
    ]);
    fails_with(
        &[
            "evaluate",
            "--sim",
            "7",
            "--terrain",
            "flat",
            "--genes",
            "0.5,nan,0.5,0.5,0.5",
        ],
        "gene 1",
    );
    fails_with(
        &[
            "evaluate",
            "--sim",
            "7",
            "--terrain",
            "flat",
            "--genes",
            "0.5",
        ],
        "expected 5 genes",
    );
    succeeds(&["run-gait", "--terrain", "spiky", "--rate", "2"]);
    fails_with(&["run-gait", "--sim", "7", "--rate", "1e9"], "rate");
    fails_with(&["get-archive", "--id", "nope"], "nope");
    succeeds(&["report-terrain", "--terrain", "spiky"]);
    fails_with(&["get-gait", "--terrain", "flat", "--timeout=0"], "timeout");
    let files: Vec<_> = std::fs::read_dir(&store)
        .expect("store")
        .filter_map(|e| e.ok())
        .collect();
    assert_eq!(
        files.len(),
        2,
        "the bootstrap archive and the explicit one are stored"
    );
    let _ = std::fs::remove_dir_all(&store);
}
