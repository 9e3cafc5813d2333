//! `vsr bag play`: republishes a bag with the recorded timing and QoS.
//!
//! One raw DDS writer per recorded topic, with the topic's recorded offered QoS (the first
//! profile; depth 0 or unknown history becomes keep-last 10, an unknown reliability/durability
//! the ROS default), so the bytes on the wire are the recorded ones. `--clock [HZ]` publishes
//! `rosgraph_msgs/Clock` on `/clock` (best effort, depth 1) with the bag time, and then the
//! recorded `/clock` messages are not replayed. `--services` sends each recorded request
//! (REQUEST_SENT events, or REQUEST_RECEIVED where no client side was recorded) **to the live
//! server** through a client of the service's type, as `ros2 bag play
//! --publish-service-requests` does; the `_service_event` messages themselves are not
//! republished (the player's clients publish their own REQUEST_SENT / RESPONSE_RECEIVED
//! events). At the end the writers wait (≤ 2 s) for reliable readers to acknowledge. Clock
//! ticks are generated as playback goes (`vsr_bag::Plan::iter`), so `--rate 1e-9 --clock`
//! starts at once and stops at the first SIGINT/SIGTERM.

use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Args;
use ros2_client::dds::rustdds::{self, no_key, QosPolicies, QosPolicyBuilder, TopicKind};
use vsr_bag::{schedule, BagMessage, BagReader, ChannelInfo, PlayItem, PlayOptions};
use vsr_ros::{qos, shutdown, NodeSpec, RosNode, Shutdown};

use super::raw::{check_le, RawAdapter, RawCdr};
use super::types::{service_kind_of, Replayer};
use crate::cli::CliError;

/// Options of `vsr bag play`.
#[derive(Debug, Clone, Args)]
pub struct PlayArgs {
    /// Bag directory (or .mcap file).
    pub bag: PathBuf,
    /// Speed factor (2 = twice as fast).
    #[arg(
        long,
        short = 'r',
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub rate: f64,
    /// Play again and again until interrupted.
    #[arg(long, short = 'l', name = "loop")]
    pub loop_: bool,
    /// Publish /clock with the bag time, at HZ of wall time (default 40, at most 1000).
    #[arg(
        long,
        num_args = 0..=1,
        default_missing_value = "40",
        value_name = "HZ",
        allow_negative_numbers = true
    )]
    pub clock: Option<f64>,
    /// Play only these topics (or services).
    #[arg(long, num_args = 1..)]
    pub topics: Option<Vec<String>>,
    /// Send the recorded service requests to the live servers.
    #[arg(long)]
    pub services: bool,
    /// Seconds to wait after creating the publishers (discovery), before the first message
    /// (at least 1 with --services: our clients' service-event writers must be matched first).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub delay: f64,
    /// After the delay, wait (at most 30 s) until every topic has a matched subscriber, plus
    /// 0.5 s for the subscribers to match back.
    #[arg(long)]
    pub wait_for_subscribers: bool,
}

/// What a replay did (printed as JSON).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct PlaySummary {
    /// Messages published.
    pub published: u64,
    /// Per topic.
    pub topics: BTreeMap<String, u64>,
    /// `/clock` ticks.
    pub clock_ticks: u64,
    /// Service requests sent.
    pub service_requests: u64,
    /// Of those, answered.
    pub service_responses: u64,
    /// Passes over the bag.
    pub loops: u64,
}

type RawWriter = no_key::DataWriter<RawCdr, RawAdapter>;

fn dds_qos(c: &ChannelInfo) -> QosPolicies {
    use vsr_bag::qos::{Durability, History, Reliability};
    let mut q = c.qos.first().copied().unwrap_or_default();
    if q.depth == 0 || !matches!(q.history, History::KeepLast | History::KeepAll) {
        q.history = History::KeepLast;
        q.depth = 10;
    }
    if !matches!(
        q.reliability,
        Reliability::Reliable | Reliability::BestEffort
    ) {
        q.reliability = Reliability::Reliable;
    }
    if !matches!(
        q.durability,
        Durability::Volatile | Durability::TransientLocal
    ) {
        q.durability = Durability::Volatile;
    }
    QosPolicies::from(ros2_client::QosProfile::from(&q))
}

/// The longest `--delay`, s (about 31 years: anything longer is a typo).
pub const MAX_DELAY_S: f64 = 1e9;

/// `--delay` as a duration: a number of seconds in [0, [`MAX_DELAY_S`]).
fn delay_of(secs: f64) -> Result<Duration, CliError> {
    if (0.0..MAX_DELAY_S).contains(&secs) {
        if let Ok(d) = Duration::try_from_secs_f64(secs) {
            return Ok(d);
        }
    }
    Err(CliError::input(format!(
        "--delay {secs}: must be a number of seconds >= 0 and below {MAX_DELAY_S:e}"
    )))
}

fn runtime(e: impl std::fmt::Display) -> CliError {
    CliError::Runtime(anyhow::anyhow!("{e}"))
}

/// Plays `args.bag`; bag and option problems are [`CliError::Input`].
pub fn play(args: &PlayArgs, ros_argv: &[String]) -> Result<PlaySummary, CliError> {
    delay_of(args.delay)?;
    let reader = BagReader::open(&args.bag).map_err(CliError::input)?;
    let messages = reader.messages().map_err(CliError::input)?;
    let opts = PlayOptions {
        rate: args.rate,
        topics: args.topics.clone(),
        clock_hz: args.clock,
        service_requests: args.services,
    };
    // Validate the options before any DDS.
    schedule(&messages, &opts).map_err(CliError::input)?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(runtime)?;
    rt.block_on(play_async(args, ros_argv, &messages, &opts))
}

async fn play_async(
    args: &PlayArgs,
    ros_argv: &[String],
    messages: &[BagMessage],
    opts: &PlayOptions,
) -> Result<PlaySummary, CliError> {
    let plan = schedule(messages, opts).map_err(CliError::input)?;
    let spec = NodeSpec {
        namespace: "/vsr".into(),
        name: "player".into(),
        parameters: vec![],
    };
    let (mut rn, rest) = RosNode::start(&spec, ros_argv).map_err(runtime)?;
    if !rest.is_empty() {
        return Err(CliError::input(format!("unknown arguments: {rest:?}")));
    }
    let dp = rn.context.domain_participant();
    let publisher = dp
        .create_publisher(&QosPolicyBuilder::new().build())
        .map_err(|e| runtime(format!("DDS: {e:?}")))?;
    let mut writers: HashMap<String, RawWriter> = HashMap::new();
    let mut replayers: HashMap<String, Arc<dyn Replayer>> = HashMap::new();
    for item in plan.items() {
        match item {
            PlayItem::Message { msg, .. } => {
                let c = &msg.channel;
                if writers.contains_key(&c.topic) {
                    continue;
                }
                let q = dds_qos(c);
                let topic = dp
                    .create_topic(
                        format!("rt{}", c.topic),
                        vsr_msgs::dds_type_name(&c.type_name),
                        &q,
                        TopicKind::NoKey,
                    )
                    .map_err(|e| runtime(format!("DDS topic {}: {e:?}", c.topic)))?;
                let w = publisher
                    .create_datawriter_no_key::<RawCdr, RawAdapter>(&topic, Some(q))
                    .map_err(|e| runtime(format!("DDS writer {}: {e:?}", c.topic)))?;
                writers.insert(c.topic.clone(), w);
            }
            PlayItem::ServiceRequest { msg, .. } => {
                let Some(service) = msg.channel.service.clone() else {
                    continue;
                };
                if replayers.contains_key(&service) {
                    continue;
                }
                let kind = service_kind_of(&msg.channel.type_name).ok_or_else(|| {
                    CliError::input(format!(
                        "{}: cannot replay requests of unknown service type {}",
                        service, msg.channel.type_name
                    ))
                })?;
                let r = kind.replayer(&mut rn, &service).map_err(runtime)?;
                replayers.insert(service, r);
            }
            PlayItem::Clock { .. } => {}
        }
    }
    // With --clock the recorded /clock is replaced by ours.
    if args.clock.is_some() {
        writers.remove("/clock");
    }
    let clock_writer = match args.clock {
        None => None,
        Some(_) => {
            let q = QosPolicies::from(qos::clock());
            let topic = dp
                .create_topic(
                    "rt/clock".to_string(),
                    vsr_msgs::dds_type_name(
                        <vsr_msgs::rosgraph_msgs::Clock as vsr_msgs::RosInterface>::TYPE,
                    ),
                    &q,
                    TopicKind::NoKey,
                )
                .map_err(|e| runtime(format!("DDS topic /clock: {e:?}")))?;
            Some(
                publisher
                    .create_datawriter_no_key::<RawCdr, RawAdapter>(&topic, Some(q))
                    .map_err(|e| runtime(format!("DDS writer /clock: {e:?}")))?,
            )
        }
    };
    let stop = Shutdown::new();
    let stop2 = stop.clone();
    let signals = tokio::spawn(async move { shutdown::wait_for_stop(&stop2, None).await });
    let delay = delay_of(args.delay)?;
    let t_wait = Instant::now();
    for r in replayers.values() {
        let left = delay
            .max(Duration::from_secs(5))
            .saturating_sub(t_wait.elapsed());
        if !r.wait(&rn, left).await {
            rn.logger
                .warn("a replayed service has no server (yet); requests may be lost");
        }
    }
    // Our clients publish their REQUEST_SENT / RESPONSE_RECEIVED events from writers created by
    // the waits above: give a running recorder a second to match them before the first request
    // (on loopback discovery takes milliseconds; a call can take less).
    let start_after = if replayers.is_empty() {
        delay
    } else {
        delay.max(Duration::from_secs(1))
    };
    tokio::select! {
        _ = stop.wait() => {},
        _ = tokio::time::sleep(start_after.saturating_sub(t_wait.elapsed())) => {},
    }
    if args.wait_for_subscribers {
        // A subscriber per topic in the DDS graph (RustDDS has no matched-subscription query).
        let unmatched = || {
            let readers: std::collections::HashSet<String> = dp
                .discovered_readers()
                .iter()
                .map(|r| r.subscription_topic_data.topic_name.clone())
                .collect();
            writers
                .keys()
                .filter(|t| !readers.contains(&format!("rt{t}")))
                .count()
        };
        let t = Instant::now();
        while !stop.is_triggered() && t.elapsed() < Duration::from_secs(30) && unmatched() > 0 {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        if unmatched() > 0 {
            rn.logger
                .warn("some topics have no subscriber after 30 s; playing anyway");
        }
        tokio::time::sleep(Duration::from_millis(500)).await;
    }
    let mut summary = PlaySummary::default();
    let mut calls = Vec::new();
    let mut warned_be = false;
    'outer: loop {
        let t0 = tokio::time::Instant::now();
        // Clock ticks are generated as the plan is walked: a tiny --rate plans nothing ahead.
        for item in plan.iter() {
            // An offset beyond any instant (a tiny --rate) is never reached: wait for the stop.
            let Some(due) = t0.checked_add(item.at()) else {
                stop.wait().await;
                break 'outer;
            };
            tokio::select! {
                _ = stop.wait() => break 'outer,
                _ = tokio::time::sleep_until(due) => {},
            }
            match item {
                PlayItem::Message { msg, .. } => {
                    let Some(w) = writers.get(&msg.channel.topic) else {
                        continue;
                    };
                    if let Err(e) = check_le(&msg.data) {
                        if !warned_be {
                            rn.logger
                                .warn(format!("{}: {e}; skipped", msg.channel.topic));
                            warned_be = true;
                        }
                        continue;
                    }
                    let ts = rustdds::Timestamp::now();
                    let raw = RawCdr {
                        data: msg.data.clone(),
                    };
                    match w.async_write(raw, Some(ts)).await {
                        Ok(()) => {
                            summary.published += 1;
                            *summary.topics.entry(msg.channel.topic.clone()).or_default() += 1;
                        }
                        Err(e) => rn
                            .logger
                            .warn(format!("{}: publish failed: {e:?}", msg.channel.topic)),
                    }
                }
                PlayItem::Clock { time, .. } => {
                    if let Some(w) = &clock_writer {
                        let data =
                            vsr_msgs::cdr::encode(&vsr_msgs::rosgraph_msgs::Clock { clock: time })
                                .map_err(runtime)?;
                        if w.write(RawCdr { data }, None).is_ok() {
                            summary.clock_ticks += 1;
                        }
                    }
                }
                PlayItem::ServiceRequest { msg, .. } => {
                    let Some(r) = msg.channel.service.as_ref().and_then(|s| replayers.get(s))
                    else {
                        continue;
                    };
                    match r.send(msg, Duration::from_secs(30)) {
                        Ok(h) => {
                            summary.service_requests += 1;
                            calls.push(h);
                        }
                        Err(e) => rn.logger.warn(format!("{e:#}")),
                    }
                }
            }
        }
        summary.loops += 1;
        if !args.loop_ || plan.is_empty() {
            break;
        }
    }
    for w in writers.values() {
        let _ = w.wait_for_acknowledgments(Duration::from_secs(2));
    }
    for h in calls {
        let answered = tokio::select! {
            _ = stop.wait() => false,
            r = h => r.unwrap_or(false),
        };
        summary.service_responses += u64::from(answered);
    }
    if summary.service_requests > 0 && !stop.is_triggered() {
        // Our clients publish REQUEST_SENT / RESPONSE_RECEIVED service events (reliable, but
        // volatile and not awaited): give the last ones a moment to leave before the process
        // and its DDS writers go away, so a recorder sees every one.
        tokio::select! {
            _ = stop.wait() => {},
            _ = tokio::time::sleep(Duration::from_millis(500)) => {},
        }
    }
    signals.abort();
    Ok(summary)
}
