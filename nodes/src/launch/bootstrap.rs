//! The launcher's own ROS node `/vsr/launch`: builds missing repertoires (with a progress bar),
//! points the live robot at a served gait, and says how to call the suite.

use std::time::Duration;

use futures::StreamExt;
use indicatif::{ProgressBar, ProgressStyle};
use ros2_client::ParameterValue;
use vsr_msgs::{
    std_msgs::Header, ListArchivesRequest, ListArchivesResponse, OptimisationProgress,
    OptimiseRequest, OptimiseResponse, TerrainReport,
};
use vsr_ros::{qos, NodeSpec, RosNode, Shutdown};

use super::supervisor::Supervisor;
use super::LaunchArgs;
use crate::node::common::names;

/// How long the launcher waits for the repertoire and optimiser services to appear.
const SERVICE_WAIT: Duration = Duration::from_secs(90);

/// Pause between creating a client (and its service-event writer) and its first call, so that a
/// running recorder has matched the writer (discovery on one host takes milliseconds).
const EVENT_WRITER_GRACE: Duration = Duration::from_secs(1);

/// Time allowed for one `list_archives` call, and how many are made before giving up.
const LIST_TIMEOUT: Duration = Duration::from_secs(10);
const LIST_ATTEMPTS: u32 = 3;

/// The line that tells scripts the suite is up.
pub const SERVING: &str = "serving";

/// Terrains of `wanted` that no stored archive was trained on.
pub fn missing_terrains(wanted: &[String], stored: &[vsr_msgs::ArchiveSummary]) -> Vec<String> {
    wanted
        .iter()
        .filter(|t| !t.trim().is_empty() && !stored.iter().any(|a| &a.terrain == *t))
        .cloned()
        .collect()
}

/// Waits for `stop` or the future, whichever comes first.
async fn or_stop<T>(
    stop: &Shutdown,
    f: impl std::future::Future<Output = anyhow::Result<T>>,
) -> anyhow::Result<T> {
    tokio::select! {
        r = f => r,
        _ = stop.wait() => anyhow::bail!("stopped"),
    }
}

/// The launcher's node while the suite serves. Held until the suite stops: its latched terrain
/// report reaches a late joiner (the recorder, a restarted sim node) only while its writer lives.
pub struct Serving {
    _terrain_pub: ros2_client::Publisher<TerrainReport>,
    _spin: tokio::task::JoinHandle<()>,
    _node: RosNode,
}

/// Bootstraps missing repertoires, then announces that the suite serves. Returns when serving (or
/// on error, or when stopped).
pub async fn bootstrap_and_serve(
    a: &LaunchArgs,
    sup: &Supervisor,
    stop: &Shutdown,
) -> anyhow::Result<Serving> {
    let spec = NodeSpec {
        namespace: "/vsr".into(),
        name: "launch".into(),
        parameters: vec![(
            "service_mapping".into(),
            ParameterValue::String(String::new()),
        )],
    };
    let (mut rn, _) = RosNode::start(&spec, &[])?;
    let list = rn.client::<ListArchivesRequest, ListArchivesResponse>(
        names::LIST_ARCHIVES,
        "vsr_msgs",
        "ListArchives",
    )?;
    let optimise =
        rn.client::<OptimiseRequest, OptimiseResponse>(names::OPTIMISE, "vsr_msgs", "Optimise")?;
    let progress = rn.subscription::<OptimisationProgress>(
        names::PROGRESS,
        "vsr_msgs",
        "OptimisationProgress",
        &qos::ros_default(),
    )?;
    // Latched: the report is sent once, so a late joiner (the recorder, a node restarted by the
    // supervisor) still gets the live robot's terrain.
    let terrain_pub = rn.publisher::<TerrainReport>(
        names::TERRAIN,
        "vsr_msgs",
        "TerrainReport",
        &qos::latched(),
    )?;
    let spin = rn.spawn_spinner()?;

    let wait_for_list = || {
        vsr_ros::client::wait_for_service(
            &list,
            &rn.node,
            &rn.context,
            names::LIST_ARCHIVES,
            SERVICE_WAIT,
        )
    };
    or_stop(stop, async { Ok(wait_for_list().await?) }).await?;
    let stored = or_stop(stop, async {
        // Listing is idempotent, so it is asked again after a timeout. A repertoire that stays
        // silent is restarted once: rustdds 0.15.1 can deadlock a participant that creates
        // endpoints while discovery is busy (fixed upstream in RustDDS PR #440, not released);
        // the process lives on, its DDS traffic stops, and only a new process recovers.
        let mut attempt = 1;
        let r = loop {
            match vsr_ros::client::call(
                &list,
                names::LIST_ARCHIVES,
                ListArchivesRequest::default(),
                LIST_TIMEOUT,
            )
            .await
            {
                Err(e) if attempt < 2 * LIST_ATTEMPTS => {
                    if attempt == LIST_ATTEMPTS && sup.kill("repertoire") {
                        sup.say(&format!(
                            "list_archives: {e}; the repertoire does not answer, restarting it"
                        ));
                        wait_for_list().await?;
                    } else {
                        sup.say(&format!("list_archives: {e}; asking again"));
                    }
                    attempt += 1;
                }
                r => break r?,
            }
        };
        anyhow::ensure!(r.ok, "list_archives: {}", r.message);
        Ok(r.archives)
    })
    .await?;
    let missing = if a.bootstrap_budget == 0 {
        Vec::new()
    } else {
        missing_terrains(&a.bootstrap_terrains, &stored)
    };
    sup.say(&format!(
        "store has {} archive(s); bootstrapping: {}",
        stored.len(),
        if missing.is_empty() {
            "nothing".to_string()
        } else {
            missing.join(", ")
        }
    ));
    if !missing.is_empty() {
        or_stop(stop, async {
            vsr_ros::client::wait_for_service(
                &optimise,
                &rn.node,
                &rn.context,
                names::OPTIMISE,
                SERVICE_WAIT,
            )
            .await?;
            // The wait created our client's service-event writer (REQUEST_SENT /
            // RESPONSE_RECEIVED); give the recorder a moment to match it, so the bag has both
            // sides of the bootstrap calls.
            tokio::time::sleep(EVENT_WRITER_GRACE).await;
            Ok(())
        })
        .await?;
    }
    let mut progress = Box::pin(progress.async_stream());
    for terrain in &missing {
        let bar = ProgressBar::new(u64::from(a.bootstrap_budget));
        bar.set_style(
            ProgressStyle::with_template(
                "[launch] {msg:<22} [{bar:30}] {pos}/{len} evaluations ({elapsed})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_message(format!("bootstrap {terrain}"));
        let plain = bar.is_hidden();
        let req = OptimiseRequest {
            algorithm: "map-elites".into(),
            terrain: terrain.clone(),
            budget: a.bootstrap_budget,
            batch_size: a.bootstrap_batch,
            seed: a.seed,
            wait: true,
        };
        // Generous: the work itself, at a pessimistic second per simulated 5 s per evaluation.
        let timeout = Duration::from_secs_f64(
            120.0 + f64::from(a.bootstrap_budget) * (a.episode / 5.0).max(0.2),
        );
        let call = vsr_ros::client::call(&optimise, names::OPTIMISE, req, timeout);
        tokio::pin!(call);
        let mut last_shown = 0u64;
        let resp = loop {
            tokio::select! {
                r = &mut call => break r,
                _ = stop.wait() => { bar.abandon(); anyhow::bail!("stopped") },
                p = progress.next() => {
                    if let Some(Ok((p, _))) = p {
                        if p.terrain == *terrain && !p.done {
                            bar.set_position(p.evaluations);
                            let quarter = u64::from(a.bootstrap_budget).div_ceil(4).max(1);
                            if plain && p.evaluations >= last_shown + quarter {
                                last_shown = p.evaluations;
                                sup.say(&format!(
                                    "bootstrap {terrain}: {}/{} evaluations, best {:.3}, coverage {:.2}",
                                    p.evaluations, p.budget, p.best_fitness, p.coverage
                                ));
                            }
                        }
                    }
                }
            }
        };
        bar.finish_and_clear();
        let resp = resp?;
        anyhow::ensure!(
            resp.ok,
            "bootstrap optimisation on {terrain} failed: {}",
            resp.message
        );
        sup.say(&format!(
            "bootstrap {terrain}: done, {} elites, best fitness {:.3} ({})",
            resp.summary.elites, resp.summary.best_fitness, resp.message
        ));
    }
    // The live robot (sim_1) runs the gait the repertoire serves for flat ground.
    let report = TerrainReport {
        header: Header {
            stamp: vsr_msgs::builtin_interfaces::Time::now(),
            frame_id: String::new(),
        },
        terrain: "flat".into(),
    };
    if let Err(e) = terrain_pub.publish(report) {
        sup.say(&format!(
            "could not report the terrain to the live robot: {e:?}"
        ));
    }
    sup.say(&format!(
        "{SERVING}: the suite is up. Try:\n  vsr call get-gait --terrain spiky\n  ros2 service call {} \
         vsr_msgs/srv/GetGait \"{{terrain: spiky}}\"\n  (Ctrl-C stops every node and closes the bag)",
        names::GET_GAIT
    ));
    Ok(Serving {
        _terrain_pub: terrain_pub,
        _spin: spin,
        _node: rn,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_terrains_without_an_archive_are_missing() {
        let stored = vec![vsr_msgs::ArchiveSummary {
            terrain: "flat".into(),
            ..Default::default()
        }];
        let want = vec!["flat".to_string(), "spiky".to_string(), String::new()];
        assert_eq!(missing_terrains(&want, &stored), vec!["spiky".to_string()]);
        assert_eq!(missing_terrains(&want, &[]).len(), 2);
    }
}
