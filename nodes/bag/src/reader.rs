//! [`BagReader`]: opens a rosbag2 bag directory (or one `.mcap` file) and yields its messages
//! in log-time order with their channel, QoS and timing — what `vsr bag play` republishes.
//!
//! Files are read into memory whole (our bags are recorder-sized); a directory must have
//! `metadata.yaml` (as `ros2 bag play` requires), whose `relative_file_paths` name the files.

use crate::error::{io_err, mcap_err, BagError, Result};
use crate::metadata::BagMetadata;
use crate::qos::{parse_profiles_str, QosProfile};
use serde::de::DeserializeOwned;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The MCAP magic, at both ends of a finished file.
pub(crate) const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Suffix of service-event topics (`<service>/_service_event`, ROS-NOTES §3).
pub const SERVICE_EVENT_SUFFIX: &str = "/_service_event";

/// A channel (topic) of a bag.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelInfo {
    /// Topic name.
    pub topic: String,
    /// ROS type (`pkg/msg/Type`, or `pkg/srv/Srv_Event`); empty if the channel has no schema.
    pub type_name: String,
    /// Schema encoding (`ros2msg`, `ros2idl`).
    pub schema_encoding: String,
    /// Schema text (the message definition with dependencies).
    pub definition: String,
    /// Message encoding (`cdr`).
    pub message_encoding: String,
    /// The publishers' offered QoS (from the channel's `offered_qos_profiles`; empty if absent
    /// or unparsable).
    pub qos: Vec<QosProfile>,
    /// `topic_type_hash` metadata (`RIHS01_…` or empty).
    pub type_hash: String,
    /// For a service-event channel, the service name.
    pub service: Option<String>,
}

impl ChannelInfo {
    /// Whether this channel carries service events.
    pub fn is_service_event(&self) -> bool {
        self.service.is_some()
    }

    fn from_mcap(c: &mcap::Channel<'_>) -> Self {
        let (type_name, schema_encoding, definition) = match &c.schema {
            Some(s) => (
                s.name.clone(),
                s.encoding.clone(),
                String::from_utf8_lossy(&s.data).into_owned(),
            ),
            None => (String::new(), String::new(), String::new()),
        };
        let qos = c
            .metadata
            .get("offered_qos_profiles")
            .and_then(|s| parse_profiles_str(s).ok())
            .unwrap_or_default();
        let service = c
            .topic
            .strip_suffix(SERVICE_EVENT_SUFFIX)
            .filter(|_| type_name.ends_with("_Event") || type_name.is_empty())
            .map(str::to_string);
        ChannelInfo {
            topic: c.topic.clone(),
            type_name,
            schema_encoding,
            definition,
            message_encoding: c.message_encoding.clone(),
            qos,
            type_hash: c
                .metadata
                .get("topic_type_hash")
                .cloned()
                .unwrap_or_default(),
            service,
        }
    }
}

/// One recorded message.
#[derive(Clone, Debug, PartialEq)]
pub struct BagMessage {
    /// Its channel.
    pub channel: Arc<ChannelInfo>,
    /// Receive time, ns since the epoch.
    pub log_time: u64,
    /// Send time, ns since the epoch.
    pub publish_time: u64,
    /// MCAP sequence (rosbag2 writes 0).
    pub sequence: u32,
    /// Encapsulation header + CDR body.
    pub data: Vec<u8>,
}

impl BagMessage {
    /// Decodes the payload as `T` (which must match the channel's type).
    pub fn decode<T: DeserializeOwned>(&self) -> Result<T> {
        Ok(vsr_msgs::cdr::decode(&self.data)?)
    }

    /// For a service-event message, its `ServiceEventInfo` (event kind, stamp, client, sequence
    /// number), decoded from the start of the payload; `None` on other channels. Use it to
    /// pick the requests (`REQUEST_SENT`/`REQUEST_RECEIVED`) to replay, then
    /// `decode::<vsr_msgs::ServiceEvent<Req, Resp>>()` for the request itself.
    pub fn service_event_info(&self) -> Option<vsr_msgs::service_msgs::ServiceEventInfo> {
        if !self.channel.is_service_event() {
            return None;
        }
        vsr_msgs::cdr::decode(&self.data).ok()
    }
}

/// One storage file, loaded.
pub(crate) struct LoadedFile {
    pub(crate) path: PathBuf,
    pub(crate) bytes: Vec<u8>,
    pub(crate) summary: mcap::Summary,
    pub(crate) profile: String,
    pub(crate) library: String,
}

/// An opened bag.
pub struct BagReader {
    path: PathBuf,
    metadata: Option<BagMetadata>,
    files: Vec<LoadedFile>,
    channels: Vec<Arc<ChannelInfo>>,
    /// (file index, mcap channel id) → index in `channels`.
    channel_index: HashMap<(usize, u16), usize>,
}

/// Finds and parses `metadata.yaml` of a bag directory.
pub(crate) fn read_metadata(dir: &Path) -> Result<BagMetadata> {
    let path = dir.join("metadata.yaml");
    if !path.exists() {
        return Err(BagError::MissingMetadata(dir.to_path_buf()));
    }
    let text = std::fs::read_to_string(&path).map_err(io_err(&path))?;
    let meta = BagMetadata::from_file_yaml(&text).map_err(|e| BagError::BadMetadata {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    if meta.storage_identifier != "mcap" {
        return Err(BagError::BadMetadata {
            path,
            reason: format!(
                "storage_identifier is {:?}; only mcap bags are supported",
                meta.storage_identifier
            ),
        });
    }
    Ok(meta)
}

/// Checks the magic and reads the header record (profile, library) of MCAP bytes.
pub(crate) fn read_header(path: &Path, bytes: &[u8]) -> Result<(String, String)> {
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        let reason = if bytes.is_empty() {
            "empty file".to_string()
        } else {
            let n = bytes.len().min(8);
            format!("starts with {:02x?}, not the MCAP magic", &bytes[..n])
        };
        return Err(BagError::NotMcap {
            path: path.to_path_buf(),
            reason,
        });
    }
    let rest = &bytes[MAGIC.len()..];
    if rest.len() < 9 || rest[0] != 0x01 {
        return Err(BagError::Truncated {
            path: path.to_path_buf(),
            reason: "no header record".into(),
        });
    }
    let len = u64::from_le_bytes(rest[1..9].try_into().unwrap_or([0; 8]));
    let body = usize::try_from(len)
        .ok()
        .and_then(|l| l.checked_add(9))
        .and_then(|end| rest.get(9..end))
        .ok_or_else(|| BagError::Truncated {
            path: path.to_path_buf(),
            reason: "header record cut off".into(),
        })?;
    match mcap::parse_record(0x01, body).map_err(mcap_err(path))? {
        mcap::records::Record::Header(h) => Ok((h.profile, h.library)),
        _ => Err(BagError::NotMcap {
            path: path.to_path_buf(),
            reason: "first record is not a header".into(),
        }),
    }
}

/// Loads one finished MCAP file (magic at both ends, summary present).
pub(crate) fn load_file(path: &Path) -> Result<LoadedFile> {
    if !path.exists() {
        return Err(BagError::NotFound(path.to_path_buf()));
    }
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    let (profile, library) = read_header(path, &bytes)?;
    if bytes.len() < 2 * MAGIC.len() || &bytes[bytes.len() - MAGIC.len()..] != MAGIC {
        return Err(BagError::Truncated {
            path: path.to_path_buf(),
            reason: "no end magic (the writer did not close it)".into(),
        });
    }
    let summary = match mcap::Summary::read(&bytes).map_err(mcap_err(path))? {
        Some(s) => s,
        None => {
            return Err(BagError::Truncated {
                path: path.to_path_buf(),
                reason: "no summary section".into(),
            })
        }
    };
    Ok(LoadedFile {
        path: path.to_path_buf(),
        bytes,
        summary,
        profile,
        library,
    })
}

impl std::fmt::Debug for BagReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("BagReader")
            .field("path", &self.path)
            .field(
                "files",
                &self.files.iter().map(|f| &f.path).collect::<Vec<_>>(),
            )
            .field("channels", &self.channels.len())
            .finish()
    }
}

impl BagReader {
    /// Opens a bag directory (with `metadata.yaml`) or a single `.mcap` file. Errors: missing
    /// path, missing/bad metadata, non-MCAP or truncated files, a profile other than `ros2`.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref().to_path_buf();
        if !path.exists() {
            return Err(BagError::NotFound(path));
        }
        let (metadata, file_paths) = if path.is_dir() {
            let meta = read_metadata(&path)?;
            let mut files = Vec::new();
            let names: Vec<String> = if meta.relative_file_paths.is_empty() {
                meta.files.iter().map(|f| f.path.clone()).collect()
            } else {
                meta.relative_file_paths.clone()
            };
            if names.is_empty() {
                return Err(BagError::BadMetadata {
                    path: path.join("metadata.yaml"),
                    reason: "lists no files".into(),
                });
            }
            for n in names {
                let f = path.join(&n);
                if !f.exists() {
                    return Err(BagError::BadMetadata {
                        path: path.join("metadata.yaml"),
                        reason: format!("lists {n}, which is not in the bag directory"),
                    });
                }
                files.push(f);
            }
            (Some(meta), files)
        } else {
            (None, vec![path.clone()])
        };
        let mut files = Vec::new();
        let mut channels = Vec::new();
        let mut channel_index = HashMap::new();
        let mut by_topic: BTreeMap<String, usize> = BTreeMap::new();
        for (i, p) in file_paths.iter().enumerate() {
            let f = load_file(p)?;
            if f.profile != "ros2" {
                return Err(BagError::NotRos2 {
                    path: p.clone(),
                    profile: f.profile,
                });
            }
            let mut ids: Vec<_> = f.summary.channels.keys().copied().collect();
            ids.sort_unstable();
            for id in ids {
                let info = ChannelInfo::from_mcap(&f.summary.channels[&id]);
                let idx = *by_topic.entry(info.topic.clone()).or_insert_with(|| {
                    channels.push(Arc::new(info));
                    channels.len() - 1
                });
                channel_index.insert((i, id), idx);
            }
            files.push(f);
        }
        Ok(BagReader {
            path,
            metadata,
            files,
            channels,
            channel_index,
        })
    }

    /// The path given to [`BagReader::open`].
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `metadata.yaml`, when a directory was opened.
    pub fn metadata(&self) -> Option<&BagMetadata> {
        self.metadata.as_ref()
    }

    /// First and last log time (ns since the epoch) over all files, if there are messages.
    pub fn time_range(&self) -> Option<(u64, u64)> {
        let stats = self
            .files
            .iter()
            .filter_map(|f| f.summary.stats.as_ref())
            .filter(|s| s.message_count > 0);
        stats.fold(None, |acc, s| {
            let (a, b) = (s.message_start_time, s.message_end_time);
            Some(acc.map_or((a, b), |(x, y): (u64, u64)| (x.min(a), y.max(b))))
        })
    }

    /// Every channel, one per topic, in order of first appearance.
    pub fn channels(&self) -> &[Arc<ChannelInfo>] {
        &self.channels
    }

    pub(crate) fn files(&self) -> &[LoadedFile] {
        &self.files
    }

    /// All messages in log-time order (ties in file order).
    pub fn messages(&self) -> Result<Vec<BagMessage>> {
        self.messages_where(|_| true)
    }

    /// The messages of the channels `keep` accepts, in log-time order (e.g. `vsr bag play
    /// --topics`, or everything but service events).
    pub fn messages_where(&self, keep: impl Fn(&ChannelInfo) -> bool) -> Result<Vec<BagMessage>> {
        let mut out = Vec::new();
        for (i, f) in self.files.iter().enumerate() {
            let stream = mcap::MessageStream::new(&f.bytes).map_err(mcap_err(&f.path))?;
            for m in stream {
                let m = m.map_err(mcap_err(&f.path))?;
                let Some(&idx) = self.channel_index.get(&(i, m.channel.id)) else {
                    continue;
                };
                let channel = &self.channels[idx];
                if !keep(channel) {
                    continue;
                }
                out.push(BagMessage {
                    channel: Arc::clone(channel),
                    log_time: m.log_time,
                    publish_time: m.publish_time,
                    sequence: m.sequence,
                    data: m.data.into_owned(),
                });
            }
        }
        out.sort_by_key(|m| m.log_time);
        Ok(out)
    }
}
