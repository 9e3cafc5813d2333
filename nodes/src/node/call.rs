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
//! ```
//! `--json` prints the whole response as JSON; `--timeout SECS` bounds the wait. The exit status
//! is non-zero when the service answers `ok = false` or does not answer. `--ros-args …` works as
//! for the nodes (domain from `ROS_DOMAIN_ID`, mapping from `RMW_IMPLEMENTATION`).

use std::time::Duration;

use clap::{Parser, Subcommand};
use ros2_client::{Message, ParameterValue};
use serde::{de::DeserializeOwned, Serialize};
use vsr_msgs::{
    std_msgs::Header, EvaluateRequest, EvaluateResponse, Gait, GetArchiveRequest,
    GetArchiveResponse, GetGaitRequest, GetGaitResponse, ListArchivesRequest, ListArchivesResponse,
    OptimiseRequest, OptimiseResponse, RunGaitRequest, RunGaitResponse, TerrainReport,
};
use vsr_ros::{qos, NodeSpec, RosNode};

use super::common::names;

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

/// Runs `vsr call` (`args` are the words after `call`).
pub fn run_call(args: Vec<String>) -> anyhow::Result<()> {
    let (_, rest) = vsr_ros::RosArgs::parse(&args)?;
    let parsed = match CallArgs::try_parse_from(std::iter::once("vsr call".to_string()).chain(rest))
    {
        Ok(p) => p,
        Err(e)
            if matches!(
                e.kind(),
                clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion
            ) =>
        {
            print!("{e}");
            return Ok(());
        }
        Err(e) => return Err(e.into()),
    };
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(call_main(parsed, args))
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
    Ok(vsr_ros::client::call(&client, service, req, timeout).await?)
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
    let (mut rn, _) = RosNode::start(&spec, &argv)?;
    let default = if matches!(a.command, CallCommand::Optimise { .. }) {
        600.0
    } else {
        30.0
    };
    let secs = a.timeout.unwrap_or(default);
    anyhow::ensure!(secs.is_finite() && secs > 0.0, "--timeout must be positive");
    let timeout = Duration::from_secs_f64(secs);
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
    }
}
