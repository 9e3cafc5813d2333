//! [`recover`]: makes a bag whose writer was killed readable again (`vsr bag recover`).
//!
//! A killed [`crate::BagWriter`] leaves a valid MCAP prefix: header, finished chunks (each with
//! its schemas, channels and messages) and message indexes, then possibly a partial chunk,
//! and no summary, footer or `metadata.yaml`. Recovery walks the records, keeps every complete
//! chunk whose records all parse, stops at the first incomplete or corrupt record, and writes
//! a new file with the same profile, schemas, channels and messages plus the `rosbag2` record,
//! summary and indexes; the original is kept beside it as `<file>.truncated`. A bag whose files
//! are complete but whose `metadata.yaml` is missing or unreadable only gets a new one.

use crate::error::{io_err, mcap_err, BagError, Result};
use crate::metadata::{
    BagMetadata, FileInformation, MetadataVersion, Nanoseconds, NanosecondsSinceEpoch,
};
use crate::qos::parse_profiles_str;
use crate::reader::{load_file, read_header, MAGIC};
use crate::writer::{write_metadata_file, Compression, Sink};
use mcap::records::Record;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What [`recover`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RecoveryReport {
    /// The bag directory.
    pub dir: PathBuf,
    /// Per storage file: what was kept.
    pub files: Vec<FileRecovery>,
    /// Whether `metadata.yaml` was (re)written.
    pub metadata_written: bool,
}

/// Recovery of one storage file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileRecovery {
    /// The storage file (rewritten in place if it was truncated).
    pub path: PathBuf,
    /// The original, kept when the file was rewritten.
    pub backup: Option<PathBuf>,
    /// Whether the file was already complete (summary and footer present).
    pub was_complete: bool,
    /// Complete chunks kept.
    pub chunks_kept: u64,
    /// Messages kept.
    pub messages: u64,
    /// Bytes after the last good record that were dropped.
    pub bytes_dropped: u64,
}

impl RecoveryReport {
    /// Messages kept over all files.
    pub fn messages(&self) -> u64 {
        self.files.iter().map(|f| f.messages).sum()
    }
}

/// Recovers the bag directory `dir` (see the module doc). A path to an `.mcap` file inside a
/// bag directory recovers that directory.
pub fn recover(path: impl AsRef<Path>) -> Result<RecoveryReport> {
    let path = path.as_ref();
    if !path.exists() {
        return Err(BagError::NotFound(path.to_path_buf()));
    }
    let dir = if path.is_dir() {
        path.to_path_buf()
    } else {
        path.parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    };
    let mut mcaps: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(io_err(&dir))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "mcap") && p.is_file())
        .collect();
    mcaps.sort();
    if mcaps.is_empty() {
        return Err(BagError::NoStorageFile(dir));
    }
    let metadata_ok = crate::reader::read_metadata(&dir).is_ok();
    let mut files = Vec::new();
    let mut rewritten = false;
    for p in &mcaps {
        let r = recover_file(p)?;
        rewritten |= !r.was_complete;
        files.push(r);
    }
    let metadata_written = rewritten || !metadata_ok;
    if metadata_written {
        let meta = metadata_from_files(&mcaps)?;
        write_metadata_file(&dir, &meta)?;
    }
    Ok(RecoveryReport {
        dir,
        files,
        metadata_written,
    })
}

/// The version a recovered file's metadata had: from its old `rosbag2` record if it has one,
/// else from the QoS form of its channels (integer enums → v8).
fn detect_version(records: &[(String, String)], qos_texts: &[String]) -> MetadataVersion {
    for (k, v) in records {
        if k == "serialized_metadata" {
            if let Ok(m) = serde_yaml::from_str::<BagMetadata>(v) {
                return if m.version <= 8 {
                    MetadataVersion::V8
                } else {
                    MetadataVersion::V9
                };
            }
        }
    }
    if qos_texts
        .iter()
        .any(|t| t.contains("history: 1") || t.contains("history: 3"))
    {
        MetadataVersion::V8
    } else {
        MetadataVersion::V9
    }
}

struct Salvage {
    schemas: HashMap<u16, (String, String, Vec<u8>)>,
    channels: HashMap<
        u16,
        (
            u16,
            String,
            String,
            std::collections::BTreeMap<String, String>,
        ),
    >,
    channel_order: Vec<u16>,
    messages: Vec<(u16, u32, u64, u64, Vec<u8>)>,
    old_metadata: Vec<(String, String)>,
    chunks: u64,
    compression: Option<String>,
    good_end: usize,
}

fn salvage(bytes: &[u8]) -> Salvage {
    let mut s = Salvage {
        schemas: HashMap::new(),
        channels: HashMap::new(),
        channel_order: Vec::new(),
        messages: Vec::new(),
        old_metadata: Vec::new(),
        chunks: 0,
        compression: None,
        good_end: MAGIC.len(),
    };
    let mut pos = MAGIC.len();
    while let Some(frame) = bytes.get(pos..pos + 9) {
        let op = frame[0];
        let len = u64::from_le_bytes(frame[1..9].try_into().unwrap_or([0; 8]));
        let end = usize::try_from(len)
            .ok()
            .and_then(|l| l.checked_add(pos + 9));
        let Some(body) = end.and_then(|end| bytes.get(pos + 9..end)) else {
            break;
        };
        let Ok(record) = mcap::parse_record(op, body) else {
            break;
        };
        let mut staged = Vec::new();
        let mut ok = true;
        match record {
            Record::Chunk { header, data } => {
                if !header.compression.is_empty() {
                    s.compression = Some(header.compression.clone());
                }
                match mcap::read::ChunkReader::new(header, &data) {
                    Ok(reader) => {
                        for r in reader {
                            match r {
                                Ok(r) => staged.push(own(r)),
                                Err(_) => {
                                    ok = false;
                                    break;
                                }
                            }
                        }
                        if ok {
                            s.chunks += 1;
                        }
                    }
                    Err(_) => ok = false,
                }
            }
            Record::DataEnd(_) | Record::Footer(_) => {
                s.good_end = pos + 9 + body.len();
                break;
            }
            other => staged.push(own(other)),
        }
        if !ok {
            break;
        }
        for r in staged {
            match r {
                Record::Schema { header, data } => {
                    s.schemas
                        .insert(header.id, (header.name, header.encoding, data.into_owned()));
                }
                Record::Channel(c) => {
                    if !s.channels.contains_key(&c.id) {
                        s.channel_order.push(c.id);
                    }
                    s.channels
                        .insert(c.id, (c.schema_id, c.topic, c.message_encoding, c.metadata));
                }
                Record::Message { header, data } => s.messages.push((
                    header.channel_id,
                    header.sequence,
                    header.log_time,
                    header.publish_time,
                    data.into_owned(),
                )),
                Record::Metadata(m) if m.name == "rosbag2" => s.old_metadata.extend(m.metadata),
                _ => {}
            }
        }
        pos += 9 + body.len();
        s.good_end = pos;
    }
    s
}

fn own(r: Record<'_>) -> Record<'static> {
    match r {
        Record::Schema { header, data } => Record::Schema {
            header,
            data: data.into_owned().into(),
        },
        Record::Message { header, data } => Record::Message {
            header,
            data: data.into_owned().into(),
        },
        Record::Channel(c) => Record::Channel(c),
        Record::Metadata(m) => Record::Metadata(m),
        Record::Header(h) => Record::Header(h),
        _ => Record::DataEnd(mcap::records::DataEnd {
            data_section_crc: 0,
        }),
    }
}

fn recover_file(path: &Path) -> Result<FileRecovery> {
    // A complete file needs nothing.
    match load_file(path) {
        Ok(f) => {
            let messages = f.summary.stats.as_ref().map_or(0, |s| s.message_count);
            return Ok(FileRecovery {
                path: path.to_path_buf(),
                backup: None,
                was_complete: true,
                chunks_kept: f.summary.chunk_indexes.len() as u64,
                messages,
                bytes_dropped: 0,
            });
        }
        Err(BagError::Truncated { .. } | BagError::Mcap { .. }) => {}
        Err(e) => return Err(e),
    }
    let bytes = std::fs::read(path).map_err(io_err(path))?;
    let (profile, _library) = read_header(path, &bytes)?;
    if profile != "ros2" {
        return Err(BagError::NotRos2 {
            path: path.to_path_buf(),
            profile,
        });
    }
    let s = salvage(&bytes);
    let qos_texts: Vec<String> = s
        .channels
        .values()
        .filter_map(|c| c.3.get("offered_qos_profiles").cloned())
        .collect();
    let version = detect_version(&s.old_metadata, &qos_texts);
    let distro = s
        .old_metadata
        .iter()
        .find(|(k, _)| k == "ros_distro")
        .map(|(_, v)| v.clone());
    let tmp = path.with_extension("mcap.recovering");
    // Keep zstd if the original used it (and this build can write it).
    let compression = match s.compression.as_deref() {
        Some("zstd") if cfg!(feature = "zstd") => Compression::Zstd,
        _ => Compression::None,
    };
    let mut sink = Sink::create(
        &tmp,
        version,
        distro,
        compression,
        1024 * 1024,
        Default::default(),
    )?;
    let mut ids = HashMap::new();
    for old in &s.channel_order {
        let (schema_id, topic, _enc, meta) = &s.channels[old];
        let (name, enc, data) = s
            .schemas
            .get(schema_id)
            .cloned()
            .unwrap_or_else(|| (String::new(), String::new(), Vec::new()));
        let qos = meta
            .get("offered_qos_profiles")
            .and_then(|t| parse_profiles_str(t).ok())
            .unwrap_or_default();
        let service = topic
            .strip_suffix(crate::SERVICE_EVENT_SUFFIX)
            .map(str::to_string);
        let def = String::from_utf8_lossy(&data).into_owned();
        let id = sink.add_channel(topic, &name, &enc, &def, &qos, service)?;
        ids.insert(*old, id);
    }
    let mut kept = 0u64;
    for (ch, seq, log, publish, data) in &s.messages {
        if let Some(&id) = ids.get(ch) {
            sink.write_raw(id, data, *log, *publish, *seq)?;
            kept += 1;
        }
    }
    sink.finish()?;
    let backup = path.with_extension("mcap.truncated");
    std::fs::rename(path, &backup).map_err(io_err(path))?;
    std::fs::rename(&tmp, path).map_err(io_err(&tmp))?;
    Ok(FileRecovery {
        path: path.to_path_buf(),
        backup: Some(backup),
        was_complete: false,
        chunks_kept: s.chunks,
        messages: kept,
        bytes_dropped: (bytes.len() - s.good_end.min(bytes.len())) as u64,
    })
}

/// Builds `metadata.yaml` from complete storage files.
fn metadata_from_files(paths: &[PathBuf]) -> Result<BagMetadata> {
    let mut meta: Option<BagMetadata> = None;
    for p in paths {
        let f = load_file(p)?;
        // Our own writer (and rosbag2) leave the full metadata in the `rosbag2` record.
        let mut from_record = None;
        for idx in &f.summary.metadata_indexes {
            if idx.name == "rosbag2" {
                let m = mcap::read::metadata(&f.bytes, idx).map_err(mcap_err(p))?;
                if let Some(text) = m.metadata.get("serialized_metadata") {
                    from_record = serde_yaml::from_str::<BagMetadata>(text).ok();
                }
            }
        }
        let (start, end, count) = f.summary.stats.as_ref().map_or((0, 0, 0), |s| {
            (s.message_start_time, s.message_end_time, s.message_count)
        });
        let file_name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let file_info = FileInformation {
            path: file_name.clone(),
            starting_time: NanosecondsSinceEpoch {
                nanoseconds_since_epoch: start,
            },
            duration: Nanoseconds {
                nanoseconds: end.saturating_sub(start),
            },
            message_count: count,
        };
        let m = match from_record {
            Some(m) => m,
            None => metadata_from_summary(&f.summary, file_info.clone()),
        };
        meta = Some(match meta {
            None => BagMetadata {
                relative_file_paths: vec![file_name],
                files: vec![file_info],
                ..m
            },
            Some(mut acc) => {
                acc.relative_file_paths.push(file_name);
                acc.files.push(file_info);
                acc.message_count += m.message_count;
                let start = acc
                    .starting_time
                    .nanoseconds_since_epoch
                    .min(m.starting_time.nanoseconds_since_epoch);
                let end = (acc.starting_time.nanoseconds_since_epoch + acc.duration.nanoseconds)
                    .max(m.starting_time.nanoseconds_since_epoch + m.duration.nanoseconds);
                acc.starting_time.nanoseconds_since_epoch = start;
                acc.duration.nanoseconds = end - start;
                for t in m.topics_with_message_count {
                    match acc
                        .topics_with_message_count
                        .iter_mut()
                        .find(|a| a.topic_metadata.name == t.topic_metadata.name)
                    {
                        Some(a) => a.message_count += t.message_count,
                        None => acc.topics_with_message_count.push(t),
                    }
                }
                acc
            }
        });
    }
    meta.ok_or_else(|| BagError::NoStorageFile(PathBuf::new()))
}

/// metadata.yaml content from an MCAP summary alone (files from other writers).
fn metadata_from_summary(summary: &mcap::Summary, file: FileInformation) -> BagMetadata {
    let counts = summary
        .stats
        .as_ref()
        .map(|s| s.channel_message_counts.clone())
        .unwrap_or_default();
    let mut ids: Vec<u16> = summary.channels.keys().copied().collect();
    ids.sort_unstable();
    let version = MetadataVersion::V9;
    let topics = ids
        .iter()
        .map(|id| {
            let c = &summary.channels[id];
            let qos = c
                .metadata
                .get("offered_qos_profiles")
                .and_then(|t| parse_profiles_str(t).ok())
                .unwrap_or_default();
            crate::metadata::TopicWithMessageCount {
                topic_metadata: crate::metadata::TopicMetadata {
                    name: c.topic.clone(),
                    type_name: c
                        .schema
                        .as_ref()
                        .map(|s| s.name.clone())
                        .unwrap_or_default(),
                    serialization_format: c.message_encoding.clone(),
                    offered_qos_profiles: version.qos_value(&qos),
                    type_description_hash: c
                        .metadata
                        .get("topic_type_hash")
                        .cloned()
                        .unwrap_or_default(),
                },
                message_count: counts.get(id).copied().unwrap_or(0),
            }
        })
        .collect();
    BagMetadata {
        version: version.number(),
        storage_identifier: "mcap".to_string(),
        duration: file.duration,
        starting_time: file.starting_time,
        message_count: file.message_count,
        topics_with_message_count: topics,
        compression_format: String::new(),
        compression_mode: String::new(),
        relative_file_paths: vec![file.path.clone()],
        files: vec![file],
        custom_data: Some(Default::default()),
        ros_distro: version.default_distro().to_string(),
    }
}
