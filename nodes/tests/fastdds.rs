//! Interop with Fast DDS, ROS 2's default middleware (issue 9): builds the C++ peer in
//! `tests/fastdds/` against the system's Fast DDS (cmake + fastddsgen) and runs
//! `tests/fastdds/run.sh` — a private network namespace with loopback only; sim node 1, the
//! optimiser and the repertoire with the Enhanced mapping; the peer calling `optimise`,
//! `get_gait`, `evaluate` and the parameter services, subscribing to `/vsr/robot_state`, sending
//! Cyclone-style requests (a mapping mismatch, to the repertoire and to a node's parameter
//! services; each must be logged once) and serving a `GetGait` of its own that a Rust client
//! calls: this test binary re-run inside the namespace (`fastdds_call_helper`), a vsr-ros node
//! calling through ros2-client's `Client` and waiting on ros2-client's own endpoint matching. That
//! is not `vsr call` (`run_call`, which waits on the graph plus a grace period): `vsr call`
//! against a Fast DDS server is not tested here. Once with `RMW_IMPLEMENTATION=rmw_fastrtps_cpp`,
//! once with it unset (the default).
//! Fails — never skips — when Fast DDS, fastddsgen, cmake, a C++ compiler or `unshare` is missing.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, OnceLock};

const APT: &str = "apt-get install -y libfastrtps-dev libfastcdr-dev fastddsgen cmake g++";

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Runs `cmd` under `timeout SECS`; panics with its output when it fails.
fn run(what: &str, secs: u32, cmd: &mut Command) -> String {
    let shown = format!("{cmd:?}");
    let out = Command::new("timeout")
        .arg(secs.to_string())
        .arg(cmd.get_program())
        .args(cmd.get_args())
        .envs(cmd.get_envs().filter_map(|(k, v)| v.map(|v| (k, v))))
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run {shown}: {e}"));
    let text = format!(
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "{what} failed ({}): {shown}\n{text}",
        out.status
    );
    text
}

fn require_tool(tool: &str, arg: &str) {
    let ok = Command::new(tool)
        .arg(arg)
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        ok,
        "`{tool}` is missing: the Fast DDS test needs it ({APT})"
    );
}

/// The peer executable, built once per test run into cargo's temporary directory.
fn peer() -> PathBuf {
    static PEER: OnceLock<PathBuf> = OnceLock::new();
    PEER.get_or_init(|| {
        for (tool, arg) in [
            ("cmake", "--version"),
            ("c++", "--version"),
            ("fastddsgen", "-version"),
            ("unshare", "--version"),
        ] {
            require_tool(tool, arg);
        }
        let src = workspace().join("tests/fastdds");
        let build = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fastdds-peer");
        run(
            &format!("cmake configure (Fast DDS headers and CMake files: {APT})"),
            300,
            Command::new("cmake")
                .arg("-S")
                .arg(&src)
                .arg("-B")
                .arg(&build)
                .arg("-DCMAKE_BUILD_TYPE=Release"),
        );
        run(
            "building the Fast DDS peer",
            900,
            Command::new("cmake")
                .arg("--build")
                .arg(&build)
                .args(["-j", "2"]),
        );
        let exe = build.join("fastdds_peer");
        assert!(exe.is_file(), "the build did not produce {}", exe.display());
        exe
    })
    .clone()
}

/// Runs the scenario once; `rmw` is `rmw_fastrtps_cpp` or `unset`.
fn scenario(rmw: &str, domain: &str) {
    // One scenario at a time: the machine is small and each one starts four DDS processes.
    static ONE: Mutex<()> = Mutex::new(());
    let _one = ONE.lock().unwrap_or_else(|e| e.into_inner());
    let peer = peer();
    let sim = PathBuf::from(env!("CARGO_BIN_EXE_sim_node"));
    let bin_dir = sim.parent().expect("bin dir").to_path_buf();
    for b in [
        env!("CARGO_BIN_EXE_optimiser_node"),
        env!("CARGO_BIN_EXE_repertoire_node"),
        env!("CARGO_BIN_EXE_vsr"),
    ] {
        assert_eq!(Path::new(b).parent(), Some(bin_dir.as_path()));
    }
    let out = Command::new("timeout")
        .arg("400")
        .arg(workspace().join("tests/fastdds/run.sh"))
        .arg(&bin_dir)
        .arg(&peer)
        .arg(std::env::current_exe().expect("test exe"))
        .env("VSR_FASTDDS_RMW", rmw)
        .env("ROS_DOMAIN_ID", domain)
        .output()
        .expect("run.sh");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    // Every check by name, so that a check that silently stops running is a failure too.
    for needle in [
        "PASS topic-robot-state",
        "PASS optimise",
        "PASS get-gait",
        "PASS evaluate",
        "PASS param-get",
        "PASS param-get-cyclone-node",
        "PASS param-list",
        "PASS cyclone-param-limit",
        "PASS mismatch-sent",
        "PASS mismatch-survived",
        "PASS mismatch-logged-once",
        "PASS param-mismatch-logged-once",
        "PASS serve",
        "PASS rust-client",
        "PASS mapping-sim",
        "PASS mapping-opt",
        "PASS mapping-rep",
        "PASS mapping-sim2",
        "PASS alive-rep",
    ] {
        assert!(stdout.contains(needle), "RMW {rmw}: missing check {needle}");
    }
    assert!(!stdout.contains("FAIL "), "RMW {rmw}: a check failed");
    assert!(
        out.status.success(),
        "RMW {rmw}: run.sh failed ({})",
        out.status
    );
}

#[test]
fn fastdds_peer_against_nodes_rmw_fastrtps() {
    // tests/fastdds/run.sh re-enters this test binary here as the Rust client of the peer.
    if std::env::var("VSR_FASTDDS_ROLE").as_deref() == Ok("client") {
        return fastdds_call_helper();
    }
    scenario("rmw_fastrtps_cpp", "29");
}

#[test]
fn fastdds_peer_against_nodes_rmw_unset() {
    scenario("unset", "31");
}

/// Not a test of its own: `tests/fastdds/run.sh` runs this test binary with
/// `VSR_FASTDDS_ROLE=client … --exact fastdds_peer_against_nodes_rmw_fastrtps` inside its network
/// namespace. It is the Rust client of
/// the Fast DDS peer's server: a vsr-ros node (mapping from `RMW_IMPLEMENTATION`, so Enhanced)
/// calls `/fastdds_peer/get_gait` (`vsr_msgs/srv/GetGait`) and prints the reply as JSON. It waits
/// with ros2-client's own match tracking (request writer and reply reader both matched), not
/// with the DDS graph: a request written before the writer has matched the server's reader is
/// lost (volatile), and seeing the server on the graph does not mean that. Run any other way it
/// fails.
fn fastdds_call_helper() {
    use std::time::Duration;
    use vsr_msgs::{GetGaitRequest, GetGaitResponse};
    use vsr_ros::{NodeSpec, RosNode};

    assert_eq!(
        std::env::var("VSR_IN_NETNS").as_deref(),
        Ok("1"),
        "only tests/fastdds/run.sh runs this helper"
    );
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("tokio");
    rt.block_on(async {
        let spec = NodeSpec {
            namespace: "/vsr".into(),
            name: "fastdds_test_client".into(),
            parameters: vec![],
        };
        let (mut rn, _) = RosNode::start(&spec, &[]).expect("start the client node");
        let _spin = rn.spawn_spinner().expect("spinner");
        let service = "/fastdds_peer/get_gait";
        let client = rn
            .client::<GetGaitRequest, GetGaitResponse>(service, "vsr_msgs", "GetGait")
            .expect("client");
        tokio::time::timeout(Duration::from_secs(90), client.wait_for_service(&rn.node))
            .await
            .unwrap_or_else(|_| panic!("{service}: no server matched within 90 s"));
        let req = GetGaitRequest {
            terrain: "spiky".into(),
        };
        let resp = tokio::time::timeout(Duration::from_secs(30), client.async_call_service(req))
            .await
            .unwrap_or_else(|_| panic!("{service}: no reply within 30 s"))
            .unwrap_or_else(|e| panic!("{service}: call failed: {e:?}"));
        println!("{}", serde_json::to_string_pretty(&resp).expect("json"));
    });
}
