//! The repertoire node `/vsr/repertoire`: keeps archives and serves the gait for a terrain.
//!
//! * `/vsr/repertoire/get_gait` (`vsr_msgs/srv/GetGait`): the best elite over the archives trained
//!   on that terrain (`source = "archive"`); for a terrain with no archive, the paper's transfer
//!   step on demand: every stored elite evaluated on the terrain (sim nodes or in-process, each
//!   archive's own episode length), the best returned (`source = "transfer"`) and cached until a
//!   new archive arrives (`source = "transfer-cached"`);
//! * `/vsr/repertoire/list_archives`, `/vsr/repertoire/get_archive`;
//! * `/vsr/repertoire/store_archive` (from the optimiser; see [`StoreArchiveRequest`]);
//! * on `/vsr/terrain` (`vsr_msgs/TerrainReport`) publishes the chosen gait on `/vsr/gait`
//!   (reliable, transient-local: a sim node that starts later still gets it).
//!
//! Parameters: `store` (directory, default `vsr-store`), `in_process` (false), `eval_timeout_s`
//! (120), `discover_timeout_s` (20), `bootstrap_budget` (0 = off; else a `get_gait` on an empty
//! store first asks the optimiser for a MAP-Elites run of that budget on the requested terrain),
//! `bootstrap_timeout_s` (600), `service_mapping`.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use futures::StreamExt;
use optim::GridArchive;
use ros2_client::{Client, Node, ParameterValue, Publisher};
use sim_core::GeneMapping;
use tokio::sync::Mutex;
use vsr_msgs::{
    Elite, Gait, GetArchiveRequest, GetArchiveResponse, GetGaitRequest, GetGaitResponse,
    ListArchivesRequest, ListArchivesResponse, OptimiseRequest, OptimiseResponse,
};
use vsr_ros::{log::RosLogger, qos, serve, shutdown, NodeSpec, RosNode, Shutdown};

use super::common::{
    names, wait_service, Failure, SimPool, StoreArchiveRequest, StoreArchiveResponse,
};
use super::engine;
use super::store::{valid_id, Store, StoredArchive, FORMAT};

/// The repertoire's state: the store and the transfer cache.
pub struct Repertoire {
    store: Store,
    /// terrain → (elite evaluated there, archive it came from).
    cache: HashMap<String, (Elite, String)>,
    /// Bumped on every stored archive (a transfer computed across a change is not cached).
    generation: u64,
}

impl Repertoire {
    /// Wraps an opened store.
    pub fn new(store: Store) -> Self {
        Repertoire {
            store,
            cache: HashMap::new(),
            generation: 0,
        }
    }
}

fn summary_of(a: &StoredArchive) -> vsr_msgs::ArchiveSummary {
    engine::summary(
        &a.id,
        &a.terrain,
        &a.algorithm,
        a.seed,
        a.evaluations,
        a.created_ns,
        &a.archive,
    )
}

/// Builds a first archive through the optimiser when a gait is asked for and the store holds no
/// elite at all (no archives, or only archives without elites: either way nothing to transfer).
pub struct Bootstrap {
    client: Client<OptimiseRequest, OptimiseResponse>,
    node: Arc<Mutex<Node>>,
    context: ros2_client::Context,
    budget: u32,
    timeout: Duration,
    lock: Mutex<()>,
}

impl Bootstrap {
    /// Runs one optimisation (MAP-Elites, seed 1, batch 20) on `terrain`, unless another request
    /// stored an elite meanwhile.
    async fn run(&self, state: &Mutex<Repertoire>, terrain: &str) -> Result<(), String> {
        let _one_at_a_time = self.lock.lock().await;
        if state.lock().await.store.elite_count() > 0 {
            return Ok(());
        }
        let ready = wait_service(
            &self.client,
            &self.node,
            &self.context,
            names::OPTIMISE,
            Duration::from_secs(10),
        )
        .await;
        if !ready {
            return Err(format!(
                "the store has no elite and no optimiser ({}) answered to build a first archive",
                names::OPTIMISE
            ));
        }
        let req = OptimiseRequest {
            algorithm: "map-elites".into(),
            terrain: terrain.into(),
            budget: self.budget,
            batch_size: 20,
            seed: 1,
            wait: true,
        };
        match vsr_ros::client::call(&self.client, names::OPTIMISE, req, self.timeout).await {
            Ok(r) if r.ok => Ok(()),
            Ok(r) => Err(format!(
                "the first-archive optimisation failed: {}",
                r.message
            )),
            Err(e) => Err(format!("the first-archive optimisation failed: {e}")),
        }
    }
}

/// `get_gait`: from the archive for that terrain, the cache, or a transfer; with `boot`, a store
/// without any elite is first filled by an optimisation on the requested terrain.
pub async fn get_gait(
    state: &Mutex<Repertoire>,
    pool: &SimPool,
    boot: Option<&Bootstrap>,
    terrain: &str,
) -> GetGaitResponse {
    let t = match engine::parse_terrain(terrain) {
        Ok(t) => t,
        Err(m) => return GetGaitResponse::failure(m),
    };
    let name = t.name().to_string();
    let (candidates, generation) = {
        let st = state.lock().await;
        if let Some((a, e)) = st.store.best_for(&name) {
            return GetGaitResponse {
                ok: true,
                message: format!("best of {} elites trained on {name}", a.archive.len()),
                elite: engine::elite_msg(e, GeneMapping::default()),
                source: "archive".into(),
                archive_id: a.id.clone(),
            };
        }
        if let Some((e, id)) = st.cache.get(&name) {
            return GetGaitResponse {
                ok: true,
                message: format!("transfer to {name} (cached)"),
                elite: e.clone(),
                source: "transfer-cached".into(),
                archive_id: id.clone(),
            };
        }
        // "No elite at all" (issue 5): archives without elites count as nothing to transfer.
        if st.store.elite_count() == 0 {
            if let Some(b) = boot {
                drop(st);
                if let Err(m) = b.run(state, &name).await {
                    return GetGaitResponse::failure(m);
                }
                return Box::pin(get_gait(state, pool, None, terrain)).await;
            }
            return GetGaitResponse::failure(format!(
                "no archive for {name} and no stored elite at all to transfer from; run an \
                 optimisation first (vsr call optimise --terrain {name})"
            ));
        }
        let c: Vec<(String, f64, optim::Elite)> = st
            .store
            .all()
            .flat_map(|a| {
                a.archive
                    .elites()
                    .map(move |e| (a.id.clone(), a.episode_s, e.clone()))
            })
            .collect();
        (c, st.generation)
    };
    // Evaluate every candidate on the new terrain, grouped by episode length, order kept.
    let mut fitness: Vec<Option<vsr_msgs::Evaluation>> = vec![None; candidates.len()];
    let mut groups: Vec<f64> = candidates.iter().map(|c| c.1).collect();
    groups.sort_by(f64::total_cmp);
    groups.dedup();
    let t0 = std::time::Instant::now();
    for d in groups {
        let idx: Vec<usize> = (0..candidates.len())
            .filter(|&i| candidates[i].1 == d)
            .collect();
        let genes: Vec<Vec<f64>> = idx
            .iter()
            .map(|&i| candidates[i].2.genome.clone())
            .collect();
        match pool.evaluate(terrain, d, &genes).await {
            Ok(r) => {
                for (k, e) in idx.iter().zip(r) {
                    fitness[*k] = Some(e);
                }
            }
            Err(m) => return GetGaitResponse::failure(format!("transfer to {name} failed: {m}")),
        }
    }
    let mut best: Option<(usize, &vsr_msgs::Evaluation)> = None;
    for (i, e) in fitness.iter().enumerate() {
        if let Some(e) = e.as_ref().filter(|e| e.ok && e.fitness.is_finite()) {
            if best.is_none_or(|(_, b)| e.fitness > b.fitness) {
                best = Some((i, e));
            }
        }
    }
    let Some((i, ev)) = best else {
        return GetGaitResponse::failure(format!(
            "transfer to {name}: none of the {} stored elites could be evaluated there",
            candidates.len()
        ));
    };
    let (id, _, src) = &candidates[i];
    let mut elite = engine::elite_msg(src, GeneMapping::default());
    elite.fitness = ev.fitness;
    elite.squish = ev.squish;
    elite.wobble = ev.wobble;
    let mut st = state.lock().await;
    if st.generation == generation {
        st.cache.insert(name.clone(), (elite.clone(), id.clone()));
    }
    GetGaitResponse {
        ok: true,
        message: format!(
            "transfer to {name}: best of {} elites in {:.2} s",
            candidates.len(),
            t0.elapsed().as_secs_f64()
        ),
        elite,
        source: "transfer".into(),
        archive_id: id.clone(),
    }
}

/// `store_archive`: validates and stores an archive ([`Store::put`] refuses an unusable one; file
/// first; nothing is lost on failure).
pub async fn store_archive(
    state: &Mutex<Repertoire>,
    req: StoreArchiveRequest,
) -> StoreArchiveResponse {
    let check = || -> Result<StoredArchive, String> {
        if !valid_id(&req.id) {
            return Err(format!("bad archive id {:?}", req.id));
        }
        let t = engine::parse_terrain(&req.terrain)?;
        let alg = engine::Algorithm::parse(&req.algorithm)?;
        let episode_s = engine::check_duration(req.episode_s)?;
        let archive =
            GridArchive::from_json(&req.archive_json).map_err(|e| format!("archive_json: {e}"))?;
        let created_ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| i64::try_from(d.as_nanos()).unwrap_or(0))
            .unwrap_or(0);
        Ok(StoredArchive {
            format: FORMAT.into(),
            id: req.id.clone(),
            terrain: t.name().to_string(),
            algorithm: alg.name().into(),
            seed: req.seed,
            evaluations: req.evaluations,
            episode_s,
            created_ns,
            archive,
        })
    };
    let a = match check() {
        Ok(a) => a,
        Err(m) => return StoreArchiveResponse::failure(m),
    };
    let summary = summary_of(&a);
    let mut st = state.lock().await;
    match st.store.put(a) {
        Ok(()) => {
            st.cache.clear();
            st.generation += 1;
            StoreArchiveResponse {
                ok: true,
                message: format!("stored {} in {}", summary.id, st.store.dir().display()),
                summary,
            }
        }
        Err(e) => StoreArchiveResponse::failure(format!("cannot store: {e}")),
    }
}

/// `list_archives`.
pub async fn list_archives(state: &Mutex<Repertoire>) -> ListArchivesResponse {
    let st = state.lock().await;
    ListArchivesResponse {
        ok: true,
        message: format!("{} archives", st.store.len()),
        archives: st.store.all().map(summary_of).collect(),
    }
}

/// `get_archive`.
pub async fn get_archive(state: &Mutex<Repertoire>, id: &str) -> GetArchiveResponse {
    let st = state.lock().await;
    match st.store.get(id) {
        Some(a) => GetArchiveResponse {
            ok: true,
            message: String::new(),
            summary: summary_of(a),
            elites: a
                .archive
                .elites()
                .map(|e| engine::elite_msg(e, GeneMapping::default()))
                .collect(),
        },
        None => {
            let known: Vec<&str> = st.store.all().map(|a| a.id.as_str()).collect();
            GetArchiveResponse::failure(format!("no archive with id {id:?} (known: {known:?})"))
        }
    }
}

/// Runs the repertoire node until SIGINT/SIGTERM (or `VSR_RUN_SECS`). `args` excludes the
/// program name.
pub fn run_repertoire(args: Vec<String>) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(repertoire_main(args))
}

async fn repertoire_main(argv: Vec<String>) -> anyhow::Result<()> {
    let spec = NodeSpec {
        namespace: "/vsr".into(),
        name: "repertoire".into(),
        parameters: vec![
            ("store".into(), ParameterValue::String("vsr-store".into())),
            ("in_process".into(), ParameterValue::Boolean(false)),
            ("eval_timeout_s".into(), ParameterValue::Double(120.0)),
            ("discover_timeout_s".into(), ParameterValue::Double(20.0)),
            ("bootstrap_budget".into(), ParameterValue::Integer(0)),
            ("bootstrap_timeout_s".into(), ParameterValue::Double(600.0)),
            (
                "service_mapping".into(),
                ParameterValue::String(String::new()),
            ),
        ],
    };
    let (mut rn, rest) = RosNode::start(&spec, &argv)?;
    anyhow::ensure!(rest.is_empty(), "unknown arguments: {rest:?}");
    let dir = PathBuf::from(rn.param_str("store").unwrap_or("vsr-store"));
    let in_process = rn.param_bool("in_process").unwrap_or(false);
    let eval_timeout = rn.param_f64("eval_timeout_s").unwrap_or(120.0);
    let discover_timeout = rn.param_f64("discover_timeout_s").unwrap_or(20.0);
    let boot_timeout = rn.param_f64("bootstrap_timeout_s").unwrap_or(600.0);
    let boot_budget = rn.param_i64("bootstrap_budget").unwrap_or(0);
    anyhow::ensure!(
        (0..=i64::from(engine::MAX_BUDGET)).contains(&boot_budget),
        "bootstrap_budget {boot_budget} not in [0, {}]",
        engine::MAX_BUDGET
    );
    anyhow::ensure!(
        [eval_timeout, discover_timeout, boot_timeout]
            .iter()
            .all(|v| v.is_finite() && *v > 0.0 && *v < 1e6),
        "eval_timeout_s, discover_timeout_s and bootstrap_timeout_s must be positive seconds"
    );

    let (gg, gg_bad, _) =
        rn.server::<GetGaitRequest, GetGaitResponse>("~/get_gait", "vsr_msgs", "GetGait")?;
    let (la, la_bad, _) = rn.server::<ListArchivesRequest, ListArchivesResponse>(
        "~/list_archives",
        "vsr_msgs",
        "ListArchives",
    )?;
    let (ga, ga_bad, _) = rn.server::<GetArchiveRequest, GetArchiveResponse>(
        "~/get_archive",
        "vsr_msgs",
        "GetArchive",
    )?;
    let (sa, sa_bad, _) = rn.server::<StoreArchiveRequest, StoreArchiveResponse>(
        "~/store_archive",
        "vsr_msgs",
        "StoreArchive",
    )?;
    let gait_pub: Publisher<Gait> =
        rn.publisher(names::GAIT, "vsr_msgs", "Gait", &qos::latched())?;
    let terrain_sub = super::common::TerrainReports::subscribe(&mut rn)?;
    let optimise_client =
        rn.client::<OptimiseRequest, OptimiseResponse>(names::OPTIMISE, "vsr_msgs", "Optimise")?;
    let _spin = rn.spawn_spinner()?;
    let logger = Arc::clone(&rn.logger);

    let (store, bad_files) = Store::open(&dir)?;
    for e in &bad_files {
        logger.warn(format!("store: skipped {e}"));
    }
    logger.info(format!(
        "repertoire up: {} archives in {} ({} skipped), mapping {:?}",
        store.len(),
        dir.display(),
        bad_files.len(),
        rn.mapping
    ));
    let stop = Shutdown::new();
    let mapping = rn.mapping;
    let context = rn.context.clone();
    let node = Arc::new(Mutex::new(rn.node));
    let boot = (boot_budget > 0).then(|| Bootstrap {
        client: optimise_client,
        node: Arc::clone(&node),
        context: context.clone(),
        budget: u32::try_from(boot_budget).unwrap_or(engine::MAX_BUDGET),
        timeout: Duration::from_secs_f64(boot_timeout),
        lock: Mutex::new(()),
    });
    let boot = Arc::new(boot);
    let mut pool = SimPool::new(node, context, mapping, in_process, stop.clone());
    pool.chunk_timeout = Duration::from_secs_f64(eval_timeout);
    pool.discover_timeout = Duration::from_secs_f64(discover_timeout);
    let pool = Arc::new(pool);
    let state = Arc::new(Mutex::new(Repertoire::new(store)));

    let mut tasks = Vec::new();
    {
        let (st, p, lg) = (Arc::clone(&state), Arc::clone(&pool), Arc::clone(&logger));
        let b = Arc::clone(&boot);
        tasks.push(tokio::spawn(serve(
            Arc::new(gg),
            gg_bad,
            Arc::clone(&logger),
            stop.clone(),
            GetGaitResponse::failure,
            move |req: GetGaitRequest| {
                let (st, p, lg) = (Arc::clone(&st), Arc::clone(&p), Arc::clone(&lg));
                let b = Arc::clone(&b);
                async move {
                    let r = get_gait(&st, &p, b.as_ref().as_ref(), &req.terrain).await;
                    log_result(
                        &lg,
                        "get_gait",
                        &req.terrain,
                        r.ok,
                        r.source == "transfer",
                        &r.message,
                    );
                    r
                }
            },
        )));
    }
    {
        let st = Arc::clone(&state);
        tasks.push(tokio::spawn(serve(
            Arc::new(la),
            la_bad,
            Arc::clone(&logger),
            stop.clone(),
            ListArchivesResponse::failure,
            move |_req: ListArchivesRequest| {
                let st = Arc::clone(&st);
                async move { list_archives(&st).await }
            },
        )));
    }
    {
        let (st, lg) = (Arc::clone(&state), Arc::clone(&logger));
        tasks.push(tokio::spawn(serve(
            Arc::new(ga),
            ga_bad,
            Arc::clone(&logger),
            stop.clone(),
            GetArchiveResponse::failure,
            move |req: GetArchiveRequest| {
                let (st, lg) = (Arc::clone(&st), Arc::clone(&lg));
                async move {
                    let r = get_archive(&st, &req.id).await;
                    log_result(&lg, "get_archive", &req.id, r.ok, false, &r.message);
                    r
                }
            },
        )));
    }
    {
        let (st, lg) = (Arc::clone(&state), Arc::clone(&logger));
        tasks.push(tokio::spawn(serve(
            Arc::new(sa),
            sa_bad,
            Arc::clone(&logger),
            stop.clone(),
            StoreArchiveResponse::failure,
            move |req: StoreArchiveRequest| {
                let (st, lg) = (Arc::clone(&st), Arc::clone(&lg));
                async move {
                    let id = req.id.clone();
                    let r = store_archive(&st, req).await;
                    log_result(&lg, "store_archive", &id, r.ok, true, &r.message);
                    r
                }
            },
        )));
    }
    {
        let b = Arc::clone(&boot);
        let (st, p, lg, s) = (
            Arc::clone(&state),
            Arc::clone(&pool),
            Arc::clone(&logger),
            stop.clone(),
        );
        tasks.push(tokio::spawn(async move {
            let stream = terrain_sub.stream();
            futures::pin_mut!(stream);
            loop {
                let item = tokio::select! { _ = s.wait() => break, i = stream.next() => i };
                let Some(item) = item else { break };
                let report = match item {
                    Ok(r) => r,
                    Err(e) => {
                        lg.warn(format!("undecodable message on {}: {e}", names::TERRAIN));
                        continue;
                    }
                };
                let r = get_gait(&st, &p, b.as_ref().as_ref(), &report.terrain).await;
                if r.ok {
                    lg.info(format!(
                        "terrain {}: publishing gait ({}, fitness {:.4})",
                        report.terrain, r.source, r.elite.fitness
                    ));
                    if let Err(e) = gait_pub.publish(r.elite.gait) {
                        lg.warn(format!("cannot publish {}: {e:?}", names::GAIT));
                    }
                } else {
                    lg.warn(format!(
                        "terrain report {:?}: {}",
                        report.terrain, r.message
                    ));
                }
            }
        }));
    }

    let reason = shutdown::wait_for_stop(&stop, shutdown::run_limit_from_env()).await;
    logger.info(format!("repertoire stopping ({reason:?})"));
    for t in tasks {
        let _ = tokio::time::timeout(Duration::from_secs(5), t).await;
    }
    Ok(())
}

/// Rejections at warn; successes at info when `notable` (transfers, stores), else at debug.
fn log_result(lg: &RosLogger, what: &str, arg: &str, ok: bool, notable: bool, msg: &str) {
    if ok && notable {
        lg.info(format!("{what}({arg}): {msg}"));
    } else if ok {
        lg.debug(format!("{what}({arg}): {msg}"));
    } else {
        lg.warn(format!("{what}({arg}) rejected: {msg}"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(id: &str, terrain: &str, json: &str) -> StoreArchiveRequest {
        StoreArchiveRequest {
            id: id.into(),
            terrain: terrain.into(),
            algorithm: "map-elites".into(),
            seed: 1,
            evaluations: 1,
            episode_s: 2.0,
            archive_json: json.into(),
        }
    }

    #[tokio::test]
    async fn bad_store_requests_change_nothing() {
        let dir = std::env::temp_dir().join(format!("vsr-rep-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (store, _) = Store::open(&dir).expect("store");
        let state = Mutex::new(Repertoire::new(store));
        let cfg = engine::eval_config(2.0);
        let mut a = engine::new_archive(&cfg).expect("archive");
        a.add(&[0.5; 5], 1.25, &[0.3, 0.01], 1).expect("add");
        let json = a.to_json();
        let ok = store_archive(&state, req("good", "flat", &json)).await;
        assert!(ok.ok, "{}", ok.message);
        assert_eq!(ok.summary.best_fitness, 1.25);
        // Archives that parse but that no sim node could evaluate, or that hold nothing.
        let one = |genome: &[f64], fitness: f64, descriptor: [f64; 2]| {
            let mut a = engine::new_archive(&cfg).expect("archive");
            a.add(genome, fitness, &descriptor, 1).expect("add");
            a.to_json()
        };
        let genes7 = one(&[7.0, 0.5, 0.5, 0.5, 0.5], 1.0, [0.3, 0.01]);
        let short = one(&[0.5], 1.0, [0.3, 0.01]);
        let long = one(&[0.5; 6], 1.0, [0.3, 0.01]);
        let negative = one(&[0.5; 5], -0.5, [0.3, 0.01]);
        let absurd = one(&[0.5; 5], 1e9, [0.3, 0.01]);
        let neg_wobble = one(&[0.5; 5], 1.0, [0.3, -0.01]);
        let empty = engine::new_archive(&cfg).expect("archive").to_json();
        let one_d = optim::GridArchive::new(&[10], &[(0.0, 1.0)], optim::CellRule::Qdpy)
            .expect("archive")
            .to_json();
        for (r, needle) in [
            (
                req("good", "flat", &genes7),
                "gene 0 (amplitude) = 7 is outside [0, 1]",
            ),
            (req("x", "flat", &short), "expected 5 genes"),
            (req("x", "flat", &long), "expected 5 genes"),
            (req("x", "flat", &negative), "fitness -0.5"),
            (req("x", "flat", &absurd), "fitness 1000000000"),
            (req("x", "flat", &neg_wobble), "wobble = -0.01 is negative"),
            (req("x", "flat", &empty), "no elites"),
            (req("x", "flat", &one_d), "1 descriptors"),
            (req("../evil", "flat", &json), "bad archive id"),
            (req("x", "lava", &json), "lava"),
            (req("x", "flat", "{ nope"), "archive_json"),
            (
                StoreArchiveRequest {
                    episode_s: f64::NAN,
                    ..req("x", "flat", &json)
                },
                "duration",
            ),
            (
                StoreArchiveRequest {
                    algorithm: "guess".into(),
                    ..req("x", "flat", &json)
                },
                "guess",
            ),
        ] {
            let r = store_archive(&state, r).await;
            assert!(!r.ok && r.message.contains(needle), "{}", r.message);
        }
        let l = list_archives(&state).await;
        assert_eq!(l.archives.len(), 1);
        // "good" was not replaced by the refused archive of the same id.
        let g = get_archive(&state, "good").await;
        assert!(g.ok && g.elites.len() == 1 && g.elites[0].fitness == 1.25);
        assert_eq!(g.elites[0].gait.genes, vec![0.5; 5]);
        assert!(!get_archive(&state, "x").await.ok);
        let files = std::fs::read_dir(&dir).expect("dir").count();
        assert_eq!(files, 1, "only the good archive is on disk");
        std::fs::remove_dir_all(&dir).ok();
    }
}
