//! [`info`]: what `vsr bag info` prints — like `ros2 bag info` (files, size, storage, distro,
//! duration, start/end, message count, per-topic type/count/format, and service-event
//! channels listed as services with their events and calls).

use crate::error::Result;
use crate::reader::{BagReader, ChannelInfo};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};
use vsr_msgs::service_msgs::ServiceEventInfo;

/// One topic of a bag.
#[derive(Clone, Debug, PartialEq)]
pub struct TopicInfo {
    /// Topic name.
    pub name: String,
    /// ROS type.
    pub type_name: String,
    /// Messages.
    pub count: u64,
    /// Serialization format (`cdr`).
    pub serialization_format: String,
    /// Offered QoS profiles recorded for it.
    pub qos: Vec<crate::QosProfile>,
}

/// One service recorded as service events.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ServiceInfo {
    /// Service name (the topic without `/_service_event`).
    pub name: String,
    /// Service type (`pkg/srv/Srv`).
    pub type_name: String,
    /// Events recorded.
    pub events: u64,
    /// Events per kind: REQUEST_SENT, REQUEST_RECEIVED, RESPONSE_SENT, RESPONSE_RECEIVED.
    pub events_by_kind: [u64; 4],
    /// Distinct calls (client gid, sequence number).
    pub calls: u64,
}

/// A summary of a bag.
#[derive(Clone, Debug, PartialEq)]
pub struct BagInfo {
    /// The path given.
    pub path: PathBuf,
    /// Storage files and their sizes in bytes.
    pub files: Vec<(PathBuf, u64)>,
    /// Storage plugin (`mcap`).
    pub storage_identifier: String,
    /// `ros_distro` from the metadata (empty if unknown).
    pub ros_distro: String,
    /// metadata.yaml version, when there is one.
    pub metadata_version: Option<u32>,
    /// MCAP library string of the writer.
    pub library: String,
    /// Chunk compression(s) used (empty = none).
    pub compression: Vec<String>,
    /// Chunks.
    pub chunks: u64,
    /// First log time, ns since the epoch.
    pub start_ns: u64,
    /// Last log time.
    pub end_ns: u64,
    /// All messages, service events included.
    pub message_count: u64,
    /// Ordinary topics (service-event channels are in `services`).
    pub topics: Vec<TopicInfo>,
    /// Services recorded as events.
    pub services: Vec<ServiceInfo>,
}

impl BagInfo {
    /// `end - start` in ns.
    pub fn duration_ns(&self) -> u64 {
        self.end_ns.saturating_sub(self.start_ns)
    }
    /// Total size of the storage files.
    pub fn size_bytes(&self) -> u64 {
        self.files.iter().map(|f| f.1).sum()
    }
    /// The count of a topic or service-event channel, by topic name.
    pub fn count(&self, topic: &str) -> Option<u64> {
        self.topics
            .iter()
            .find(|t| t.name == topic)
            .map(|t| t.count)
            .or_else(|| {
                self.services
                    .iter()
                    .find(|s| format!("{}{}", s.name, crate::SERVICE_EVENT_SUFFIX) == topic)
                    .map(|s| s.events)
            })
    }
}

/// Summarises a bag directory or `.mcap` file (decoding only service-event headers).
pub fn info(path: impl AsRef<Path>) -> Result<BagInfo> {
    let reader = BagReader::open(path.as_ref())?;
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut compression = BTreeSet::new();
    let mut chunks = 0u64;
    let (mut start, mut end) = (u64::MAX, 0u64);
    let mut files = Vec::new();
    let mut library = String::new();
    for f in reader.files() {
        files.push((f.path.clone(), f.bytes.len() as u64));
        library = f.library.clone();
        if let Some(stats) = &f.summary.stats {
            for (id, n) in &stats.channel_message_counts {
                if let Some(c) = f.summary.channels.get(id) {
                    *counts.entry(c.topic.clone()).or_default() += n;
                }
            }
            if stats.message_count > 0 {
                start = start.min(stats.message_start_time);
                end = end.max(stats.message_end_time);
            }
        }
        for ci in &f.summary.chunk_indexes {
            chunks += 1;
            if !ci.compression.is_empty() {
                compression.insert(ci.compression.clone());
            }
        }
    }
    let mut services = Vec::new();
    let service_channels: Vec<&ChannelInfo> = reader
        .channels()
        .iter()
        .map(|c| c.as_ref())
        .filter(|c| c.is_service_event())
        .collect();
    if !service_channels.is_empty() {
        let events = reader.messages_where(ChannelInfo::is_service_event)?;
        for ch in service_channels {
            let mut by_kind = [0u64; 4];
            let mut calls = BTreeSet::new();
            let mut n = 0;
            for m in events.iter().filter(|m| m.channel.topic == ch.topic) {
                n += 1;
                // The event starts with service_msgs/ServiceEventInfo; decode just that prefix.
                if let Ok(info) = m.decode::<ServiceEventInfo>() {
                    if let Some(k) = by_kind.get_mut(usize::from(info.event_type)) {
                        *k += 1;
                    }
                    calls.insert((info.client_gid, info.sequence_number));
                }
            }
            services.push(ServiceInfo {
                name: ch.service.clone().unwrap_or_default(),
                type_name: ch
                    .type_name
                    .strip_suffix("_Event")
                    .unwrap_or(&ch.type_name)
                    .to_string(),
                events: n,
                events_by_kind: by_kind,
                calls: calls.len() as u64,
            });
        }
    }
    let topics = reader
        .channels()
        .iter()
        .filter(|c| !c.is_service_event())
        .map(|c| TopicInfo {
            name: c.topic.clone(),
            type_name: c.type_name.clone(),
            count: counts.get(&c.topic).copied().unwrap_or(0),
            serialization_format: c.message_encoding.clone(),
            qos: c.qos.clone(),
        })
        .collect();
    let message_count = counts.values().sum();
    if start == u64::MAX {
        start = 0;
    }
    let meta = reader.metadata();
    Ok(BagInfo {
        path: reader.path().to_path_buf(),
        files,
        storage_identifier: meta
            .map(|m| m.storage_identifier.clone())
            .unwrap_or_else(|| "mcap".into()),
        ros_distro: meta.map(|m| m.ros_distro.clone()).unwrap_or_default(),
        metadata_version: meta.map(|m| m.version),
        library,
        compression: compression.into_iter().collect(),
        chunks,
        start_ns: start,
        end_ns: end,
        message_count,
        topics,
        services,
    })
}

/// `YYYY-MM-DD HH:MM:SS.nnnnnnnnn` (UTC) of ns since the epoch.
fn utc(ns: u64) -> String {
    let secs = ns / 1_000_000_000;
    let nanos = ns % 1_000_000_000;
    let days = i64::try_from(secs / 86_400).unwrap_or(0);
    let rem = secs % 86_400;
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}.{nanos:09} UTC",
        rem / 3600,
        (rem / 60) % 60,
        rem % 60
    )
}

fn human_size(b: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = b as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{b} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

impl fmt::Display for BagInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<String> = self
            .files
            .iter()
            .map(|(p, _)| {
                p.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            })
            .collect();
        writeln!(f, "Files:             {}", names.join(", "))?;
        writeln!(f, "Bag size:          {}", human_size(self.size_bytes()))?;
        writeln!(f, "Storage id:        {}", self.storage_identifier)?;
        if !self.ros_distro.is_empty() {
            writeln!(f, "ROS Distro:        {}", self.ros_distro)?;
        }
        if let Some(v) = self.metadata_version {
            writeln!(f, "Metadata version:  {v}")?;
        }
        let comp = if self.compression.is_empty() {
            "none".to_string()
        } else {
            self.compression.join(", ")
        };
        writeln!(
            f,
            "Chunks:            {} (compression: {comp})",
            self.chunks
        )?;
        let d = self.duration_ns();
        writeln!(
            f,
            "Duration:          {}.{:09}s",
            d / 1_000_000_000,
            d % 1_000_000_000
        )?;
        writeln!(
            f,
            "Start:             {} ({}.{:09})",
            utc(self.start_ns),
            self.start_ns / 1_000_000_000,
            self.start_ns % 1_000_000_000
        )?;
        writeln!(
            f,
            "End:               {} ({}.{:09})",
            utc(self.end_ns),
            self.end_ns / 1_000_000_000,
            self.end_ns % 1_000_000_000
        )?;
        writeln!(f, "Messages:          {}", self.message_count)?;
        write!(f, "Topic information: ")?;
        if self.topics.is_empty() {
            writeln!(f)?;
        }
        let width = self.topics.iter().map(|t| t.name.len()).max().unwrap_or(0);
        for (i, t) in self.topics.iter().enumerate() {
            let pad = if i == 0 { "" } else { "                   " };
            writeln!(
                f,
                "{pad}Topic: {:width$} | Type: {} | Count: {} | Serialization Format: {}",
                t.name, t.type_name, t.count, t.serialization_format
            )?;
        }
        writeln!(f, "Services:          {}", self.services.len())?;
        if !self.services.is_empty() {
            write!(f, "Service information: ")?;
            for (i, s) in self.services.iter().enumerate() {
                let pad = if i == 0 { "" } else { "                     " };
                let [rs, rr, ps, pr] = s.events_by_kind;
                writeln!(
                    f,
                    "{pad}Service: {} | Type: {} | Event Count: {} | Calls: {} | \
                     Requests sent/received: {rs}/{rr} | Responses sent/received: {ps}/{pr}",
                    s.name, s.type_name, s.events, s.calls
                )?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_dates() {
        assert_eq!(super::utc(0), "1970-01-01 00:00:00.000000000 UTC");
        assert_eq!(
            super::utc(1_765_680_598_123_456_789),
            "2025-12-14 02:49:58.123456789 UTC"
        );
        assert_eq!(
            super::utc(951_782_400_000_000_000),
            "2000-02-29 00:00:00.000000000 UTC"
        );
    }
}
