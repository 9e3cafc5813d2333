//! `vsr call` (`vsr_nodes::node::run_call`) against the three nodes, Rust to Rust with the
//! Enhanced service mapping (the ROS default). The test re-runs itself inside a private network
//! namespace (`tests/interop/in_netns.sh`, loopback only), starts a sim node, the optimiser and
//! the repertoire as child processes (each also exits by itself after `VSR_RUN_SECS`), and calls
//! every service: bad requests must fail with a message naming the problem, good ones succeed;
//! the first `get-gait` on the empty store is served through the repertoire's bootstrap
//! optimisation. Also, on the same nodes:
//! * `store-archive` with archives the repertoire must refuse (bad genes, no elites), after which
//!   it still serves and its store is byte for byte unchanged, and a good one;
//! * jobs queued with `wait = false`: the progress topic says `done` only once the archive is
//!   stored, and a job whose archive cannot be stored (a second optimiser whose store service
//!   is remapped to nowhere) ends with a failed progress message and an error in its log;
//! * the parameter services of a running node: `set_parameters` with a new value is refused with
//!   the reason (parameters are read at start-up), and Cyclone-style (mapping mismatch) requests
//!   to them are logged once, with a hint, while the node keeps serving.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use vsr_msgs::OptimisationProgress;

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
    command(exe, args)
        .spawn()
        .unwrap_or_else(|e| panic!("{exe}: {e}"))
}

/// Like [`spawn`], with the node's stderr (its log) in `log`.
fn spawn_logged(exe: &str, args: &[&str], log: &Path) -> Child {
    let f = std::fs::File::create(log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
    command(exe, args)
        .stderr(Stdio::from(f))
        .spawn()
        .unwrap_or_else(|e| panic!("{exe}: {e}"))
}

fn command(exe: &str, args: &[&str]) -> Command {
    let mut c = Command::new(exe);
    c.args(args)
        .env("VSR_RUN_SECS", "170")
        .env("VSR_SERVICE_MAPPING", "enhanced")
        .env("ROS_DOMAIN_ID", "25")
        .env("VSR_LOOPBACK_ONLY", "1")
        .env_remove("RUST_LOG");
    c
}

/// Every file of a directory with its bytes, by name.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("dir")
        .filter_map(|e| e.ok())
        .map(|e| {
            let bytes = std::fs::read(e.path()).expect("read");
            (e.file_name().to_string_lossy().into_owned(), bytes)
        })
        .collect();
    v.sort();
    v
}

/// Collects every message on `/vsr/optimisation_progress` (its own node, thread and runtime,
/// so that `run_call`'s runtimes stay independent of it).
fn progress_listener() -> Arc<Mutex<Vec<OptimisationProgress>>> {
    use futures::StreamExt;
    let seen = Arc::new(Mutex::new(Vec::new()));
    let out = Arc::clone(&seen);
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .expect("tokio");
        rt.block_on(async move {
            let spec = vsr_ros::NodeSpec {
                namespace: "/vsr".into(),
                name: "call_test_progress".into(),
                parameters: vec![],
            };
            let (mut rn, _) = vsr_ros::RosNode::start(&spec, &[]).expect("listener node");
            let sub = rn
                .subscription::<OptimisationProgress>(
                    "/vsr/optimisation_progress",
                    "vsr_msgs",
                    "OptimisationProgress",
                    &vsr_ros::qos::ros_default(),
                )
                .expect("subscription");
            let _spin = rn.spawn_spinner().expect("spinner");
            let stream = sub.async_stream();
            futures::pin_mut!(stream);
            while let Some(item) = stream.next().await {
                if let Ok((p, _)) = item {
                    out.lock().expect("progress").push(p);
                }
            }
        });
    });
    seen
}

/// Waits (up to `secs`) for the last progress message (`done`) of a job on `terrain`, and
/// returns every message of that job.
fn job_progress(
    seen: &Mutex<Vec<OptimisationProgress>>,
    terrain: &str,
    secs: u64,
) -> Vec<OptimisationProgress> {
    let end = Instant::now() + Duration::from_secs(secs);
    loop {
        let job: Vec<OptimisationProgress> = seen
            .lock()
            .expect("progress")
            .iter()
            .filter(|p| p.terrain == terrain)
            .cloned()
            .collect();
        if job.iter().any(|p| p.done) || Instant::now() > end {
            return job;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The parameter services of the running sim node `/vsr/sim_7` (started with
/// `episode_s:=2.0`): `set_parameters` (Enhanced, as `ros2 param set` on rmw_fastrtps_cpp) with a
/// new value is refused with the reason, the same value is accepted and the value stays; then
/// three `get_parameters` requests in the Cyclone mapping (what `ros2 param get` on
/// rmw_cyclonedds_cpp sends) get no reply.
fn parameter_services() {
    use ros2_client::parameters::raw;
    use ros2_client::rcl_interfaces::{
        GetParametersRequest, GetParametersResponse, SetParametersRequest, SetParametersResponse,
    };
    use ros2_client::{Name, Parameter, ParameterValue, ServiceMapping, ServiceTypeName};

    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("tokio");
    rt.block_on(async {
        let spec = vsr_ros::NodeSpec {
            namespace: "/vsr".into(),
            name: "call_test_params".into(),
            parameters: vec![],
        };
        let (mut rn, _) = vsr_ros::RosNode::start(&spec, &[]).expect("params node");
        let _spin = rn.spawn_spinner().expect("spinner");
        let set = rn
            .client::<SetParametersRequest, SetParametersResponse>(
                "/vsr/sim_7/set_parameters",
                "rcl_interfaces",
                "SetParameters",
            )
            .expect("client");
        let get = rn
            .client::<GetParametersRequest, GetParametersResponse>(
                "/vsr/sim_7/get_parameters",
                "rcl_interfaces",
                "GetParameters",
            )
            .expect("client");
        // The library's wait (ros2-client's match tracking, or the graph plus a grace): the
        // match tracking alone can miss a match on a busy graph (seen once in CI: not matched
        // within 30 s while sim_7 served).
        let wait = Duration::from_secs(30);
        let (ctx, node) = (&rn.context, &rn.node);
        let name = "/vsr/sim_7/set_parameters";
        vsr_ros::client::wait_for_service(&set, node, ctx, name, wait)
            .await
            .unwrap_or_else(|e| panic!("{name}: not matched: {e}"));
        let name = "/vsr/sim_7/get_parameters";
        vsr_ros::client::wait_for_service(&get, node, ctx, name, wait)
            .await
            .unwrap_or_else(|e| panic!("{name}: not matched: {e}"));
        let set_to = |v: f64| SetParametersRequest {
            parameter: vec![raw::Parameter::from(Parameter {
                name: "episode_s".into(),
                value: ParameterValue::Double(v),
            })],
        };
        let call = |req| {
            let set = &set;
            async move {
                tokio::time::timeout(Duration::from_secs(15), set.async_call_service(req))
                    .await
                    .expect("set_parameters: no reply within 15 s")
                    .expect("set_parameters call")
            }
        };
        let r = call(set_to(3.0)).await;
        assert_eq!(r.results.len(), 1);
        assert!(!r.results[0].successful, "a new value must be refused");
        assert!(
            r.results[0].reason.contains("read at start-up")
                && r.results[0]
                    .reason
                    .ends_with("restart the node with --ros-args -p episode_s:=3.0"),
            "reason: {:?}",
            r.results[0].reason
        );
        let r = call(set_to(2.0)).await;
        assert!(r.results[0].successful, "the same value is fine: {r:?}");
        let g = tokio::time::timeout(
            Duration::from_secs(15),
            get.async_call_service(GetParametersRequest {
                names: vec!["episode_s".into()],
            }),
        )
        .await
        .expect("get_parameters: no reply")
        .expect("get_parameters call");
        assert_eq!(
            g.values
                .into_iter()
                .map(ParameterValue::from)
                .collect::<Vec<_>>(),
            vec![ParameterValue::Double(2.0)]
        );

        // What `ros2 param get` on rmw_cyclonedds_cpp sends: the Cyclone mapping.
        let cyc = rn
            .node
            .create_client::<GetParametersRequest, GetParametersResponse>(
                ServiceMapping::Cyclone,
                &Name::parse("/vsr/sim_7/get_parameters").expect("name"),
                &ServiceTypeName::new("rcl_interfaces", "GetParameters"),
                vsr_ros::qos::services(),
                vsr_ros::qos::services(),
            )
            .expect("Cyclone client");
        vsr_ros::client::wait_for_service(
            &cyc,
            &rn.node,
            &rn.context,
            "/vsr/sim_7/get_parameters",
            Duration::from_secs(30),
        )
        .await
        .expect("Cyclone-style client not matched within 30 s");
        for _ in 0..3 {
            let req = GetParametersRequest {
                names: vec!["episode_s".into()],
            };
            let r = tokio::time::timeout(Duration::from_secs(2), cyc.async_call_service(req)).await;
            assert!(r.is_err(), "a Cyclone-style request got a reply: {r:?}");
        }
    });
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
            .arg("300")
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
    std::env::remove_var("RUST_LOG");
    let store = std::env::temp_dir().join(format!("vsr-call-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&store);
    let work = std::env::temp_dir().join(format!("vsr-call-work-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).expect("work dir");
    let store_arg = format!("store:={}", store.display());
    let sim_log = work.join("sim_7.err");
    let orphan_log = work.join("optimiser_orphan.err");
    let _nodes = Nodes(vec![
        spawn_logged(
            env!("CARGO_BIN_EXE_sim_node"),
            &["--id", "7", "--ros-args", "-p", "episode_s:=2.0"],
            &sim_log,
        ),
        spawn(
            env!("CARGO_BIN_EXE_optimiser_node"),
            &["--ros-args", "-p", "episode_s:=2.0"],
        ),
        spawn(
            env!("CARGO_BIN_EXE_repertoire_node"),
            &["--ros-args", "-p", &store_arg, "-p", "bootstrap_budget:=20"],
        ),
        // An optimiser that can never store: its store_archive client goes nowhere.
        spawn_logged(
            env!("CARGO_BIN_EXE_optimiser_node"),
            &[
                "--ros-args",
                "-r",
                "__node:=optimiser_orphan",
                "-r",
                "/vsr/repertoire/store_archive:=/vsr/nowhere/store_archive",
                "-p",
                "in_process:=true",
                "-p",
                "episode_s:=1.0",
                "-p",
                "store_timeout_s:=2.0",
            ],
            &orphan_log,
        ),
    ]);
    let progress = progress_listener();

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
    let before = snapshot(&store);
    assert_eq!(
        before.len(),
        2,
        "the bootstrap archive and the explicit one are stored"
    );

    // store-archive: archives the repertoire must refuse change nothing, not even an archive of
    // the same id, and the node keeps serving.
    let existing = before[0].0.trim_end_matches(".json").to_string();
    let arch = |genome: &[f64], elites: bool| {
        let mut a =
            optim::GridArchive::new(&[10, 10], &[(0.0, 1.4), (0.0, 0.14)], optim::CellRule::Qdpy)
                .expect("archive");
        if elites {
            a.add(genome, 1.0, &[0.3, 0.01], 1).expect("add");
        }
        a.to_json()
    };
    let bad_genes = work.join("genes7.json");
    std::fs::write(&bad_genes, arch(&[7.0, 0.5, 0.5, 0.5, 0.5], true)).expect("write");
    let short = work.join("short.json");
    std::fs::write(&short, arch(&[0.5], true)).expect("write");
    let empty = work.join("empty.json");
    std::fs::write(&empty, arch(&[], false)).expect("write");
    let (bad_genes, short, empty) = (
        bad_genes.to_string_lossy().into_owned(),
        short.to_string_lossy().into_owned(),
        empty.to_string_lossy().into_owned(),
    );
    let store_cmd = |file: &str, extra: &[&str]| -> Vec<String> {
        ["store-archive", "--file", file, "--terrain", "flat"]
            .iter()
            .chain(extra)
            .map(|s| s.to_string())
            .collect()
    };
    let fails_with_owned = |words: Vec<String>, needle: &str| {
        let w: Vec<&str> = words.iter().map(String::as_str).collect();
        fails_with(&w, needle);
    };
    fails_with_owned(
        store_cmd(&bad_genes, &[]),
        "gene 0 (amplitude) = 7 is outside [0, 1]",
    );
    fails_with_owned(
        store_cmd(&bad_genes, &["--id", &existing]),
        "is outside [0, 1]",
    );
    fails_with_owned(store_cmd(&short, &[]), "expected 5 genes");
    fails_with_owned(store_cmd(&empty, &[]), "no elites");
    fails_with(
        &["store-archive", "--file", &bad_genes],
        "--terrain is needed",
    );
    succeeds(&["list-archives"]);
    succeeds(&["get-gait", "--terrain", "flat"]);
    assert_eq!(
        snapshot(&store),
        before,
        "a refused archive changed the store"
    );
    // A good one: a copy of a stored archive under a new id.
    let copy = store.join(&before[0].0).to_string_lossy().into_owned();
    succeeds(&["store-archive", "--file", &copy, "--id", "imported"]);
    succeeds(&["get-archive", "--id", "imported"]);

    // Queued jobs (wait = false): `done` only once the archive is in the store.
    succeeds(&[
        "optimise",
        "--terrain",
        "longspikes",
        "--budget",
        "10",
        "--batch",
        "5",
        "--no-wait",
    ]);
    let job = job_progress(&progress, "longspikes", 90);
    let last = job.last().expect("no progress for the longspikes job");
    assert!(
        last.done
            && last.message.starts_with("done: ")
            && job.iter().filter(|p| p.done).count() == 1,
        "longspikes job: {job:?}"
    );
    assert!(
        std::fs::read_dir(&store)
            .expect("store")
            .filter_map(|e| e.ok())
            .any(|e| e.file_name().to_string_lossy().starts_with("longspikes-")),
        "progress said done before the archive was stored"
    );
    assert!(
        job.iter().any(|p| !p.done && p.message == "storing"),
        "{job:?}"
    );
    // ... and one whose archive cannot be stored ends failed, on the topic and in the log.
    succeeds(&[
        "optimise",
        "--terrain",
        "valley",
        "--budget",
        "10",
        "--batch",
        "5",
        "--no-wait",
        "--ros-args",
        "-r",
        "/vsr/optimiser/optimise:=/vsr/optimiser_orphan/optimise",
    ]);
    let job = job_progress(&progress, "valley", 60);
    let last = job.last().expect("no progress for the valley job");
    assert!(
        last.done
            && last
                .message
                .starts_with("failed: optimised, but NOT stored")
            && job.iter().filter(|p| p.done).count() == 1,
        "valley job: {job:?}"
    );
    let log = std::fs::read_to_string(&orphan_log).expect("orphan log");
    assert!(
        log.lines().any(|l| l.contains("ERROR")
            && l.contains("failed: optimised, but NOT stored")
            && l.contains("wait=false")),
        "the failed queued job is not in the optimiser's log:\n{log}"
    );

    // Parameters of a running node, then a mapping mismatch on its parameter services.
    parameter_services();
    succeeds(&[
        "evaluate",
        "--sim",
        "7",
        "--terrain",
        "flat",
        "--duration",
        "1",
        "--genes",
        "0.5,0.5,0.5,0.5,0.5",
    ]);
    std::thread::sleep(Duration::from_millis(500));
    let log = std::fs::read_to_string(&sim_log).expect("sim log");
    let hints: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("cannot decode a request"))
        .collect();
    assert!(
        hints.len() == 1
            && hints[0].contains("get_parameters")
            && hints[0].contains("mapping mismatch?")
            && hints[0].contains("WARN"),
        "want one warning with a mapping hint for 3 Cyclone-style requests, got {hints:?}\n{log}"
    );
    assert_eq!(
        log.matches("GetParameter request error").count(),
        1,
        "ros2-client's own per-request warning is not reduced to one:\n{log}"
    );
    println!("mapping mismatch, logged once: {}", hints[0]);
    assert_eq!(
        snapshot(&store).len(),
        4,
        "bootstrap, explicit, imported, longspikes"
    );
    let _ = std::fs::remove_dir_all(&store);
    let _ = std::fs::remove_dir_all(&work);
}
