//! The recorder node `/vsr/recorder` (`recorder`, `vsr record`).
//!
//! Subscribes (raw, see [`super::raw`]) to the suite's known topics at start and, every 200 ms,
//! to any newly discovered `/vsr/...` topic or `<service>/_service_event` topic whose type
//! `vsr_msgs` defines. Reader QoS follows the publishers (reliable only if they all are,
//! transient-local only if they all are), with a deep history so a full-rate publisher is not
//! dropped; a known latched topic (`/vsr/gait`, `/vsr/terrain`) gets a transient-local reader,
//! so a late or restarted recorder still gets the last message, and `/vsr/terrain`, which
//! volatile publishers use too, a volatile one beside it (each message is written once). A topic's channel is added to the bag
//! with its first message, with one offered QoS profile per discovered publisher (reliability and durability from discovery; history and
//! depth from the known list, else `unknown`/0 as rosbag2 writes for unknown history).
//! Each sample's DDS sequence number is tracked per publisher: a gap is a dropped message and
//! is counted in the summary.
//!
//! Stops on SIGINT/SIGTERM, `--duration` or `VSR_RUN_SECS`, closes the bag and prints a one-line
//! JSON summary on stdout. `BagWriter` writes a chunk at least every second, so a SIGKILL loses at
//! most the last second (`vsr bag recover`).

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::Context as _;
use clap::Parser;
use futures::StreamExt;
use ros2_client::dds::rustdds::{
    self, policy, DomainParticipant, QosPolicies, QosPolicyBuilder, Subscriber, TopicKind, GUID,
};
use ros2_client::QosProfile;
use vsr_bag::qos::{Durability, History, Reliability};
use vsr_bag::{BagWriter, BagWriterOptions, ChannelId, Compression, MetadataVersion};
use vsr_ros::{shutdown, NodeSpec, RosNode, Shutdown};

use super::raw::{timestamp_ns, RawAdapter, RawCdr};
use super::types::{known_topics, ros_type_of_dds, service_kind_of, ServiceKind};
use crate::cli::CliError;

/// Options of `vsr record` (after any `--ros-args … --`).
#[derive(Debug, Clone, Parser)]
#[command(
    name = "record",
    about = "Record every topic and service call of the suite"
)]
pub struct RecordArgs {
    /// Bag directory (must be new or empty); default `bags/<UTC timestamp>`.
    #[arg(long, short = 'o')]
    pub out: Option<PathBuf>,
    /// Write metadata.yaml version 8 (QoS as Humble reads it) instead of 9.
    #[arg(long)]
    pub humble: bool,
    /// Zstd chunk compression.
    #[arg(long)]
    pub zstd: bool,
    /// Stop after this many seconds.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Record only the known topics (no graph discovery).
    #[arg(long)]
    pub no_discovery: bool,
}

/// What a recording wrote (printed as JSON at the end).
#[derive(Debug, Clone, serde::Serialize)]
pub struct RecordSummary {
    /// The bag directory.
    pub bag: PathBuf,
    /// Messages written.
    pub messages: u64,
    /// Payload bytes written.
    pub bytes: u64,
    /// Wall seconds from start to close.
    pub seconds: f64,
    /// Messages per topic (service-event topics included).
    pub topics: BTreeMap<String, u64>,
    /// Messages lost on the wire: gaps in the publishers' sequence numbers.
    pub gaps: u64,
    /// The gaps per topic (topics without gaps left out).
    pub gaps_by_topic: BTreeMap<String, u64>,
    /// Messages that could not be written.
    pub write_errors: u64,
    /// Why it stopped.
    pub stop: String,
}

/// Runs the recorder with the process arguments (without the program name). Bad arguments get
/// one line on stderr (`error: record: …`) and exit code 2, before any DDS, as every `vsr`
/// command does; other failures are returned.
pub fn run_record(argv: Vec<String>) -> anyhow::Result<()> {
    match run_record_cli(argv) {
        Ok(()) => Ok(()),
        Err(CliError::Input(m)) => {
            eprintln!("error: record: {m}");
            std::process::exit(2)
        }
        Err(CliError::Runtime(e)) => Err(e),
    }
}

/// [`run_record`] with bad input as [`CliError::Input`] (exit code 2) instead of an exit.
pub fn run_record_cli(argv: Vec<String>) -> Result<(), CliError> {
    let ours = argv.iter().take_while(|a| *a != "--ros-args");
    if ours.clone().any(|a| a == "--help" || a == "-h") {
        use clap::CommandFactory;
        print!("{}", RecordArgs::command().render_help());
        return Ok(());
    }
    parse_args(&argv).map_err(CliError::Input)?;
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    let summary = rt.block_on(record(argv))?;
    println!(
        "{}",
        serde_json::to_string(&summary).map_err(|e| CliError::Runtime(e.into()))?
    );
    Ok(())
}

/// The longest `--duration`, s (about 31 years; `vsr launch` has the same bound).
pub const MAX_DURATION_S: f64 = 1e9;

/// `--duration` as a duration: a positive number of seconds below [`MAX_DURATION_S`].
pub fn duration_of(secs: f64) -> Result<Duration, String> {
    if secs > 0.0 && secs < MAX_DURATION_S {
        if let Ok(d) = Duration::try_from_secs_f64(secs) {
            return Ok(d);
        }
    }
    Err(format!(
        "--duration {secs}: must be a positive number of seconds below {MAX_DURATION_S:e}"
    ))
}

/// Parses and checks the recorder's arguments (`argv` may hold `--ros-args … --`) without
/// touching DDS; the error is one line naming the problem.
pub fn parse_args(argv: &[String]) -> Result<RecordArgs, String> {
    let (_, rest) = vsr_ros::RosArgs::parse(argv).map_err(|e| e.to_string())?;
    let args = RecordArgs::try_parse_from(std::iter::once("record".to_string()).chain(rest))
        .map_err(|e| crate::cli::error::clap_one_line(&e))?;
    if let Some(d) = args.duration {
        duration_of(d)?;
    }
    Ok(args)
}

/// `bags/<YYYY_MM_DD-HH_MM_SS>` (UTC), as `ros2 bag record` names its default output.
pub fn default_bag_dir() -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    PathBuf::from("bags").join(format!(
        "{y:04}_{m:02}_{d:02}-{:02}_{:02}_{:02}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    ))
}

struct Topic {
    topic: String,
    ros_type: String,
    service: Option<Box<dyn ServiceKind>>,
    history: Option<(History, u32)>,
}

/// One reader of a topic: (reliable, transient-local).
type ReaderQos = (bool, bool);

/// What the readers of one topic share: its bag channel (added with the first message) and the
/// last sequence number seen from each publisher (gaps are lost messages).
#[derive(Default)]
struct TopicState {
    channel: Option<ChannelId>,
    last_seq: HashMap<GUID, i64>,
}

struct Recorder {
    writer: Arc<BagWriter>,
    participant: DomainParticipant,
    subscriber: Subscriber,
    subscribed: Mutex<HashSet<String>>,
    tasks: Mutex<Vec<tokio::task::JoinHandle<()>>>,
    stop: Shutdown,
    gaps: Mutex<BTreeMap<String, u64>>,
    write_errors: AtomicU64,
}

fn dds_err(e: impl std::fmt::Debug) -> anyhow::Error {
    anyhow::anyhow!("DDS: {e:?}")
}

/// The publishers of DDS topic `rt<topic>`: (reliable, transient-local) each.
fn publishers(dp: &DomainParticipant, topic: &str) -> Vec<(bool, bool)> {
    let dds = format!("rt{topic}");
    dp.discovered_writers()
        .iter()
        .filter(|w| w.publication_topic_data.topic_name == dds)
        .map(|w| {
            let p = &w.publication_topic_data;
            (
                matches!(p.reliability, Some(policy::Reliability::Reliable { .. })),
                matches!(
                    p.durability,
                    Some(
                        policy::Durability::TransientLocal
                            | policy::Durability::Transient
                            | policy::Durability::Persistent
                    )
                ),
            )
        })
        .collect()
}

fn reader_qos(reliable: bool, transient_local: bool) -> QosPolicies {
    let b = QosPolicyBuilder::new()
        .history(policy::History::KeepLast { depth: 5000 })
        .durability(if transient_local {
            policy::Durability::TransientLocal
        } else {
            policy::Durability::Volatile
        });
    let b = if reliable {
        b.reliability(policy::Reliability::Reliable {
            max_blocking_time: rustdds::Duration::from_millis(100),
        })
    } else {
        b.reliability(policy::Reliability::BestEffort)
    };
    b.build()
}

impl Recorder {
    /// Subscribes to `t` unless already subscribed, with one reader per entry of `readers`
    /// (reliable?, transient-local?: what its publishers use).
    ///
    /// A latched topic gets two: a transient-local reader, which receives the latched
    /// publishers' last message however late the recorder starts (or restarts), and a volatile
    /// one for volatile publishers, which DDS does not match with a transient-local reader.
    /// Readers of one topic read the participant's single cache of it, so each sees every
    /// sample: with several readers a sample at or below its publisher's last sequence number
    /// is a copy and is skipped, and the bag gets each message once.
    fn subscribe(self: &Arc<Self>, t: Topic, readers: &[ReaderQos]) -> anyhow::Result<()> {
        if !self
            .subscribed
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(t.topic.clone())
        {
            return Ok(());
        }
        let t = Arc::new(t);
        let state = Arc::new(Mutex::new(TopicState::default()));
        let dedup = readers.len() > 1;
        for &(reliable, transient_local) in readers {
            let qos = reader_qos(reliable, transient_local);
            let dds_topic = self
                .participant
                .create_topic(
                    format!("rt{}", t.topic),
                    vsr_msgs::dds_type_name(&t.ros_type),
                    &qos,
                    TopicKind::NoKey,
                )
                .map_err(dds_err)?;
            let reader = self
                .subscriber
                .create_simple_datareader_no_key::<RawCdr, RawAdapter>(&dds_topic, Some(qos))
                .map_err(dds_err)?;
            tracing::info!(
                "recording {} ({}, {}, {})",
                t.topic,
                t.ros_type,
                if reliable { "reliable" } else { "best effort" },
                if transient_local {
                    "transient local"
                } else {
                    "volatile"
                }
            );
            let me = Arc::clone(self);
            let t = Arc::clone(&t);
            let state = Arc::clone(&state);
            let handle = tokio::spawn(async move {
                let stream = reader.as_async_stream();
                futures::pin_mut!(stream);
                loop {
                    let item = tokio::select! {
                        _ = me.stop.wait() => break,
                        item = stream.next() => item,
                    };
                    let dcc = match item {
                        None => break,
                        Some(Err(e)) => {
                            tracing::warn!("{}: read error {e:?}", t.topic);
                            continue;
                        }
                        Some(Ok(d)) => d,
                    };
                    let log_time = vsr_bag::now_ns();
                    let seq = i64::from(dcc.sequence_number);
                    let ch = {
                        let mut st = state.lock().unwrap_or_else(|e| e.into_inner());
                        match st.last_seq.get(&dcc.writer_guid).copied() {
                            Some(prev) if dedup && seq <= prev => continue,
                            Some(prev) if seq > prev + 1 => {
                                *me.gaps
                                    .lock()
                                    .unwrap_or_else(|e| e.into_inner())
                                    .entry(t.topic.clone())
                                    .or_default() += (seq - prev - 1) as u64;
                            }
                            _ => {}
                        }
                        st.last_seq.insert(dcc.writer_guid, seq);
                        match st.channel {
                            Some(c) => c,
                            None => match me.add_channel(&t) {
                                Ok(c) => *st.channel.insert(c),
                                Err(e) => {
                                    tracing::error!("{}: cannot add to the bag: {e:#}", t.topic);
                                    break;
                                }
                            },
                        }
                    };
                    let publish_time = dcc
                        .write_options
                        .source_timestamp()
                        .and_then(timestamp_ns)
                        .unwrap_or(log_time);
                    if let Err(e) =
                        me.writer
                            .write_cdr(ch, &dcc.sample.data, log_time, publish_time)
                    {
                        if me.write_errors.fetch_add(1, Ordering::Relaxed) == 0 {
                            tracing::error!("{}: cannot write: {e}", t.topic);
                        }
                    }
                }
            });
            self.tasks
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push(handle);
        }
        Ok(())
    }

    /// The bag channel of `t`, with one offered QoS per discovered publisher.
    fn add_channel(&self, t: &Topic) -> anyhow::Result<ChannelId> {
        if let Some(kind) = &t.service {
            let service = t
                .topic
                .strip_suffix(vsr_bag::SERVICE_EVENT_SUFFIX)
                .unwrap_or(&t.topic);
            return Ok(kind.add_channel(&self.writer, service)?);
        }
        let (history, depth) = t.history.unwrap_or((History::Unknown, 0));
        let mut offered: Vec<vsr_bag::QosProfile> = publishers(&self.participant, &t.topic)
            .into_iter()
            .map(|(rel, tl)| vsr_bag::QosProfile {
                history,
                depth,
                reliability: if rel {
                    Reliability::Reliable
                } else {
                    Reliability::BestEffort
                },
                durability: if tl {
                    Durability::TransientLocal
                } else {
                    Durability::Volatile
                },
                ..vsr_bag::QosProfile::default()
            })
            .collect();
        if offered.is_empty() {
            offered.push(vsr_bag::QosProfile::default());
        }
        let definition = vsr_msgs::definition_of(&t.ros_type)?;
        Ok(self
            .writer
            .add_topic(&t.topic, &t.ros_type, &definition, &offered)?)
    }

    /// Subscribes to newly discovered topics of the suite.
    fn discover(self: &Arc<Self>) {
        let mut found: BTreeMap<String, String> = BTreeMap::new();
        for w in self.participant.discovered_writers() {
            let p = &w.publication_topic_data;
            let Some(topic) = p.topic_name.strip_prefix("rt") else {
                continue;
            };
            if !(topic.starts_with("/vsr/") || topic == "/clock") {
                continue;
            }
            found.insert(topic.to_string(), p.type_name.clone());
        }
        for (topic, dds_type) in found {
            if self
                .subscribed
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .contains(&topic)
            {
                continue;
            }
            let t = if topic.ends_with(vsr_bag::SERVICE_EVENT_SUFFIX) {
                let Some(kind) = service_kind_of(&dds_type) else {
                    continue;
                };
                Topic {
                    topic: topic.clone(),
                    ros_type: format!("{}_Event", kind.ros_type()),
                    service: Some(kind),
                    history: None,
                }
            } else {
                let Some(ros_type) = ros_type_of_dds(&dds_type) else {
                    continue;
                };
                Topic {
                    topic: topic.clone(),
                    ros_type,
                    service: None,
                    history: None,
                }
            };
            let pubs = publishers(&self.participant, &topic);
            let reliable = !pubs.is_empty() && pubs.iter().all(|p| p.0);
            let transient_local = !pubs.is_empty() && pubs.iter().all(|p| p.1);
            if let Err(e) = self.subscribe(t, &[(reliable, transient_local)]) {
                tracing::warn!("{topic}: cannot subscribe: {e:#}");
            }
        }
    }
}

fn history_of(q: &QosProfile) -> (History, u32) {
    match q.history {
        ros2_client::qos::History::KeepLast { depth } => {
            (History::KeepLast, u32::try_from(depth).unwrap_or(u32::MAX))
        }
        ros2_client::qos::History::KeepAll => (History::KeepAll, 0),
    }
}

/// Records until stopped; returns what was written. `argv` may hold `--ros-args … --`.
pub async fn record(argv: Vec<String>) -> anyhow::Result<RecordSummary> {
    let spec = NodeSpec {
        namespace: "/vsr".into(),
        name: "recorder".into(),
        parameters: vec![],
    };
    let args = parse_args(&argv).map_err(|m| anyhow::anyhow!("{m}"))?;
    let limit = match args.duration {
        Some(d) => Some(duration_of(d).map_err(|m| anyhow::anyhow!("{m}"))?),
        None => shutdown::run_limit_from_env(),
    };
    let (rn, _) = RosNode::start(&spec, &argv)?;
    let dir = args.out.clone().unwrap_or_else(default_bag_dir);
    let opts = BagWriterOptions {
        metadata_version: if args.humble {
            MetadataVersion::V8
        } else {
            MetadataVersion::V9
        },
        compression: if args.zstd {
            Compression::Zstd
        } else {
            Compression::None
        },
        ..BagWriterOptions::default()
    };
    let writer = Arc::new(
        BagWriter::create(&dir, opts)
            .with_context(|| format!("cannot create bag {}", dir.display()))?,
    );
    let participant = rn.context.domain_participant();
    let subscriber = participant
        .create_subscriber(&QosPolicyBuilder::new().build())
        .map_err(dds_err)?;
    let stop = Shutdown::new();
    let rec = Arc::new(Recorder {
        writer: Arc::clone(&writer),
        participant,
        subscriber,
        subscribed: Mutex::new(HashSet::new()),
        tasks: Mutex::new(Vec::new()),
        stop: stop.clone(),
        gaps: Mutex::new(BTreeMap::new()),
        write_errors: AtomicU64::new(0),
    });
    let t0 = Instant::now();
    for k in known_topics() {
        let reliable = matches!(
            k.qos.reliability,
            ros2_client::qos::Reliability::Reliable { .. }
        );
        let tl = k.qos.durability == ros2_client::qos::Durability::TransientLocal;
        // A latched topic with volatile publishers too: both readers (see `subscribe`).
        let readers: &[ReaderQos] = if tl && k.also_volatile {
            &[(reliable, true), (reliable, false)]
        } else {
            &[(reliable, tl)]
        };
        rec.subscribe(
            Topic {
                topic: k.topic.to_string(),
                ros_type: k.ros_type.to_string(),
                service: None,
                history: Some(history_of(&k.qos)),
            },
            readers,
        )?;
    }
    rn.logger.info(format!("recording into {}", dir.display()));
    let discovery = if args.no_discovery {
        None
    } else {
        let rec2 = Arc::clone(&rec);
        let stop2 = stop.clone();
        Some(tokio::spawn(async move {
            loop {
                rec2.discover();
                tokio::select! {
                    _ = stop2.wait() => break,
                    _ = tokio::time::sleep(Duration::from_millis(200)) => {}
                }
            }
        }))
    };
    let reason = shutdown::wait_for_stop(&stop, limit).await;
    if let Some(d) = discovery {
        let _ = d.await;
    }
    let tasks: Vec<_> = std::mem::take(&mut *rec.tasks.lock().unwrap_or_else(|e| e.into_inner()));
    for t in tasks {
        let _ = t.await;
    }
    let gaps_by_topic = std::mem::take(&mut *rec.gaps.lock().unwrap_or_else(|e| e.into_inner()));
    let write_errors = rec.write_errors.load(Ordering::Relaxed);
    drop(rec);
    let writer = Arc::try_unwrap(writer)
        .map_err(|_| anyhow::anyhow!("internal: bag writer still shared at close"))?;
    let stats = writer.close().context("closing the bag")?;
    let summary = RecordSummary {
        bag: stats.dir.clone(),
        messages: stats.messages,
        bytes: stats.payload_bytes,
        seconds: t0.elapsed().as_secs_f64(),
        topics: stats
            .topics
            .iter()
            .map(|t| (t.topic.clone(), t.messages))
            .collect(),
        gaps: gaps_by_topic.values().sum(),
        gaps_by_topic,
        write_errors,
        stop: format!("{reason:?}"),
    };
    rn.logger.info(format!(
        "bag {} closed: {} messages ({:?})",
        summary.bag.display(),
        summary.messages,
        reason
    ));
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_dir_is_a_utc_timestamp() {
        let d = default_bag_dir();
        let name = d.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        assert_eq!(d.parent(), Some(std::path::Path::new("bags")));
        assert_eq!(name.len(), 19, "{name}");
        assert!(name.starts_with("20"), "{name}");
        assert_eq!(&name[10..11], "-");
    }

    #[test]
    fn args() {
        let a = RecordArgs::try_parse_from(["record", "--out", "x", "--humble", "--zstd"])
            .expect("parse");
        assert!(a.humble && a.zstd);
        assert!(RecordArgs::try_parse_from(["record", "--bogus"]).is_err());
    }
}
