//! [`BagWriter`]: a rosbag2 bag directory (`metadata.yaml` + one `.mcap`) written the way
//! rosbag2's mcap storage plugin writes it (ROS-NOTES §3):
//! * MCAP header profile `ros2`; chunked, with message/chunk indexes, statistics and summary;
//!   optional zstd chunk compression;
//! * one `ros2msg` schema per type (definition with `MSG:` dependencies), one `cdr` channel per
//!   topic with metadata `offered_qos_profiles` (YAML text) and `topic_type_hash` (empty);
//! * messages = 4-byte encapsulation header + CDR body, `log_time` = receive time,
//!   `publish_time` = send time, `sequence` = 0 as rosbag2 does;
//! * at close a metadata record `rosbag2` (`serialized_metadata`, `ros_distro`), the summary and
//!   `metadata.yaml`.
//!
//! Crash safety: the open chunk is finished and written out whenever its oldest message is
//! half a flush interval old (checked by a background thread and on every write), so no message
//! stays in memory longer than `flush_interval` (default 1 s). After a SIGKILL the file is a
//! valid MCAP prefix whose last, partial chunk [`crate::recover`] drops.

use crate::error::{io_err, mcap_err, BagError, Result};
use crate::metadata::{
    BagMetadata, FileInformation, MetadataVersion, Nanoseconds, NanosecondsSinceEpoch,
    TopicMetadata, TopicWithMessageCount,
};
use crate::qos::{profiles_to_string, QosProfile};
use serde::Serialize;
use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use vsr_msgs::service_msgs::ServiceEventInfo;
use vsr_msgs::{RosInterface, RosService, ServiceEvent};

/// Nanoseconds since the Unix epoch, now (the clock rosbag2 stamps `log_time` with).
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
        .unwrap_or(0)
}

/// Chunk compression.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Compression {
    /// Uncompressed chunks (rosbag2's default).
    #[default]
    None,
    /// Zstandard chunks (needs the `zstd` feature).
    Zstd,
}

/// How to write a bag.
#[derive(Clone, Debug)]
pub struct BagWriterOptions {
    /// metadata.yaml version: 9 (Jazzy, default) or 8 (Humble-readable QoS).
    pub metadata_version: MetadataVersion,
    /// `ros_distro` to record (default: `jazzy` for v9, `humble` for v8).
    pub ros_distro: Option<String>,
    /// Chunk compression.
    pub compression: Compression,
    /// Target uncompressed chunk size in bytes (a chunk is also cut by the flush interval).
    pub chunk_size: u64,
    /// No message stays unwritten longer than this (ROS-NOTES / issue 6: at most 1 s).
    pub flush_interval: Duration,
    /// Run a background thread that enforces `flush_interval` even when no message arrives.
    pub background_flush: bool,
    /// `custom_data` of metadata.yaml.
    pub custom_data: BTreeMap<String, String>,
}

impl Default for BagWriterOptions {
    fn default() -> Self {
        BagWriterOptions {
            metadata_version: MetadataVersion::V9,
            ros_distro: None,
            compression: Compression::None,
            chunk_size: 1024 * 1024,
            flush_interval: Duration::from_secs(1),
            background_flush: true,
            custom_data: BTreeMap::new(),
        }
    }
}

/// A topic (channel) of a [`BagWriter`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ChannelId(usize);

impl ChannelId {
    /// Index of the channel in the writer, in order of creation.
    pub fn index(self) -> usize {
        self.0
    }
}

/// The `<service>/_service_event` channel of service `S`.
pub struct ServiceChannel<S> {
    id: ChannelId,
    _service: PhantomData<fn() -> S>,
}

impl<S> Clone for ServiceChannel<S> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<S> Copy for ServiceChannel<S> {}
impl<S> std::fmt::Debug for ServiceChannel<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ServiceChannel({})", self.id.0)
    }
}

impl<S> ServiceChannel<S> {
    /// The underlying channel.
    pub fn channel(&self) -> ChannelId {
        self.id
    }
}

/// Which side(s) of a call to record, as rclcpp's service introspection would publish them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CallSide {
    /// The server's events: REQUEST_RECEIVED, RESPONSE_SENT.
    Server,
    /// The client's events: REQUEST_SENT, RESPONSE_RECEIVED.
    Client,
    /// All four.
    Both,
}

/// One completed (or unanswered) service call, to record as service events.
#[derive(Debug)]
pub struct ServiceCall<'a, S: RosService> {
    /// Gid of the calling client (16 bytes, Jazzy's `char[16] client_gid`).
    pub client_gid: [u8; 16],
    /// The client's sequence number of the call.
    pub sequence_number: i64,
    /// The request.
    pub request: &'a S::Request,
    /// The response, `None` if none was sent/received.
    pub response: Option<&'a S::Response>,
    /// When the request was sent/received, ns since the epoch.
    pub request_time_ns: u64,
    /// When the response was sent/received, ns since the epoch.
    pub response_time_ns: u64,
    /// Which events to write.
    pub side: CallSide,
}

/// Per-topic figures of a writer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TopicStats {
    /// Topic name.
    pub topic: String,
    /// ROS type.
    pub type_name: String,
    /// Messages written.
    pub messages: u64,
    /// The service name if this is a `_service_event` channel.
    pub service: Option<String>,
}

/// What a writer has written so far (or in total, from [`BagWriter::close`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WriterStats {
    /// The bag directory.
    pub dir: PathBuf,
    /// The storage file.
    pub mcap_path: PathBuf,
    /// Every topic, in order of creation.
    pub topics: Vec<TopicStats>,
    /// Messages written (all topics).
    pub messages: u64,
    /// Payload bytes written (encapsulation header + CDR).
    pub payload_bytes: u64,
    /// First and last log time, ns since the epoch.
    pub start_ns: Option<u64>,
    /// Last log time.
    pub end_ns: Option<u64>,
    /// Chunks cut by the flush interval or by `flush()`.
    pub flushes: u64,
}

struct ChannelState {
    mcap_id: u16,
    topic: String,
    type_name: String,
    qos: Vec<QosProfile>,
    messages: u64,
    service: Option<String>,
}

/// The MCAP file plus the bookkeeping metadata.yaml needs; shared by the writer and recovery.
pub(crate) struct Sink {
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    path: PathBuf,
    pub(crate) version: MetadataVersion,
    distro: String,
    custom_data: BTreeMap<String, String>,
    channels: Vec<ChannelState>,
    by_topic: HashMap<String, usize>,
    schemas: HashMap<(String, String), u16>,
    messages: u64,
    payload_bytes: u64,
    start_ns: Option<u64>,
    end_ns: Option<u64>,
    pending_since: Option<Instant>,
    flushes: u64,
    scratch: Vec<u8>,
}

impl Sink {
    pub(crate) fn create(
        path: &Path,
        version: MetadataVersion,
        distro: Option<String>,
        compression: Compression,
        chunk_size: u64,
        custom_data: BTreeMap<String, String>,
    ) -> Result<Self> {
        let file = File::create(path).map_err(io_err(path))?;
        let compression = match compression {
            Compression::None => None,
            #[cfg(feature = "zstd")]
            Compression::Zstd => Some(mcap::Compression::Zstd),
            #[cfg(not(feature = "zstd"))]
            Compression::Zstd => return Err(BagError::CompressionUnavailable),
        };
        let opts = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!("vsr-bag {} (mcap-rs)", env!("CARGO_PKG_VERSION")))
            .compression(compression)
            .chunk_size(Some(chunk_size))
            .use_chunks(true);
        #[cfg(feature = "zstd")]
        let opts = opts.compression_threads(0);
        let mcap = opts.create(BufWriter::new(file)).map_err(mcap_err(path))?;
        Ok(Sink {
            mcap: Some(mcap),
            path: path.to_path_buf(),
            version,
            distro: distro.unwrap_or_else(|| version.default_distro().to_string()),
            custom_data,
            channels: Vec::new(),
            by_topic: HashMap::new(),
            schemas: HashMap::new(),
            messages: 0,
            payload_bytes: 0,
            start_ns: None,
            end_ns: None,
            pending_since: None,
            flushes: 0,
            scratch: Vec::with_capacity(4096),
        })
    }

    fn mcap(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>> {
        self.mcap.as_mut().ok_or(BagError::Closed)
    }

    pub(crate) fn add_channel(
        &mut self,
        topic: &str,
        type_name: &str,
        schema_encoding: &str,
        definition: &str,
        qos: &[QosProfile],
        service: Option<String>,
    ) -> Result<ChannelId> {
        if let Some(&i) = self.by_topic.get(topic) {
            let existing = &self.channels[i].type_name;
            if existing != type_name {
                return Err(BagError::TypeConflict {
                    topic: topic.to_string(),
                    existing: existing.clone(),
                    requested: type_name.to_string(),
                });
            }
            return Ok(ChannelId(i));
        }
        let path = self.path.clone();
        let key = (type_name.to_string(), definition.to_string());
        let schema_id = match self.schemas.get(&key) {
            Some(&id) => id,
            None => {
                let id = self
                    .mcap()?
                    .add_schema(type_name, schema_encoding, definition.as_bytes())
                    .map_err(mcap_err(&path))?;
                self.schemas.insert(key, id);
                id
            }
        };
        let mut meta = BTreeMap::new();
        meta.insert(
            "offered_qos_profiles".to_string(),
            profiles_to_string(qos, self.version.qos_format()),
        );
        meta.insert("topic_type_hash".to_string(), String::new());
        let mcap_id = self
            .mcap()?
            .add_channel(schema_id, topic, "cdr", &meta)
            .map_err(mcap_err(&path))?;
        self.channels.push(ChannelState {
            mcap_id,
            topic: topic.to_string(),
            type_name: type_name.to_string(),
            qos: qos.to_vec(),
            messages: 0,
            service,
        });
        self.by_topic
            .insert(topic.to_string(), self.channels.len() - 1);
        Ok(ChannelId(self.channels.len() - 1))
    }

    pub(crate) fn write_raw(
        &mut self,
        ch: ChannelId,
        data: &[u8],
        log_time: u64,
        publish_time: u64,
        sequence: u32,
    ) -> Result<()> {
        let path = self.path.clone();
        let state = self
            .channels
            .get(ch.0)
            .ok_or(BagError::UnknownChannel(ch.0))?;
        let header = mcap::records::MessageHeader {
            channel_id: state.mcap_id,
            sequence,
            log_time,
            publish_time,
        };
        self.mcap()?
            .write_to_known_channel(&header, data)
            .map_err(mcap_err(&path))?;
        self.channels[ch.0].messages += 1;
        self.messages += 1;
        self.payload_bytes += data.len() as u64;
        self.start_ns = Some(self.start_ns.map_or(log_time, |s| s.min(log_time)));
        self.end_ns = Some(self.end_ns.map_or(log_time, |e| e.max(log_time)));
        if self.pending_since.is_none() {
            self.pending_since = Some(Instant::now());
        }
        Ok(())
    }

    fn write_value<T: Serialize>(
        &mut self,
        ch: ChannelId,
        value: &T,
        log_time: u64,
        publish_time: u64,
    ) -> Result<()> {
        let mut buf = std::mem::take(&mut self.scratch);
        buf.clear();
        let r = vsr_msgs::cdr::encode_into(value, &mut buf)
            .map_err(BagError::from)
            .and_then(|()| self.write_raw(ch, &buf, log_time, publish_time, 0));
        self.scratch = buf;
        r
    }

    /// Finishes the open chunk and writes it out, if it holds anything.
    pub(crate) fn flush(&mut self) -> Result<()> {
        if self.pending_since.take().is_some() {
            let path = self.path.clone();
            self.mcap()?.flush().map_err(mcap_err(&path))?;
            self.flushes += 1;
        }
        Ok(())
    }

    fn flush_if_older(&mut self, age: Duration) -> Result<()> {
        match self.pending_since {
            Some(t) if t.elapsed() >= age => self.flush(),
            _ => Ok(()),
        }
    }

    pub(crate) fn metadata(&self) -> BagMetadata {
        let start = self.start_ns.unwrap_or(0);
        let duration = self.end_ns.unwrap_or(start).saturating_sub(start);
        let file_name = self
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        BagMetadata {
            version: self.version.number(),
            storage_identifier: "mcap".to_string(),
            duration: Nanoseconds {
                nanoseconds: duration,
            },
            starting_time: NanosecondsSinceEpoch {
                nanoseconds_since_epoch: start,
            },
            message_count: self.messages,
            topics_with_message_count: self
                .channels
                .iter()
                .map(|c| TopicWithMessageCount {
                    topic_metadata: TopicMetadata {
                        name: c.topic.clone(),
                        type_name: c.type_name.clone(),
                        serialization_format: "cdr".to_string(),
                        offered_qos_profiles: self.version.qos_value(&c.qos),
                        type_description_hash: String::new(),
                    },
                    message_count: c.messages,
                })
                .collect(),
            compression_format: String::new(),
            compression_mode: String::new(),
            relative_file_paths: vec![file_name.clone()],
            files: vec![FileInformation {
                path: file_name,
                starting_time: NanosecondsSinceEpoch {
                    nanoseconds_since_epoch: start,
                },
                duration: Nanoseconds {
                    nanoseconds: duration,
                },
                message_count: self.messages,
            }],
            custom_data: Some(self.custom_data.clone()),
            ros_distro: self.distro.clone(),
        }
    }

    /// Writes the `rosbag2` metadata record and the summary; returns the metadata.
    pub(crate) fn finish(&mut self) -> Result<BagMetadata> {
        let meta = self.metadata();
        let path = self.path.clone();
        let mut record = BTreeMap::new();
        record.insert("serialized_metadata".to_string(), meta.to_record_yaml()?);
        record.insert("ros_distro".to_string(), self.distro.clone());
        let mut mcap = self.mcap.take().ok_or(BagError::Closed)?;
        mcap.write_metadata(&mcap::records::Metadata {
            name: "rosbag2".to_string(),
            metadata: record,
        })
        .map_err(mcap_err(&path))?;
        mcap.finish().map_err(mcap_err(&path))?;
        // Flush the BufWriter and surface its errors (dropping would swallow them).
        let buf = mcap.into_inner();
        buf.into_inner()
            .map_err(|e| BagError::Io {
                path: path.clone(),
                source: e.into_error(),
            })?
            .sync_all()
            .map_err(io_err(&path))?;
        Ok(meta)
    }

    fn stats(&self, dir: &Path) -> WriterStats {
        WriterStats {
            dir: dir.to_path_buf(),
            mcap_path: self.path.clone(),
            topics: self
                .channels
                .iter()
                .map(|c| TopicStats {
                    topic: c.topic.clone(),
                    type_name: c.type_name.clone(),
                    messages: c.messages,
                    service: c.service.clone(),
                })
                .collect(),
            messages: self.messages,
            payload_bytes: self.payload_bytes,
            start_ns: self.start_ns,
            end_ns: self.end_ns,
            flushes: self.flushes,
        }
    }
}

/// Writes `metadata.yaml` atomically (temporary file, fsync, rename).
pub(crate) fn write_metadata_file(dir: &Path, meta: &BagMetadata) -> Result<()> {
    let path = dir.join("metadata.yaml");
    let tmp = dir.join(".metadata.yaml.tmp");
    let text = meta.to_file_yaml()?;
    {
        use std::io::Write;
        let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
        f.write_all(text.as_bytes()).map_err(io_err(&tmp))?;
        f.sync_all().map_err(io_err(&tmp))?;
    }
    std::fs::rename(&tmp, &path).map_err(io_err(&path))
}

struct Shared {
    sink: Mutex<Sink>,
    background_error: Mutex<Option<String>>,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, Sink> {
        // A panic while holding the lock cannot leave the Sink half-updated in a way that
        // matters more than losing the bag, so keep going with the inner value.
        self.sink.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A rosbag2 bag being recorded. Cheap to share between threads (`&self` methods, internally
/// locked); see the module doc for the conventions and the crash-safety guarantee.
pub struct BagWriter {
    shared: Arc<Shared>,
    dir: PathBuf,
    flush_interval: Duration,
    stop: Option<mpsc::Sender<()>>,
    flusher: Option<JoinHandle<()>>,
}

impl BagWriter {
    /// Creates the bag directory `dir` (it must not exist, or be empty) with the storage file
    /// `<dir name>_0.mcap`, as `ros2 bag record -o dir -s mcap` does.
    pub fn create(dir: impl AsRef<Path>, opts: BagWriterOptions) -> Result<Self> {
        let dir = dir.as_ref().to_path_buf();
        if dir.exists() {
            let mut entries = std::fs::read_dir(&dir).map_err(io_err(&dir))?;
            if entries.next().is_some() {
                return Err(BagError::AlreadyExists(dir));
            }
        } else {
            std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        }
        let stem = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .filter(|n| !n.is_empty() && n != "." && n != "..")
            .unwrap_or_else(|| "bag".to_string());
        let mcap_path = dir.join(format!("{stem}_0.mcap"));
        let sink = Sink::create(
            &mcap_path,
            opts.metadata_version,
            opts.ros_distro.clone(),
            opts.compression,
            opts.chunk_size,
            opts.custom_data.clone(),
        )?;
        let shared = Arc::new(Shared {
            sink: Mutex::new(sink),
            background_error: Mutex::new(None),
        });
        let half = (opts.flush_interval / 2).max(Duration::from_millis(1));
        let (stop, flusher) = if opts.background_flush {
            let (tx, rx) = mpsc::channel::<()>();
            let weak = Arc::downgrade(&shared);
            let handle = std::thread::Builder::new()
                .name("vsr-bag-flush".to_string())
                .spawn(move || {
                    // Wake every half interval; flush a chunk whose oldest message is half an
                    // interval old, so nothing waits longer than one interval.
                    while let Err(mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(half / 2) {
                        let Some(shared) = weak.upgrade() else { break };
                        let r = shared.lock().flush_if_older(half);
                        if let Err(e) = r {
                            *shared
                                .background_error
                                .lock()
                                .unwrap_or_else(|p| p.into_inner()) = Some(e.to_string());
                            break;
                        }
                    }
                })
                .map_err(io_err(&dir))?;
            (Some(tx), Some(handle))
        } else {
            (None, None)
        };
        Ok(BagWriter {
            shared,
            dir,
            flush_interval: opts.flush_interval,
            stop,
            flusher,
        })
    }

    /// The bag directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn check_background(&self) -> Result<()> {
        let e = self
            .shared
            .background_error
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        match &*e {
            Some(msg) => Err(BagError::Background(msg.clone())),
            None => Ok(()),
        }
    }

    /// Adds a topic of any type: `type_name` = `pkg/msg/Type`, `definition` = its `ros2msg`
    /// schema text (with dependencies), `qos` = the publishers' offered profiles. Adding a topic
    /// again with the same type returns the same channel.
    pub fn add_topic(
        &self,
        topic: &str,
        type_name: &str,
        definition: &str,
        qos: &[QosProfile],
    ) -> Result<ChannelId> {
        self.shared
            .lock()
            .add_channel(topic, type_name, "ros2msg", definition, qos, None)
    }

    /// Adds a topic of a `vsr_msgs` (or standard) type.
    pub fn add_topic_for<T: RosInterface>(
        &self,
        topic: &str,
        qos: &[QosProfile],
    ) -> Result<ChannelId> {
        self.add_topic(topic, T::TYPE, &T::definition(), qos)
    }

    /// Adds the service-event channel `<service>/_service_event` of type `pkg/srv/Srv_Event`
    /// with the full `_Event` definition (ROS-NOTES §3), QoS = ROS default.
    pub fn add_service<S: RosService>(&self, service: &str) -> Result<ServiceChannel<S>> {
        let topic = format!("{}/_service_event", service.trim_end_matches('/'));
        let id = self.shared.lock().add_channel(
            &topic,
            &S::event_type(),
            "ros2msg",
            &S::event_definition(),
            &[QosProfile::default()],
            Some(service.to_string()),
        )?;
        Ok(ServiceChannel {
            id,
            _service: PhantomData,
        })
    }

    /// Writes a message (CDR-encoded here) with its receive (`log_time`) and send
    /// (`publish_time`) times, ns since the epoch.
    pub fn write<T: Serialize>(
        &self,
        ch: ChannelId,
        msg: &T,
        log_time: u64,
        publish_time: u64,
    ) -> Result<()> {
        self.check_background()?;
        let mut sink = self.shared.lock();
        sink.write_value(ch, msg, log_time, publish_time)?;
        sink.flush_if_older(self.flush_interval)
    }

    /// Writes an already serialized message: encapsulation header + CDR body (as received
    /// from DDS).
    pub fn write_cdr(
        &self,
        ch: ChannelId,
        data: &[u8],
        log_time: u64,
        publish_time: u64,
    ) -> Result<()> {
        self.check_background()?;
        let mut sink = self.shared.lock();
        let topic = || sink_topic(&sink, ch);
        if data.len() < 4 {
            return Err(BagError::BadPayload {
                topic: topic(),
                reason: format!("{} bytes", data.len()),
            });
        }
        if data[0] != 0 || data[1] > 1 {
            return Err(BagError::BadPayload {
                topic: topic(),
                reason: format!("representation id {:02x} {:02x}", data[0], data[1]),
            });
        }
        sink.write_raw(ch, data, log_time, publish_time, 0)?;
        sink.flush_if_older(self.flush_interval)
    }

    /// Writes one service event (`Srv_Event`) at `log_time`.
    pub fn write_service_event<S: RosService>(
        &self,
        ch: ServiceChannel<S>,
        event: &ServiceEvent<S::Request, S::Response>,
        log_time: u64,
    ) -> Result<()> {
        self.write(ch.id, event, log_time, log_time)
    }

    /// Records a call as the events rclcpp's introspection would publish for `call.side`:
    /// REQUEST_SENT / REQUEST_RECEIVED at `request_time_ns` carrying the request, and
    /// RESPONSE_SENT / RESPONSE_RECEIVED at `response_time_ns` carrying the response (if any).
    /// Returns the number of events written.
    pub fn write_service_call<S: RosService>(
        &self,
        ch: ServiceChannel<S>,
        call: &ServiceCall<'_, S>,
    ) -> Result<usize> {
        let (client, server) = match call.side {
            CallSide::Server => (false, true),
            CallSide::Client => (true, false),
            CallSide::Both => (true, true),
        };
        let mut kinds = Vec::with_capacity(4);
        if client {
            kinds.push(ServiceEventInfo::REQUEST_SENT);
        }
        if server {
            kinds.push(ServiceEventInfo::REQUEST_RECEIVED);
        }
        if call.response.is_some() {
            if server {
                kinds.push(ServiceEventInfo::RESPONSE_SENT);
            }
            if client {
                kinds.push(ServiceEventInfo::RESPONSE_RECEIVED);
            }
        }
        for &kind in &kinds {
            let is_request = kind <= ServiceEventInfo::REQUEST_RECEIVED;
            let t = if is_request {
                call.request_time_ns
            } else {
                call.response_time_ns
            };
            let event: ServiceEvent<S::Request, S::Response> = ServiceEvent {
                info: ServiceEventInfo {
                    event_type: kind,
                    stamp: vsr_msgs::builtin_interfaces::Time::from_nanos(
                        i64::try_from(t).unwrap_or(i64::MAX),
                    ),
                    client_gid: call.client_gid,
                    sequence_number: call.sequence_number,
                },
                request: if is_request {
                    vec![call.request.clone()]
                } else {
                    Vec::new()
                },
                response: match (is_request, call.response) {
                    (false, Some(r)) => vec![r.clone()],
                    _ => Vec::new(),
                },
            };
            self.write_service_event(ch, &event, t)?;
        }
        Ok(kinds.len())
    }

    /// Finishes the open chunk and writes it to the file now.
    pub fn flush(&self) -> Result<()> {
        self.check_background()?;
        self.shared.lock().flush()
    }

    /// What has been written so far.
    pub fn stats(&self) -> WriterStats {
        self.shared.lock().stats(&self.dir)
    }

    fn stop_flusher(&mut self) {
        self.stop.take();
        if let Some(h) = self.flusher.take() {
            let _ = h.join();
        }
    }

    /// Closes the bag cleanly: `rosbag2` metadata record, summary, footer, `metadata.yaml`.
    pub fn close(mut self) -> Result<WriterStats> {
        self.close_inner()
    }

    fn close_inner(&mut self) -> Result<WriterStats> {
        self.stop_flusher();
        let mut sink = self.shared.lock();
        let meta = sink.finish()?;
        let stats = sink.stats(&self.dir);
        drop(sink);
        write_metadata_file(&self.dir, &meta)?;
        Ok(stats)
    }
}

fn sink_topic(sink: &Sink, ch: ChannelId) -> String {
    sink.channels
        .get(ch.0)
        .map(|c| c.topic.clone())
        .unwrap_or_default()
}

impl Drop for BagWriter {
    /// Closes the bag if [`BagWriter::close`] was not called (errors are lost then).
    fn drop(&mut self) {
        let open = self.shared.lock().mcap.is_some();
        if open {
            let _ = self.close_inner();
        } else {
            self.stop_flusher();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writer_can_be_shared_between_threads() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<BagWriter>();
        send_sync::<ServiceChannel<vsr_msgs::GetGait>>();
    }

    #[test]
    fn background_flush_cuts_chunks_without_new_writes() {
        let tmp = std::env::temp_dir().join(format!("vsr-bag-flush-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        let opts = BagWriterOptions {
            flush_interval: Duration::from_millis(200),
            ..Default::default()
        };
        let w = BagWriter::create(&tmp, opts).expect("create");
        let ch = w.add_topic_for::<vsr_msgs::Gait>("/g", &[]).expect("topic");
        w.write(ch, &vsr_msgs::Gait::default(), 1, 1)
            .expect("write");
        std::thread::sleep(Duration::from_millis(400));
        assert_eq!(
            w.stats().flushes,
            1,
            "the flusher thread must write the chunk out"
        );
        let len = std::fs::metadata(w.stats().mcap_path)
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 100, "chunk not on disk ({len} bytes)");
        w.close().expect("close");
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
