//! What the three nodes share: failure responses, the `StoreArchive` service, and the pool of
//! sim nodes that batches are spread over.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Duration;

use ros2_client::{Client, Message, Name, Node, ServiceMapping, ServiceTypeName};
use tokio::sync::Mutex;
use vsr_msgs::{
    EvaluateRequest, EvaluateResponse, Gait, GetArchiveResponse, GetGaitResponse,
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

pub use vsr_msgs::{StoreArchiveRequest, StoreArchiveResponse};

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

/// How long a sim node that failed or timed out is skipped (doubled on every further failure).
const SUSPECT_BASE: Duration = Duration::from_secs(10);
/// The longest a failed sim node is skipped.
const SUSPECT_MAX: Duration = Duration::from_secs(120);
/// How often an evaluation in flight looks at the graph (nodes that left, nodes that joined).
const GRAPH_POLL: Duration = Duration::from_millis(300);

/// Cuts `n` evaluations into contiguous chunks for `nodes` workers: about four chunks per node
/// (so a lost node costs little and a fast node takes more), at least one gait each.
pub fn chunk_ranges(n: usize, nodes: usize) -> Vec<std::ops::Range<usize>> {
    if n == 0 {
        return Vec::new();
    }
    let want = (nodes.max(1) * 4).min(n);
    let size = n.div_ceil(want);
    (0..n).step_by(size).map(|s| s..(s + size).min(n)).collect()
}

/// A sim node that failed: skipped until `until` while others are available.
#[derive(Clone, Copy)]
struct Suspect {
    until: tokio::time::Instant,
    backoff: Duration,
}

/// Spreads evaluation batches over the sim nodes found on the graph (or evaluates in-process).
///
/// Results never depend on which node evaluated what: every evaluation is a pure function of
/// (genes, terrain, episode length), the batch is cut into contiguous chunks that idle nodes take
/// from a queue (one request in flight per node), and the answers are put back by index. A chunk
/// whose node fails, times out (`chunk_timeout` + `per_gait_timeout` × gaits) or leaves the graph
/// goes back to the queue for the other nodes; a chunk's result is accepted once, so no
/// evaluation is lost or counted twice. A failed node is skipped for a while (backoff), and nodes
/// that join while a batch runs take work at once.
pub struct SimPool {
    node: Arc<Mutex<Node>>,
    context: ros2_client::Context,
    mapping: ServiceMapping,
    clients: Mutex<BTreeMap<String, Arc<EvalClient>>>,
    suspects: Mutex<BTreeMap<String, Suspect>>,
    stats: Mutex<PoolStats>,
    /// Evaluate in-process instead of through sim nodes.
    pub in_process: bool,
    /// Fixed part of the timeout of one chunk.
    pub chunk_timeout: Duration,
    /// Allowance per gait of a chunk, added to `chunk_timeout`.
    pub per_gait_timeout: Duration,
    /// How long to wait for a first sim node.
    pub discover_timeout: Duration,
    shutdown: Shutdown,
}

/// What a pool has done so far (for logs and tests).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PoolStats {
    /// Gaits evaluated per sim node (accepted results only).
    pub per_node: BTreeMap<String, u64>,
    /// Chunks re-queued after a failure, a timeout or a node leaving.
    pub resent_chunks: u64,
}

/// How one chunk request ended.
enum ChunkEnd {
    Done(Vec<vsr_msgs::Evaluation>),
    /// The node answered `ok = false`: the request itself is bad (not retried).
    Refused(String),
    /// Timeout, transport error, wrong answer, or the node left the graph.
    Failed(String),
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
            suspects: Mutex::new(BTreeMap::new()),
            stats: Mutex::new(PoolStats::default()),
            in_process,
            chunk_timeout: Duration::from_secs(5),
            per_gait_timeout: Duration::from_secs(2),
            discover_timeout: Duration::from_secs(20),
            shutdown,
        }
    }

    /// The DDS context.
    pub fn context(&self) -> &ros2_client::Context {
        &self.context
    }

    /// Work done so far.
    pub async fn stats(&self) -> PoolStats {
        self.stats.lock().await.clone()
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

    /// The ready nodes to give work to: the ones not suspected, or, if every node is suspected,
    /// all of them (a suspect may have recovered; there is nobody else).
    async fn usable(&self, ready: &[(String, Arc<EvalClient>)]) -> Vec<(String, Arc<EvalClient>)> {
        let now = tokio::time::Instant::now();
        let suspects = self.suspects.lock().await;
        let fine: Vec<_> = ready
            .iter()
            .filter(|(n, _)| suspects.get(n).is_none_or(|s| s.until <= now))
            .cloned()
            .collect();
        if fine.is_empty() {
            ready.to_vec()
        } else {
            fine
        }
    }

    async fn suspect(&self, name: &str) {
        let mut s = self.suspects.lock().await;
        let backoff = s
            .get(name)
            .map(|p| (p.backoff * 2).min(SUSPECT_MAX))
            .unwrap_or(SUSPECT_BASE);
        s.insert(
            name.to_string(),
            Suspect {
                until: tokio::time::Instant::now() + backoff,
                backoff,
            },
        );
    }

    /// Waits (up to `discover_timeout`) until at least one sim node is ready.
    async fn wait_for_nodes(&self) -> Result<Vec<(String, Arc<EvalClient>)>, String> {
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
        Ok(pool)
    }

    /// Evaluates `genes` on `terrain` for `duration_s` seconds; one result per gene vector, in
    /// order.
    pub async fn evaluate(
        &self,
        terrain: &str,
        duration_s: f64,
        genes: &[Vec<f64>],
    ) -> Result<Vec<vsr_msgs::Evaluation>, String> {
        use futures::stream::{FuturesUnordered, StreamExt};
        use std::collections::{HashMap, VecDeque};

        if genes.is_empty() {
            return Ok(Vec::new());
        }
        if self.in_process {
            return evaluate_in_process(terrain, duration_s, genes).await;
        }
        let mut ready = self.wait_for_nodes().await?;
        let ranges = chunk_ranges(genes.len(), ready.len());
        let mut queue: VecDeque<usize> = (0..ranges.len()).collect();
        let mut results: Vec<Option<vsr_msgs::Evaluation>> = vec![None; genes.len()];
        let mut remaining = ranges.len();
        let mut inflight = FuturesUnordered::new();
        // node → (chunk, abort handle) of its request in flight.
        let mut busy: HashMap<String, (usize, futures::future::AbortHandle)> = HashMap::new();
        let mut idle_since: Option<tokio::time::Instant> = None;
        while remaining > 0 {
            if self.shutdown.is_triggered() {
                return Err("shutting down".into());
            }
            for (name, client) in self.usable(&ready).await {
                if busy.contains_key(&name) {
                    continue;
                }
                let Some(ci) = queue.pop_front() else { break };
                let range = ranges[ci].clone();
                let req = EvaluateRequest {
                    terrain: terrain.to_string(),
                    duration: duration_s,
                    gaits: genes[range.clone()]
                        .iter()
                        .map(|g| Gait {
                            genes: g.clone(),
                            ..Default::default()
                        })
                        .collect(),
                };
                let timeout = self.chunk_timeout + self.per_gait_timeout * range.len() as u32;
                let (abort, reg) = futures::future::AbortHandle::new_pair();
                busy.insert(name.clone(), (ci, abort));
                let tag = name.clone();
                let call = async move {
                    let n = range.len();
                    match vsr_ros::client::call(client.as_ref(), &name, req, timeout).await {
                        Ok(r) if r.ok && r.results.len() == n => ChunkEnd::Done(r.results),
                        Ok(r) if !r.ok => ChunkEnd::Refused(format!("{name}: {}", r.message)),
                        Ok(r) => ChunkEnd::Failed(format!(
                            "{name}: {} results for {n} gaits",
                            r.results.len()
                        )),
                        Err(e) => ChunkEnd::Failed(e.to_string()),
                    }
                };
                inflight.push(async move {
                    let end = futures::future::Abortable::new(call, reg)
                        .await
                        .unwrap_or_else(|_| ChunkEnd::Failed("left the graph".into()));
                    (tag, ci, end)
                });
            }
            if inflight.is_empty() {
                // Work is queued but no node can take it: wait for one to (re)appear.
                let since = *idle_since.get_or_insert_with(tokio::time::Instant::now);
                if since.elapsed() > self.discover_timeout {
                    return Err(format!(
                        "{} of {} evaluations not done: no sim node answered within {:?}",
                        queue.iter().map(|&c| ranges[c].len()).sum::<usize>(),
                        genes.len(),
                        self.discover_timeout
                    ));
                }
                tokio::time::sleep(Duration::from_millis(250)).await;
                ready = self.refresh().await;
                continue;
            }
            idle_since = None;
            tokio::select! {
                Some((name, ci, end)) = inflight.next() => {
                    busy.remove(&name);
                    match end {
                        ChunkEnd::Done(part) => {
                            let range = ranges[ci].clone();
                            let n = part.len() as u64;
                            for (i, e) in range.zip(part) {
                                results[i] = Some(e);
                            }
                            remaining -= 1;
                            *self.stats.lock().await.per_node.entry(name.clone()).or_default() += n;
                            self.suspects.lock().await.remove(&name);
                        }
                        ChunkEnd::Refused(m) => return Err(m),
                        ChunkEnd::Failed(m) => {
                            tracing::warn!(
                                "{name}: chunk {}..{} failed ({m}); re-sending it to the others",
                                ranges[ci].start,
                                ranges[ci].end
                            );
                            self.stats.lock().await.resent_chunks += 1;
                            self.suspect(&name).await;
                            queue.push_front(ci);
                        }
                    }
                }
                _ = tokio::time::sleep(GRAPH_POLL) => {
                    let on_graph = self.discovered();
                    for (name, (_, abort)) in &busy {
                        if !on_graph.contains(name) {
                            abort.abort();
                        }
                    }
                    ready = self.refresh().await;
                }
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

/// The subscriptions of a node that follows the terrain reports on [`names::TERRAIN`]: the
/// launcher publishes its report latched, once, so a transient-local reader gets it however late
/// the node starts (or restarts); `vsr call report-terrain` and ROS tools publish volatile, which
/// DDS matches only with a volatile reader. So two readers, and each report is taken once.
pub struct TerrainReports {
    latched: ros2_client::Subscription<vsr_msgs::TerrainReport>,
    volatile: ros2_client::Subscription<vsr_msgs::TerrainReport>,
}

impl TerrainReports {
    /// Subscribes `rn` to the terrain reports.
    pub fn subscribe(rn: &mut vsr_ros::RosNode) -> anyhow::Result<TerrainReports> {
        let sub = |rn: &mut vsr_ros::RosNode, q: &ros2_client::QosProfile| {
            rn.subscription::<vsr_msgs::TerrainReport>(
                names::TERRAIN,
                "vsr_msgs",
                "TerrainReport",
                q,
            )
        };
        Ok(TerrainReports {
            latched: sub(rn, &qos::latched())?,
            volatile: sub(rn, &qos::ros_default())?,
        })
    }

    /// Every report once, in arrival order: the readers of one topic see each other's samples
    /// (one cache per topic), so a report is dropped when its publisher and sequence number have
    /// been seen.
    pub fn stream(
        &self,
    ) -> impl futures::Stream<Item = Result<vsr_msgs::TerrainReport, String>> + '_ {
        use futures::StreamExt;
        let mut seen = std::collections::HashSet::new();
        futures::stream::select(self.latched.async_stream(), self.volatile.async_stream())
            .filter_map(move |item| {
                let out = match item {
                    Ok((r, info)) => seen
                        .insert((info.publisher_gid(), info.sequence_number()))
                        .then_some(Ok(r)),
                    Err(e) => Some(Err(format!("{e}"))),
                };
                std::future::ready(out)
            })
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
    fn chunks_cover_the_batch_once_in_order() {
        for n in [1usize, 2, 5, 19, 20, 21, 100] {
            for nodes in [1usize, 2, 3, 4, 16] {
                let r = chunk_ranges(n, nodes);
                let flat: Vec<usize> = r.iter().flat_map(|c| c.clone()).collect();
                assert_eq!(flat, (0..n).collect::<Vec<_>>(), "n={n} nodes={nodes}");
                assert!(r.iter().all(|c| !c.is_empty()));
                assert!(r.len() <= (4 * nodes).max(1));
            }
        }
        assert!(chunk_ranges(0, 3).is_empty());
    }

    #[test]
    fn failures_carry_the_message() {
        let r = GetGaitResponse::failure("unknown terrain".into());
        assert!(!r.ok && r.message == "unknown terrain");
    }
}
