//! `vsr call …`: a client for every service of the suite, for people without ROS.
//!
//! ```text
//! vsr call get-gait --terrain spiky
//! vsr call optimise --algorithm map-elites --terrain flat --budget 200 --batch 20 --seed 1
//! vsr call evaluate --sim 1 --terrain flat --duration 5 --genes 0.87,0.77,0.18,0.10,0.41
//! vsr call list-archives
//! vsr call get-archive --id ID
//! vsr call run-gait --sim 1 --terrain spiky --genes … --rate 2
//! vsr call report-terrain --terrain spiky
//! vsr call store-archive --file results/paper/archives/map-elites__flat__000.json --terrain flat
//! ```
//! `--json` prints the whole response as JSON; `--timeout SECS` bounds the wait. The exit status
//! is non-zero when the service answers `ok = false` or does not answer. `--ros-args …` works as
//! for the nodes (domain from `ROS_DOMAIN_ID`, mapping from `RMW_IMPLEMENTATION`).

use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::{Parser, Subcommand};

use crate::cli::CliError;
use ros2_client::{Message, ParameterValue};
use serde::{de::DeserializeOwned, Serialize};
use vsr_msgs::{
    std_msgs::Header, EvaluateRequest, EvaluateResponse, Gait, GetArchiveRequest,
    GetArchiveResponse, GetGaitRequest, GetGaitResponse, ListArchivesRequest, ListArchivesResponse,
    OptimiseRequest, OptimiseResponse, RunGaitRequest, RunGaitResponse, StoreArchiveRequest,
    StoreArchiveResponse, TerrainReport,
};
use vsr_ros::{qos, NodeSpec, RosNode};

use super::common::names;
use super::store::{valid_id, StoredArchive, FORMAT};

/// `vsr call` arguments.
#[derive(Debug, Parser)]
#[command(name = "vsr call", about = "Call a service of the running vsr suite")]
pub struct CallArgs {
    /// Print the whole response as JSON.
    #[arg(long, global = true)]
    pub json: bool,
    /// Seconds to wait for the service and its answer (default 30; optimise 600).
    #[arg(long, global = true)]
    pub timeout: Option<f64>,
    /// The service to call.
    #[command(subcommand)]
    pub command: CallCommand,
}

/// One service call.
#[derive(Debug, Subcommand)]
pub enum CallCommand {
    /// The best gait for a terrain (from its archive, or by transfer).
    GetGait {
        /// Terrain name or spec.
        #[arg(long)]
        terrain: String,
    },
    /// Run (queue) an optimisation.
    Optimise {
        /// map-elites, cma-es or cma-me.
        #[arg(long, default_value = "map-elites")]
        algorithm: String,
        /// Terrain.
        #[arg(long)]
        terrain: String,
        /// Evaluations.
        #[arg(long, default_value_t = 200)]
        budget: u32,
        /// Batch size (0 = the node's default).
        #[arg(long, default_value_t = 20)]
        batch: u32,
        /// Seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Return when queued instead of when done.
        #[arg(long)]
        no_wait: bool,
    },
    /// Evaluate gaits on a sim node.
    Evaluate {
        /// Sim node id (`/vsr/sim_<id>/evaluate`; default: the first one on the graph).
        #[arg(long)]
        sim: Option<String>,
        /// Terrain.
        #[arg(long)]
        terrain: String,
        /// Episode seconds (0 = the node's default).
        #[arg(long, default_value_t = 0.0)]
        duration: f64,
        /// Genes, comma separated; repeat for a batch.
        #[arg(long = "genes", required = true)]
        genes: Vec<String>,
    },
    /// List the stored archives.
    ListArchives,
    /// One archive with its elites.
    GetArchive {
        /// Archive id.
        #[arg(long)]
        id: String,
    },
    /// Change what a sim node's live robot runs.
    RunGait {
        /// Sim node id (default: the first one on the graph).
        #[arg(long)]
        sim: Option<String>,
        /// Terrain (empty: keep).
        #[arg(long, default_value = "")]
        terrain: String,
        /// Genes, comma separated (empty: keep).
        #[arg(long, default_value = "")]
        genes: String,
        /// Real-time factor (0: keep).
        #[arg(long, default_value_t = 0.0)]
        rate: f64,
    },
    /// Publish a terrain report on /vsr/terrain (the repertoire answers on /vsr/gait).
    ReportTerrain {
        /// Terrain.
        #[arg(long)]
        terrain: String,
    },
    /// Store an archive file in the repertoire (replacing a stored archive of the same id).
    StoreArchive {
        /// The archive: optim's GridArchive JSON (as `vsr experiment` writes in `archives/`), or
        /// a file of a repertoire store directory (which also says what it was trained on).
        #[arg(long)]
        file: PathBuf,
        /// What to set instead of the file's metadata.
        #[command(flatten)]
        overrides: StoreOverrides,
    },
}

/// What `store-archive` may override in the request built from a file.
#[derive(Debug, Default, Clone, clap::Args)]
pub struct StoreOverrides {
    /// Training terrain (needed for a plain archive; a store file gives its own).
    #[arg(long)]
    pub terrain: Option<String>,
    /// Archive id (default: the store file's id, else the file name without `.json`).
    #[arg(long)]
    pub id: Option<String>,
    /// Algorithm that built it (default: the store file's, else map-elites).
    #[arg(long)]
    pub algorithm: Option<String>,
    /// Seed of the run (default: the store file's, else 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Evaluations spent (default: the store file's, else 0).
    #[arg(long)]
    pub evaluations: Option<u64>,
    /// Episode length of its evaluations, s (default: the store file's, else 25, the paper's).
    #[arg(long = "episode-s")]
    pub episode_s: Option<f64>,
}

/// Builds the `StoreArchive` request for the archive file `file` whose content is `text`. A
/// repertoire store file (`format` = [`FORMAT`]) brings its own metadata; a plain GridArchive
/// JSON is sent as it is, with the metadata from `o`. The archive itself is not checked here:
/// the repertoire does that and names what is wrong.
pub fn store_request(
    file: &Path,
    text: &str,
    o: StoreOverrides,
) -> anyhow::Result<StoreArchiveRequest> {
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| anyhow::anyhow!("{}: not JSON: {e}", file.display()))?;
    let stem = || {
        file.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| valid_id(s))
    };
    if value.get("format").and_then(|f| f.as_str()) == Some(FORMAT) {
        let a: StoredArchive = serde_json::from_value(value)
            .map_err(|e| anyhow::anyhow!("{}: not a store file: {e}", file.display()))?;
        return Ok(StoreArchiveRequest {
            id: o.id.unwrap_or(a.id),
            terrain: o.terrain.unwrap_or(a.terrain),
            algorithm: o.algorithm.unwrap_or(a.algorithm),
            seed: o.seed.unwrap_or(a.seed),
            evaluations: o.evaluations.unwrap_or(a.evaluations),
            episode_s: o.episode_s.unwrap_or(a.episode_s),
            archive_json: a.archive.to_json(),
        });
    }
    let Some(terrain) = o.terrain else {
        anyhow::bail!(
            "--terrain is needed: {} is a plain archive, which does not say what terrain it was \
             trained on",
            file.display()
        );
    };
    let Some(id) = o.id.or_else(stem) else {
        anyhow::bail!(
            "--id is needed: the file name of {} is not a valid archive id (letters, digits, \
             '-', '_', '.')",
            file.display()
        );
    };
    Ok(StoreArchiveRequest {
        id,
        terrain,
        algorithm: o.algorithm.unwrap_or_else(|| "map-elites".into()),
        seed: o.seed.unwrap_or(0),
        evaluations: o.evaluations.unwrap_or(0),
        episode_s: o.episode_s.unwrap_or(25.0),
        archive_json: text.to_string(),
    })
}

/// Parses comma-separated genes.
pub fn parse_genes(s: &str) -> anyhow::Result<Vec<f64>> {
    if s.trim().is_empty() {
        return Ok(Vec::new());
    }
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .map_err(|e| anyhow::anyhow!("gene {x:?}: {e}"))
        })
        .collect()
}

/// Runs `vsr call` (`args` are the words after `call`). Bad arguments are
/// [`CliError::Input`] (one line, exit code 2); a failed call is [`CliError::Runtime`].
pub fn run_call(args: Vec<String>) -> Result<(), CliError> {
    let (_, rest) =
        vsr_ros::RosArgs::parse(&args).map_err(|e| CliError::input(format!("call: {e:#}")))?;
    let Some(parsed) = crate::cli::error::parse_words::<CallArgs>("vsr call", rest)? else {
        return Ok(());
    };
    if let Some(secs) = parsed.timeout {
        if !(secs > 0.0 && secs < 1e9) {
            return Err(CliError::input(format!(
                "call: --timeout {secs}: must be a positive number of seconds below 1e9"
            )));
        }
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| CliError::Runtime(e.into()))?;
    rt.block_on(call_main(parsed, args))
        .map_err(CliError::Runtime)
}

/// Prints a response and turns `ok = false` into an error.
fn report<T: Serialize>(
    json: bool,
    resp: &T,
    ok: bool,
    message: &str,
    human: String,
) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(resp)?);
    } else if ok {
        println!("{human}");
    }
    if ok {
        Ok(())
    } else {
        anyhow::bail!("{message}")
    }
}

/// `/vsr/sim_<id><suffix>`, or the first such service on the graph when no id is given.
async fn sim_service(
    rn: &RosNode,
    id: Option<String>,
    suffix: &str,
    timeout: Duration,
) -> anyhow::Result<String> {
    if let Some(id) = id {
        return Ok(format!("{}{id}{suffix}", names::SIM_PREFIX));
    }
    let deadline = tokio::time::Instant::now() + timeout;
    loop {
        let found = vsr_ros::graph::discovered_services(&rn.context, |n| {
            vsr_ros::graph::matches_one_segment(n, names::SIM_PREFIX, suffix)
        });
        if let Some(first) = found.into_iter().next() {
            return Ok(first);
        }
        anyhow::ensure!(
            tokio::time::Instant::now() < deadline,
            "no sim node ({}*{suffix}) found within {timeout:?}",
            names::SIM_PREFIX
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn call_one<Req, Resp>(
    rn: &mut RosNode,
    service: &str,
    srv_type: &str,
    req: Req,
    timeout: Duration,
) -> anyhow::Result<Resp>
where
    Req: Message + Clone + Serialize + 'static,
    Resp: Message + DeserializeOwned + 'static,
{
    let _spin = rn.spawn_spinner()?;
    let client = rn.client::<Req, Resp>(service, "vsr_msgs", srv_type)?;
    vsr_ros::client::wait_for_service(&client, &rn.node, &rn.context, service, timeout).await?;
    // this process makes one call: a running recorder is to see its client side too
    vsr_ros::client::wait_for_event_readers(&rn.context, service, Duration::from_secs(2)).await;
    let r = vsr_ros::client::call(&client, service, req, timeout).await;
    // the process ends right after the call: a recorder acknowledges its service events first
    let _ =
        tokio::task::spawn_blocking(|| vsr_ros::introspection::flush_all(Duration::from_secs(3)))
            .await;
    Ok(r?)
}

async fn call_main(a: CallArgs, argv: Vec<String>) -> anyhow::Result<()> {
    vsr_ros::log::init_tracing(Some("warn"));
    let spec = NodeSpec {
        namespace: "/vsr".into(),
        name: format!("vsr_call_{}", std::process::id()),
        parameters: vec![(
            "service_mapping".into(),
            ParameterValue::String(String::new()),
        )],
    };
    let default = if matches!(a.command, CallCommand::Optimise { .. }) {
        600.0
    } else {
        30.0
    };
    let secs = a.timeout.unwrap_or(default);
    // Checked before any DDS; try_from: 1e300 is an error, not a panic.
    let timeout = Duration::try_from_secs_f64(secs)
        .ok()
        .filter(|_| secs > 0.0 && secs < 1e9)
        .ok_or_else(|| {
            anyhow::anyhow!("--timeout {secs}: must be a positive number of seconds below 1e9")
        })?;
    let (mut rn, _) = RosNode::start(&spec, &argv)?;
    let json = a.json;
    match a.command {
        CallCommand::GetGait { terrain } => {
            let r: GetGaitResponse = call_one(
                &mut rn,
                names::GET_GAIT,
                "GetGait",
                GetGaitRequest { terrain },
                timeout,
            )
            .await?;
            let h = format!(
                "{} (source {}, archive {}): fitness {:.5}, genes {:?}",
                r.message, r.source, r.archive_id, r.elite.fitness, r.elite.gait.genes
            );
            report(json, &r, r.ok, &r.message, h)
        }
        CallCommand::Optimise {
            algorithm,
            terrain,
            budget,
            batch,
            seed,
            no_wait,
        } => {
            let req = OptimiseRequest {
                algorithm,
                terrain,
                budget,
                batch_size: batch,
                seed,
                wait: !no_wait,
            };
            let r: OptimiseResponse =
                call_one(&mut rn, names::OPTIMISE, "Optimise", req, timeout).await?;
            let h = format!(
                "{} (job {}): {} elites, best {:.5}, coverage {:.2}",
                r.message, r.job_id, r.summary.elites, r.summary.best_fitness, r.summary.coverage
            );
            report(json, &r, r.ok, &r.message, h)
        }
        CallCommand::Evaluate {
            sim,
            terrain,
            duration,
            genes,
        } => {
            let gaits = genes
                .iter()
                .map(|g| {
                    parse_genes(g).map(|genes| Gait {
                        genes,
                        ..Default::default()
                    })
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            let service = sim_service(&rn, sim, names::SIM_SUFFIX, timeout).await?;
            let req = EvaluateRequest {
                terrain,
                duration,
                gaits,
            };
            let r: EvaluateResponse = call_one(&mut rn, &service, "Evaluate", req, timeout).await?;
            let lines: Vec<String> = r
                .results
                .iter()
                .map(|e| {
                    if e.ok {
                        format!(
                            "fitness {:.5} dx {:.4} squish {:.4} wobble {:.4}",
                            e.fitness, e.delta_x, e.squish, e.wobble
                        )
                    } else {
                        format!("failed: {}", e.message)
                    }
                })
                .collect();
            let h = format!("{}\n{}", r.message, lines.join("\n"));
            report(json, &r, r.ok, &r.message, h)
        }
        CallCommand::ListArchives => {
            let req = ListArchivesRequest::default();
            let r: ListArchivesResponse =
                call_one(&mut rn, names::LIST_ARCHIVES, "ListArchives", req, timeout).await?;
            let lines: Vec<String> = r
                .archives
                .iter()
                .map(|s| {
                    format!(
                        "{}  {} {} seed {}: {} elites, best {:.5}",
                        s.id, s.terrain, s.algorithm, s.seed, s.elites, s.best_fitness
                    )
                })
                .collect();
            let h = format!("{}\n{}", r.message, lines.join("\n"));
            report(json, &r, r.ok, &r.message, h)
        }
        CallCommand::GetArchive { id } => {
            let r: GetArchiveResponse = call_one(
                &mut rn,
                names::GET_ARCHIVE,
                "GetArchive",
                GetArchiveRequest { id },
                timeout,
            )
            .await?;
            let h = format!(
                "{}: {} on {}, {} elites, best {:.5}, qd score {:.4}",
                r.summary.id,
                r.summary.algorithm,
                r.summary.terrain,
                r.elites.len(),
                r.summary.best_fitness,
                r.summary.qd_score
            );
            report(json, &r, r.ok, &r.message, h)
        }
        CallCommand::RunGait {
            sim,
            terrain,
            genes,
            rate,
        } => {
            let service = sim_service(&rn, sim, "/run_gait", timeout).await?;
            let req = RunGaitRequest {
                terrain,
                gait: Gait {
                    genes: parse_genes(&genes)?,
                    ..Default::default()
                },
                rate,
            };
            let r: RunGaitResponse = call_one(&mut rn, &service, "RunGait", req, timeout).await?;
            let h = r.message.clone();
            report(json, &r, r.ok, &r.message, h)
        }
        CallCommand::StoreArchive { file, overrides } => {
            let text = std::fs::read_to_string(&file)
                .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", file.display()))?;
            let req = store_request(&file, &text, overrides)?;
            let r: StoreArchiveResponse =
                call_one(&mut rn, names::STORE_ARCHIVE, "StoreArchive", req, timeout).await?;
            let h = format!(
                "{}: {} elites, best {:.5}, coverage {:.2}",
                r.message, r.summary.elites, r.summary.best_fitness, r.summary.coverage
            );
            report(json, &r, r.ok, &r.message, h)
        }
        CallCommand::ReportTerrain { terrain } => {
            let publisher = rn.publisher::<TerrainReport>(
                names::TERRAIN,
                "vsr_msgs",
                "TerrainReport",
                &qos::ros_default(),
            )?;
            let _spin = rn.spawn_spinner()?;
            tokio::time::timeout(timeout, publisher.wait_for_subscription(&rn.node))
                .await
                .map_err(|_| {
                    anyhow::anyhow!("no subscriber on {} within {timeout:?}", names::TERRAIN)
                })?;
            let msg = TerrainReport {
                header: Header {
                    stamp: vsr_msgs::builtin_interfaces::Time::now(),
                    frame_id: String::new(),
                },
                terrain: terrain.clone(),
            };
            publisher
                .publish(msg)
                .map_err(|e| anyhow::anyhow!("publish: {e:?}"))?;
            // Give reliable delivery a moment before the participant goes away.
            tokio::time::sleep(Duration::from_millis(500)).await;
            println!("reported terrain {terrain} on {}", names::TERRAIN);
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn genes_and_arguments() {
        assert_eq!(
            parse_genes("0.1, 0.2,0.3").expect("genes"),
            vec![0.1, 0.2, 0.3]
        );
        assert!(parse_genes("0.1,x").is_err());
        assert!(parse_genes("").expect("empty").is_empty());
        let a = CallArgs::try_parse_from([
            "vsr call",
            "optimise",
            "--terrain",
            "flat",
            "--budget",
            "40",
            "--json",
        ])
        .expect("parse");
        assert!(a.json);
        assert!(matches!(
            a.command,
            CallCommand::Optimise { budget: 40, .. }
        ));
        assert!(CallArgs::try_parse_from(["vsr call", "evaluate", "--terrain", "flat"]).is_err());
        assert!(CallArgs::try_parse_from(["vsr call", "frobnicate"]).is_err());
        let a = CallArgs::try_parse_from([
            "vsr call",
            "store-archive",
            "--file",
            "a.json",
            "--terrain",
            "spiky",
            "--episode-s",
            "5",
        ])
        .expect("parse");
        let CallCommand::StoreArchive { overrides, .. } = a.command else {
            panic!("not store-archive: {:?}", a.command);
        };
        assert_eq!(overrides.episode_s, Some(5.0));
        assert_eq!(overrides.terrain.as_deref(), Some("spiky"));
        assert!(CallArgs::try_parse_from(["vsr call", "store-archive"]).is_err());
    }

    #[test]
    fn store_requests_from_files() {
        let cfg = super::super::engine::eval_config(2.0);
        let mut a = super::super::engine::new_archive(&cfg).expect("archive");
        a.add(&[0.5; 5], 1.25, &[0.3, 0.01], 1).expect("add");
        let plain = a.to_json();
        let f = Path::new("/x/map-elites__flat__000.json");
        let o = StoreOverrides {
            terrain: Some("flat".into()),
            ..Default::default()
        };
        let r = store_request(f, &plain, o.clone()).expect("plain");
        assert_eq!(
            (r.id.as_str(), r.terrain.as_str(), r.algorithm.as_str()),
            ("map-elites__flat__000", "flat", "map-elites")
        );
        assert_eq!(
            (r.episode_s, r.archive_json.as_str()),
            (25.0, plain.as_str())
        );
        let e = store_request(f, &plain, StoreOverrides::default()).unwrap_err();
        assert!(e.to_string().contains("--terrain is needed"), "{e}");
        let e = store_request(Path::new("/x/a b.json"), &plain, o.clone()).unwrap_err();
        assert!(e.to_string().contains("--id is needed"), "{e}");
        let e = store_request(f, "{ nope", o).unwrap_err();
        assert!(e.to_string().contains("not JSON"), "{e}");
        // A store file brings its metadata; flags still win.
        let stored = StoredArchive {
            format: FORMAT.into(),
            id: "flat-cma-es-s4".into(),
            terrain: "flat".into(),
            algorithm: "cma-es".into(),
            seed: 4,
            evaluations: 20,
            episode_s: 2.0,
            created_ns: 1,
            archive: a.clone(),
        };
        let text = serde_json::to_string(&stored).expect("json");
        let o = StoreOverrides {
            id: Some("copy".into()),
            ..Default::default()
        };
        let r = store_request(Path::new("/s/whatever.json"), &text, o).expect("store file");
        assert_eq!(
            (r.id.as_str(), r.algorithm.as_str(), r.seed, r.evaluations),
            ("copy", "cma-es", 4, 20)
        );
        assert_eq!(r.episode_s, 2.0);
        assert_eq!(
            optim::GridArchive::from_json(&r.archive_json).expect("archive"),
            a
        );
    }
}
