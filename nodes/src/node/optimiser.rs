//! The optimiser node `/vsr/optimiser`.
//!
//! Serves `/vsr/optimiser/optimise` (`vsr_msgs/srv/Optimise`: MAP-Elites, CMA-ES or CMA-ME on a
//! terrain with a budget, batch size and seed). Jobs run one after another from a FIFO queue
//! (`queue_limit` waiting at most); a request with `wait` is answered when its job is done, one
//! without it when it is queued. Batches are evaluated by the sim nodes found on the graph
//! (`/vsr/sim_*/evaluate`, see [`SimPool`]) or in-process (`in_process:=true`). Progress goes to
//! `/vsr/optimisation_progress` after every batch; the finished archive is handed to the
//! repertoire node through `/vsr/repertoire/store_archive` (progress message "storing"), and
//! only then does the job's last progress message (`done = true`) go out: "done: …" when the
//! archive is stored, "failed: …" when the job failed or its archive could not be stored. A
//! failed job is also logged to rosout (at error level when it was queued with `wait = false`,
//! where nobody else gets the answer).
//!
//! Parameters: `in_process` (false), `episode_s` (25), `max_budget` (100000), `queue_limit` (16),
//! `eval_timeout_s` (5) and `eval_timeout_per_gait_s` (2): a sim node that does not answer a chunk
//! of n gaits within `eval_timeout_s + n × eval_timeout_per_gait_s` loses it to the others;
//! `discover_timeout_s` (20), `store_timeout_s` (30), `service_mapping`.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use ros2_client::{Client, Node, ParameterValue, Publisher};
use tokio::sync::{mpsc, oneshot, Mutex};
use vsr_msgs::{OptimisationProgress, OptimiseRequest, OptimiseResponse};
use vsr_ros::{log::RosLogger, qos, serve, shutdown, NodeSpec, RosNode, Shutdown};

use super::common::{
    names, wait_service, Failure, PoolStats, SimPool, StoreArchiveRequest, StoreArchiveResponse,
};
use super::engine::{self, OptimSpec};
use super::store::slug;

struct Job {
    id: String,
    spec: OptimSpec,
    reply: Option<oneshot::Sender<OptimiseResponse>>,
}

struct Worker {
    pool: SimPool,
    node: Arc<Mutex<Node>>,
    progress: Publisher<OptimisationProgress>,
    store: Client<StoreArchiveRequest, StoreArchiveResponse>,
    store_timeout: Duration,
    logger: Arc<RosLogger>,
    stop: Shutdown,
}

/// Runs the optimiser node until SIGINT/SIGTERM (or `VSR_RUN_SECS`). `args` excludes the program
/// name.
pub fn run_optimiser(args: Vec<String>) -> anyhow::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(optimiser_main(args))
}

fn secs(rn: &RosNode, name: &str, default: f64) -> anyhow::Result<Duration> {
    let v = rn.param_f64(name).unwrap_or(default);
    anyhow::ensure!(
        v.is_finite() && v > 0.0 && v < 1e6,
        "parameter {name} = {v} is not a positive number of seconds"
    );
    Ok(Duration::from_secs_f64(v))
}

async fn optimiser_main(argv: Vec<String>) -> anyhow::Result<()> {
    let spec = NodeSpec {
        namespace: "/vsr".into(),
        name: "optimiser".into(),
        parameters: vec![
            ("in_process".into(), ParameterValue::Boolean(false)),
            ("episode_s".into(), ParameterValue::Double(25.0)),
            ("max_budget".into(), ParameterValue::Integer(100_000)),
            ("queue_limit".into(), ParameterValue::Integer(16)),
            ("eval_timeout_s".into(), ParameterValue::Double(5.0)),
            (
                "eval_timeout_per_gait_s".into(),
                ParameterValue::Double(2.0),
            ),
            ("discover_timeout_s".into(), ParameterValue::Double(20.0)),
            ("store_timeout_s".into(), ParameterValue::Double(30.0)),
            (
                "service_mapping".into(),
                ParameterValue::String(String::new()),
            ),
        ],
    };
    let (mut rn, rest) = RosNode::start(&spec, &argv)?;
    anyhow::ensure!(rest.is_empty(), "unknown arguments: {rest:?}");
    let episode_s = engine::check_duration(rn.param_f64("episode_s").unwrap_or(25.0))
        .map_err(|e| anyhow::anyhow!("parameter episode_s: {e}"))?;
    let max_budget = u32::try_from(
        rn.param_i64("max_budget")
            .unwrap_or(100_000)
            .clamp(1, i64::from(engine::MAX_BUDGET)),
    )
    .unwrap_or(engine::MAX_BUDGET);
    let queue_limit =
        usize::try_from(rn.param_i64("queue_limit").unwrap_or(16).max(1)).unwrap_or(16);
    let in_process = rn.param_bool("in_process").unwrap_or(false);
    let chunk_timeout = secs(&rn, "eval_timeout_s", 5.0)?;
    let per_gait_timeout = secs(&rn, "eval_timeout_per_gait_s", 2.0)?;
    let discover_timeout = secs(&rn, "discover_timeout_s", 20.0)?;
    let store_timeout = secs(&rn, "store_timeout_s", 30.0)?;

    let (srv, bad, srv_name) =
        rn.server::<OptimiseRequest, OptimiseResponse>("~/optimise", "vsr_msgs", "Optimise")?;
    let progress = rn.publisher::<OptimisationProgress>(
        names::PROGRESS,
        "vsr_msgs",
        "OptimisationProgress",
        &qos::ros_default(),
    )?;
    let store = rn.client::<StoreArchiveRequest, StoreArchiveResponse>(
        names::STORE_ARCHIVE,
        "vsr_msgs",
        "StoreArchive",
    )?;
    let _spin = rn.spawn_spinner()?;
    let logger = Arc::clone(&rn.logger);
    let stop = Shutdown::new();
    let mapping = rn.mapping;
    let context = rn.context.clone();
    let node = Arc::new(Mutex::new(rn.node));
    let mut pool = SimPool::new(
        Arc::clone(&node),
        context,
        mapping,
        in_process,
        stop.clone(),
    );
    pool.chunk_timeout = chunk_timeout;
    pool.per_gait_timeout = per_gait_timeout;
    pool.discover_timeout = discover_timeout;
    logger.info(format!(
        "optimiser up: {srv_name}, evaluating {}, episodes {episode_s} s, mapping {mapping:?}",
        if in_process {
            "in-process"
        } else {
            "on sim nodes (/vsr/sim_*/evaluate)"
        }
    ));

    let (tx, mut rx) = mpsc::channel::<Job>(queue_limit);
    let queued = Arc::new(AtomicUsize::new(0));
    let counter = Arc::new(AtomicU64::new(0));
    let worker = Worker {
        pool,
        node,
        progress,
        store,
        store_timeout,
        logger: Arc::clone(&logger),
        stop: stop.clone(),
    };
    let q2 = Arc::clone(&queued);
    let s2 = stop.clone();
    let worker_task = tokio::spawn(async move {
        loop {
            let job = tokio::select! { _ = s2.wait() => break, j = rx.recv() => j };
            let Some(job) = job else { break };
            let resp = worker.run(&job).await;
            q2.fetch_sub(1, Ordering::SeqCst);
            if let Some(r) = job.reply {
                let _ = r.send(resp);
            }
        }
    });

    let lg = Arc::clone(&logger);
    let srv_task = tokio::spawn(serve(
        Arc::new(srv),
        bad,
        Arc::clone(&logger),
        stop.clone(),
        OptimiseResponse::failure,
        move |req: OptimiseRequest| {
            let checked = engine::validate_optimise(&req, episode_s, max_budget);
            let tx = tx.clone();
            let queued = Arc::clone(&queued);
            let counter = Arc::clone(&counter);
            let lg = Arc::clone(&lg);
            async move {
                let spec = match checked {
                    Ok(s) => s,
                    Err(m) => {
                        lg.warn(format!("optimise rejected: {m}"));
                        return OptimiseResponse::failure(m);
                    }
                };
                let n = counter.fetch_add(1, Ordering::SeqCst) + 1;
                let stamp = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_secs())
                    .unwrap_or(0);
                let id = format!(
                    "{}-{}-s{}-{stamp}-{}-{n}",
                    slug(&spec.terrain_name),
                    spec.algorithm.name(),
                    spec.seed,
                    std::process::id()
                );
                let (rtx, rrx) = oneshot::channel();
                let position = queued.fetch_add(1, Ordering::SeqCst);
                let job = Job {
                    id: id.clone(),
                    spec,
                    reply: if req.wait { Some(rtx) } else { None },
                };
                if tx.try_send(job).is_err() {
                    queued.fetch_sub(1, Ordering::SeqCst);
                    return OptimiseResponse::failure(format!(
                        "queue full ({position} jobs waiting); try again later"
                    ));
                }
                lg.info(format!("job {id} queued ({position} ahead)"));
                if !req.wait {
                    return OptimiseResponse {
                        ok: true,
                        message: format!("queued ({position} jobs ahead)"),
                        job_id: id,
                        ..Default::default()
                    };
                }
                rrx.await.unwrap_or_else(|_| {
                    OptimiseResponse::failure(format!("job {id} was dropped (node shutting down)"))
                })
            }
        },
    ));

    let reason = shutdown::wait_for_stop(&stop, shutdown::run_limit_from_env()).await;
    logger.info(format!("optimiser stopping ({reason:?})"));
    let _ = tokio::time::timeout(Duration::from_secs(5), srv_task).await;
    let _ = tokio::time::timeout(Duration::from_secs(5), worker_task).await;
    Ok(())
}

/// `sim nodes: /vsr/sim_1/evaluate=40 …; re-sent chunks: N` for the work done between two
/// snapshots of the pool (`in-process` when no sim node was used).
fn spread_since(before: &PoolStats, after: &PoolStats) -> String {
    let nodes: Vec<String> = after
        .per_node
        .iter()
        .filter_map(|(n, &c)| {
            let d = c - before.per_node.get(n).copied().unwrap_or(0);
            (d > 0).then(|| format!("{n}={d}"))
        })
        .collect();
    if nodes.is_empty() {
        return "evaluated in-process".into();
    }
    format!(
        "sim nodes: {}; re-sent chunks: {}",
        nodes.join(" "),
        after.resent_chunks - before.resent_chunks
    )
}

/// The job's last progress message: `done`, and the outcome in words. Sent only once the
/// outcome is final, i.e. after the archive was stored (or could not be), so that `done` never
/// announces an archive the repertoire does not have.
fn final_progress(last: &OptimisationProgress, resp: &OptimiseResponse) -> OptimisationProgress {
    OptimisationProgress {
        done: true,
        message: if resp.ok {
            resp.message.clone()
        } else {
            format!("failed: {}", resp.message)
        },
        ..last.clone()
    }
}

impl Worker {
    /// Updates `last` from the optimiser and publishes it (not `done`: see [`final_progress`]).
    fn publish(&self, last: &mut OptimisationProgress, opt: &dyn optim::Optimizer, msg: &str) {
        let a = opt.archive();
        last.evaluations = opt.evaluations();
        last.best_fitness = opt.best().map(|b| b.1).unwrap_or(0.0);
        last.qd_score = a.map(|a| a.qd_score(engine::QD_OFFSET)).unwrap_or(0.0);
        last.coverage = a.map(|a| a.coverage()).unwrap_or(0.0);
        last.done = false;
        last.message = msg.into();
        self.send(last.clone());
    }

    fn send(&self, p: OptimisationProgress) {
        if let Err(e) = self.progress.publish(p) {
            tracing::debug!("progress publish: {e:?}");
        }
    }

    /// Runs a job to its end: optimise, store, then the final progress message. A failure is
    /// logged (rosout and stderr) as well as answered: a job queued with `wait = false` has
    /// nobody waiting for its answer, so the log and the progress topic are all that is left
    /// of it — at error level then, at warn level when the caller gets the answer too.
    async fn run(&self, job: &Job) -> OptimiseResponse {
        let spec = &job.spec;
        let mut last = OptimisationProgress {
            job_id: job.id.clone(),
            algorithm: spec.algorithm.name().into(),
            terrain: spec.terrain_name.clone(),
            budget: u64::from(spec.budget),
            ..Default::default()
        };
        let resp = self.optimise_and_store(job, &mut last).await;
        self.send(final_progress(&last, &resp));
        if !resp.ok {
            let msg = format!("job {} failed: {}", job.id, resp.message);
            if job.reply.is_none() {
                self.logger.error(format!("{msg} (queued with wait=false)"));
            } else {
                self.logger.warn(msg);
            }
        }
        resp
    }

    async fn optimise_and_store(
        &self,
        job: &Job,
        last: &mut OptimisationProgress,
    ) -> OptimiseResponse {
        let fail = |m: String| OptimiseResponse {
            ok: false,
            message: m,
            job_id: job.id.clone(),
            ..Default::default()
        };
        let spec = &job.spec;
        let cfg = engine::eval_config(spec.episode_s);
        let mut opt = match engine::build_optimizer(spec, &cfg) {
            Ok(o) => o,
            Err(m) => return fail(m),
        };
        self.logger.info(format!(
            "job {}: {} on {}, budget {}, batch {}, seed {}",
            job.id,
            spec.algorithm.name(),
            spec.terrain_name,
            spec.budget,
            spec.batch,
            spec.seed
        ));
        let t0 = std::time::Instant::now();
        let before = self.pool.stats().await;
        while !opt.is_done() {
            if self.stop.is_triggered() {
                return fail("node shutting down".into());
            }
            let batch = match opt.ask() {
                Ok(b) => b,
                Err(optim::OptimError::Done) => break,
                Err(e) => return fail(format!("optimiser: {e}")),
            };
            let genes: Result<Vec<Vec<f64>>, String> = batch
                .iter()
                .map(|g| engine::asked_genome(g, &cfg).map(|g| g.genes().to_vec()))
                .collect();
            let genes = match genes {
                Ok(g) => g,
                Err(m) => return fail(m),
            };
            let results = match self
                .pool
                .evaluate(&spec.terrain_spec, spec.episode_s, &genes)
                .await
            {
                Ok(r) => r,
                Err(m) => return fail(format!("evaluation failed: {m}")),
            };
            let told: Vec<optim::Evaluated> = results.iter().map(engine::told).collect();
            if let Err(e) = opt.tell(&told) {
                return fail(format!("optimiser: {e}"));
            }
            self.publish(last, opt.as_ref(), "");
        }
        let Some(archive) = opt.archive().cloned() else {
            return fail("the optimiser kept no archive".into());
        };
        let evaluations = opt.evaluations();
        self.publish(last, opt.as_ref(), "storing");
        let spread = spread_since(&before, &self.pool.stats().await);
        self.logger.info(format!(
            "job {}: {} evaluations in {:.1} s, {} elites, best {:.4}; {spread}",
            job.id,
            evaluations,
            t0.elapsed().as_secs_f64(),
            archive.len(),
            archive.best().map(|e| e.fitness).unwrap_or(0.0)
        ));
        let req = StoreArchiveRequest {
            id: job.id.clone(),
            terrain: spec.terrain_name.clone(),
            algorithm: spec.algorithm.name().into(),
            seed: spec.seed,
            evaluations,
            episode_s: spec.episode_s,
            archive_json: archive.to_json(),
        };
        let created = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| i64::try_from(d.as_nanos()).unwrap_or(0))
            .unwrap_or(0);
        let local = engine::summary(
            &job.id,
            &spec.terrain_name,
            spec.algorithm.name(),
            spec.seed,
            evaluations,
            created,
            &archive,
        );
        if !wait_service(
            &self.store,
            &self.node,
            self.pool.context(),
            names::STORE_ARCHIVE,
            self.store_timeout,
        )
        .await
        {
            return OptimiseResponse {
                ok: false,
                message: format!(
                    "optimised, but NOT stored: no repertoire node ({}) within {:?}",
                    names::STORE_ARCHIVE,
                    self.store_timeout
                ),
                job_id: job.id.clone(),
                summary: local,
            };
        }
        match vsr_ros::client::call(&self.store, names::STORE_ARCHIVE, req, self.store_timeout)
            .await
        {
            Ok(r) if r.ok => OptimiseResponse {
                ok: true,
                message: format!(
                    "done: {evaluations} evaluations, stored as {}; {spread}",
                    job.id
                ),
                job_id: job.id.clone(),
                summary: r.summary,
            },
            Ok(r) => OptimiseResponse {
                ok: false,
                message: format!("optimised, but the repertoire refused it: {}", r.message),
                job_id: job.id.clone(),
                summary: local,
            },
            Err(e) => OptimiseResponse {
                ok: false,
                message: format!("optimised, but NOT stored: {e}"),
                job_id: job.id.clone(),
                summary: local,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_progress_message_carries_the_outcome() {
        let last = OptimisationProgress {
            job_id: "j".into(),
            evaluations: 40,
            budget: 40,
            best_fitness: 1.5,
            message: "storing".into(),
            ..Default::default()
        };
        let stored = OptimiseResponse {
            ok: true,
            message: "done: 40 evaluations, stored as j".into(),
            ..Default::default()
        };
        let p = final_progress(&last, &stored);
        assert!(p.done && p.message.starts_with("done: ") && p.evaluations == 40);
        let refused = OptimiseResponse::failure(
            "optimised, but the repertoire refused it: archive has no elites".into(),
        );
        let p = final_progress(&last, &refused);
        assert!(p.done && p.best_fitness == 1.5);
        assert_eq!(
            p.message,
            "failed: optimised, but the repertoire refused it: archive has no elites"
        );
    }
}
