//! What the three nodes share: failure responses, the `StoreArchive` service, and the pool of
//! sim nodes that batches are spread over.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use ros2_client::{Client, Message, Name, Node, ServiceMapping, ServiceTypeName};
use serde::{Deserialize, Serialize};
use tokio::sync::Mutex;
use vsr_msgs::{
    ArchiveSummary, EvaluateRequest, EvaluateResponse, Gait, GetArchiveResponse, GetGaitResponse,
    ListArchivesResponse, OptimiseResponse, RunGaitResponse,
};
use vsr_ros::{graph, qos, Shutdown};

use super::engine;

/// A service response that can carry a failure (`ok = false`, `message`).
pub trait Failure {
    /// The response for a request that could not be served.
    fn failure(message: String) -> Self;
}

macro_rules! failure {
    ($($t:ty),*) => {$(
        impl Failure for $t {
            fn failure(message: String) -> Self {
                Self { ok: false, message, ..Default::default() }
            }
        }
    )*};
}
failure!(
    EvaluateResponse,
    OptimiseResponse,
    GetGaitResponse,
    ListArchivesResponse,
    GetArchiveResponse,
    StoreArchiveResponse
);

impl Failure for RunGaitResponse {
    fn failure(message: String) -> Self {
        Self { ok: false, message }
    }
}

/// Request of `vsr_msgs/srv/StoreArchive` (optimiser → repertoire): a finished archive.
///
/// ```text
/// string id
/// string terrain
/// string algorithm
/// uint64 seed
/// uint64 evaluations
/// float64 episode_s
/// string archive_json
/// ---
/// bool ok
/// string message
/// ArchiveSummary summary
/// ```
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StoreArchiveRequest {
    /// Archive id (file-name safe).
    pub id: String,
    /// Canonical training terrain name.
    pub terrain: String,
    /// Algorithm.
    pub algorithm: String,
    /// Seed.
    pub seed: u64,
    /// Evaluations spent.
    pub evaluations: u64,
    /// Episode length, s.
    pub episode_s: f64,
    /// `optim::GridArchive::to_json`.
    pub archive_json: String,
}
impl Message for StoreArchiveRequest {}

/// Response of `vsr_msgs/srv/StoreArchive`.
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct StoreArchiveResponse {
    /// Success.
    pub ok: bool,
    /// Error or status.
    pub message: String,
    /// Summary of the stored archive.
    pub summary: ArchiveSummary,
}
impl Message for StoreArchiveResponse {}

/// Service names of the suite.
pub mod names {
    /// Prefix of sim node evaluate services (`/vsr/sim_<id>/evaluate`).
    pub const SIM_PREFIX: &str = "/vsr/sim_";
    /// Suffix of sim node evaluate services.
    pub const SIM_SUFFIX: &str = "/evaluate";
    /// The optimiser's service.
    pub const OPTIMISE: &str = "/vsr/optimiser/optimise";
    /// The repertoire's services.
    pub const GET_GAIT: &str = "/vsr/repertoire/get_gait";
    /// List archives.
    pub const LIST_ARCHIVES: &str = "/vsr/repertoire/list_archives";
    /// Get one archive.
    pub const GET_ARCHIVE: &str = "/vsr/repertoire/get_archive";
    /// Store an archive (optimiser → repertoire).
    pub const STORE_ARCHIVE: &str = "/vsr/repertoire/store_archive";
    /// Topics.
    pub const GAIT: &str = "/vsr/gait";
    /// Terrain reports.
    pub const TERRAIN: &str = "/vsr/terrain";
    /// Live robot state.
    pub const ROBOT_STATE: &str = "/vsr/robot_state";
    /// RViz markers.
    pub const MARKERS: &str = "/vsr/markers";
    /// Optimisation progress.
    pub const PROGRESS: &str = "/vsr/optimisation_progress";
}

type EvalClient = Client<EvaluateRequest, EvaluateResponse>;

/// Spreads evaluation batches over the sim nodes found on the graph (or evaluates in-process).
///
/// Results never depend on which node evaluated what: every evaluation is a pure function of
/// (genes, terrain, episode length), the batch is cut into contiguous chunks, and the answers are
/// put back by index. A chunk whose node fails or times out is re-sent to the next node; a result
/// is used exactly once.
pub struct SimPool {
    node: Arc<Mutex<Node>>,
    context: ros2_client::Context,
    mapping: ServiceMapping,
    clients: Mutex<BTreeMap<String, Arc<EvalClient>>>,
    /// Evaluate in-process instead of through sim nodes.
    pub in_process: bool,
    /// Timeout of one chunk.
    pub chunk_timeout: Duration,
    /// How long to wait for a first sim node.
    pub discover_timeout: Duration,
    shutdown: Shutdown,
}

impl SimPool {
    /// A pool using `node` (after its fixed entities and Spinner were created).
    pub fn new(
        node: Arc<Mutex<Node>>,
        context: ros2_client::Context,
        mapping: ServiceMapping,
        in_process: bool,
        shutdown: Shutdown,
    ) -> Self {
        SimPool {
            node,
            context,
            mapping,
            clients: Mutex::new(BTreeMap::new()),
            in_process,
            chunk_timeout: Duration::from_secs(120),
            discover_timeout: Duration::from_secs(20),
            shutdown,
        }
    }

    /// The DDS context.
    pub fn context(&self) -> &ros2_client::Context {
        &self.context
    }

    /// Sim node evaluate services currently on the graph.
    pub fn discovered(&self) -> Vec<String> {
        graph::discovered_services(&self.context, |n| {
            graph::matches_one_segment(n, names::SIM_PREFIX, names::SIM_SUFFIX)
        })
    }

    /// Makes a client for every discovered sim node (waiting until it is matched) and drops the
    /// clients of nodes that left; returns the ready ones, sorted by name.
    async fn refresh(&self) -> Vec<(String, Arc<EvalClient>)> {
        let found = self.discovered();
        let mut clients = self.clients.lock().await;
        clients.retain(|k, _| found.contains(k));
        for name in &found {
            if clients.contains_key(name) {
                continue;
            }
            let Ok(n) = Name::parse(name) else { continue };
            let mut node = self.node.lock().await;
            let c = node.create_client::<EvaluateRequest, EvaluateResponse>(
                self.mapping,
                &n,
                &ServiceTypeName::new("vsr_msgs", "Evaluate"),
                qos::services(),
                qos::services(),
            );
            match c {
                Ok(c) => {
                    let ready = vsr_ros::client::wait_for_service(
                        &c,
                        &node,
                        &self.context,
                        name,
                        Duration::from_secs(10),
                    )
                    .await
                    .is_ok();
                    if ready {
                        tracing::info!("sim node {name} joined the pool");
                        clients.insert(name.clone(), Arc::new(c));
                    } else {
                        tracing::warn!("sim node {name} discovered but not matched within 10 s");
                    }
                }
                Err(e) => tracing::warn!("cannot create a client for {name}: {e:?}"),
            }
        }
        clients
            .iter()
            .map(|(k, v)| (k.clone(), Arc::clone(v)))
            .collect()
    }

    /// Evaluates `genes` on `terrain` for `duration_s` seconds; one result per gene vector.
    pub async fn evaluate(
        &self,
        terrain: &str,
        duration_s: f64,
        genes: &[Vec<f64>],
    ) -> Result<Vec<vsr_msgs::Evaluation>, String> {
        if genes.is_empty() {
            return Ok(Vec::new());
        }
        if self.in_process {
            return evaluate_in_process(terrain, duration_s, genes).await;
        }
        let mut pool = self.refresh().await;
        let deadline = tokio::time::Instant::now() + self.discover_timeout;
        while pool.is_empty() {
            if tokio::time::Instant::now() >= deadline || self.shutdown.is_triggered() {
                return Err(format!(
                    "no sim node found on the graph (services {}*{}) within {:?}; start a sim \
                     node or set the parameter in_process:=true",
                    names::SIM_PREFIX,
                    names::SIM_SUFFIX,
                    self.discover_timeout
                ));
            }
            tokio::time::sleep(Duration::from_millis(250)).await;
            pool = self.refresh().await;
        }
        let k = pool.len().min(genes.len());
        let chunk = genes.len().div_ceil(k);
        let chunks: Vec<(usize, Vec<Vec<f64>>)> = genes
            .chunks(chunk)
            .enumerate()
            .map(|(i, c)| (i * chunk, c.to_vec()))
            .collect();
        let mut results: Vec<Option<vsr_msgs::Evaluation>> = vec![None; genes.len()];
        let tasks = chunks.into_iter().enumerate().map(|(ci, (start, part))| {
            let pool = pool.clone();
            let terrain = terrain.to_string();
            let timeout = self.chunk_timeout;
            async move {
                let req = EvaluateRequest {
                    terrain,
                    duration: duration_s,
                    gaits: part
                        .iter()
                        .map(|g| Gait {
                            genes: g.clone(),
                            ..Default::default()
                        })
                        .collect(),
                };
                let mut last_err = String::new();
                for attempt in 0..pool.len() {
                    let (name, client) = &pool[(ci + attempt) % pool.len()];
                    match vsr_ros::client::call(client.as_ref(), name, req.clone(), timeout).await {
                        Ok(r) if r.ok && r.results.len() == part.len() => {
                            return Ok((start, r.results));
                        }
                        Ok(r) if !r.ok => return Err(format!("{name}: {}", r.message)),
                        Ok(r) => {
                            last_err = format!(
                                "{name}: {} results for {} gaits",
                                r.results.len(),
                                part.len()
                            )
                        }
                        Err(e) => last_err = e.to_string(),
                    }
                    tracing::warn!("chunk at {start} failed ({last_err}); re-sending elsewhere");
                }
                Err(last_err)
            }
        });
        for r in futures::future::join_all(tasks).await {
            let (start, part) = r?;
            for (i, e) in part.into_iter().enumerate() {
                results[start + i] = Some(e);
            }
        }
        results
            .into_iter()
            .enumerate()
            .map(|(i, r)| r.ok_or_else(|| format!("evaluation {i} missing")))
            .collect()
    }
}

/// Evaluates in this process (rayon, on a blocking thread).
pub async fn evaluate_in_process(
    terrain: &str,
    duration_s: f64,
    genes: &[Vec<f64>],
) -> Result<Vec<vsr_msgs::Evaluation>, String> {
    let req = EvaluateRequest {
        terrain: terrain.to_string(),
        duration: duration_s,
        gaits: genes
            .iter()
            .map(|g| Gait {
                genes: g.clone(),
                ..Default::default()
            })
            .collect(),
    };
    let job = engine::validate_evaluate(&req, duration_s, usize::MAX)?;
    tokio::task::spawn_blocking(move || engine::run_eval_job(&job))
        .await
        .map_err(|e| format!("evaluation task failed: {e}"))
}

/// Splits `argv` at `--id N` / `--id=N` (a plain option of the sim node executable).
pub fn take_option(argv: &mut Vec<String>, flag: &str) -> Option<String> {
    let mut i = 0;
    while i < argv.len() {
        if argv[i] == "--ros-args" {
            break;
        }
        if argv[i] == flag && i + 1 < argv.len() {
            let v = argv.remove(i + 1);
            argv.remove(i);
            return Some(v);
        }
        if let Some(v) = argv[i].strip_prefix(&format!("{flag}=")) {
            let v = v.to_string();
            argv.remove(i);
            return Some(v);
        }
        i += 1;
    }
    None
}

/// Waits for a service client's server (bounded), logging when it does not come.
pub async fn wait_service<Req, Resp>(
    client: &Client<Req, Resp>,
    node: &Mutex<Node>,
    context: &ros2_client::Context,
    name: &str,
    timeout: Duration,
) -> bool
where
    Req: Message + 'static,
    Resp: Message + 'static,
{
    let node = node.lock().await;
    match vsr_ros::client::wait_for_service(client, &node, context, name, timeout).await {
        Ok(()) => true,
        Err(e) => {
            tracing::warn!("{e}");
            false
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options() {
        let mut a: Vec<String> = ["--id", "3", "--ros-args", "--id", "9"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(take_option(&mut a, "--id").as_deref(), Some("3"));
        assert_eq!(a, vec!["--ros-args", "--id", "9"]);
        let mut b = vec!["--id=x".to_string()];
        assert_eq!(take_option(&mut b, "--id").as_deref(), Some("x"));
        assert!(b.is_empty());
    }

    #[test]
    fn failures_carry_the_message() {
        let r = GetGaitResponse::failure("unknown terrain".into());
        assert!(!r.ok && r.message == "unknown terrain");
    }
}
