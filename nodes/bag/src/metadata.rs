//! `metadata.yaml` of a rosbag2 bag directory and the MCAP `rosbag2` metadata record.
//!
//! Layout (rosbag2 `rosbag2_storage/yaml.hpp`, ROS-NOTES §3): the file has one top-level key
//! `rosbag2_bagfile_information`; the MCAP metadata record named `rosbag2` holds the same map
//! without that key under `serialized_metadata`. Version 9 (Jazzy) writes `offered_qos_profiles`
//! as a YAML list with string enums; version 8 (readable by Humble) as a YAML string with
//! integer enums. `compression_format`/`compression_mode` stay empty: they describe rosbag2's own
//! file/message compression, whereas MCAP chunk compression is internal to the storage file.

use crate::qos::{profiles_to_string, profiles_to_value, QosFormat, QosProfile};
use serde::{Deserialize, Serialize};
use serde_yaml::Value;
use std::collections::BTreeMap;

/// The metadata version to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MetadataVersion {
    /// Version 9 (Jazzy and later; QoS as a list with string enums).
    #[default]
    V9,
    /// Version 8 (QoS as a string with integer enums, which Humble can parse).
    V8,
}

impl MetadataVersion {
    /// The number written as `version`.
    pub fn number(self) -> u32 {
        match self {
            MetadataVersion::V9 => 9,
            MetadataVersion::V8 => 8,
        }
    }
    /// The QoS form this version uses.
    pub fn qos_format(self) -> QosFormat {
        match self {
            MetadataVersion::V9 => QosFormat::Strings,
            MetadataVersion::V8 => QosFormat::Integers,
        }
    }
    /// The `ros_distro` written by default.
    pub fn default_distro(self) -> &'static str {
        match self {
            MetadataVersion::V9 => "jazzy",
            MetadataVersion::V8 => "humble",
        }
    }
    /// The `offered_qos_profiles` value for metadata.yaml in this version.
    pub fn qos_value(self, profiles: &[QosProfile]) -> Value {
        match self {
            MetadataVersion::V9 => profiles_to_value(profiles, QosFormat::Strings),
            MetadataVersion::V8 => Value::String(profiles_to_string(profiles, QosFormat::Integers)),
        }
    }
}

/// `{nanoseconds: N}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Nanoseconds {
    /// Nanoseconds.
    pub nanoseconds: u64,
}

/// `{nanoseconds_since_epoch: N}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct NanosecondsSinceEpoch {
    /// Nanoseconds since the Unix epoch.
    pub nanoseconds_since_epoch: u64,
}

/// `topic_metadata` of one topic.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TopicMetadata {
    /// Topic name.
    pub name: String,
    /// Type, `pkg/msg/Type` (or `pkg/srv/Srv_Event` for service events).
    #[serde(rename = "type")]
    pub type_name: String,
    /// Always `cdr` for our bags.
    pub serialization_format: String,
    /// The offered QoS profiles (list in v9, string in v≤8).
    #[serde(default)]
    pub offered_qos_profiles: Value,
    /// `RIHS01_…` or empty (we leave it empty; rosbags rejects a wrong hash, ROS-NOTES §3).
    #[serde(default)]
    pub type_description_hash: String,
}

/// One entry of `topics_with_message_count`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TopicWithMessageCount {
    /// The topic.
    pub topic_metadata: TopicMetadata,
    /// Messages recorded on it.
    pub message_count: u64,
}

/// One entry of `files`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FileInformation {
    /// Path relative to the bag directory.
    pub path: String,
    /// First message's log time.
    pub starting_time: NanosecondsSinceEpoch,
    /// Last minus first log time.
    pub duration: Nanoseconds,
    /// Messages in the file.
    pub message_count: u64,
}

/// The content of `rosbag2_bagfile_information`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BagMetadata {
    /// Metadata version (9 Jazzy, 8 for Humble readers).
    pub version: u32,
    /// Storage plugin, `mcap`.
    pub storage_identifier: String,
    /// Last minus first log time.
    pub duration: Nanoseconds,
    /// First log time.
    pub starting_time: NanosecondsSinceEpoch,
    /// Total messages.
    pub message_count: u64,
    /// Per-topic metadata and counts.
    pub topics_with_message_count: Vec<TopicWithMessageCount>,
    /// rosbag2 file/message compression (always empty here).
    #[serde(default)]
    pub compression_format: String,
    /// rosbag2 compression mode (always empty here).
    #[serde(default)]
    pub compression_mode: String,
    /// Storage files, relative to the bag directory.
    #[serde(default)]
    pub relative_file_paths: Vec<String>,
    /// Per-file statistics.
    #[serde(default)]
    pub files: Vec<FileInformation>,
    /// User key/values.
    #[serde(default)]
    pub custom_data: Option<BTreeMap<String, String>>,
    /// ROS distribution the bag was written for.
    #[serde(default)]
    pub ros_distro: String,
}

/// The whole `metadata.yaml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetadataFile {
    /// The single top-level key.
    pub rosbag2_bagfile_information: BagMetadata,
}

impl BagMetadata {
    /// The text of `metadata.yaml`.
    pub fn to_file_yaml(&self) -> Result<String, serde_yaml::Error> {
        serde_yaml::to_string(&MetadataFile {
            rosbag2_bagfile_information: self.clone(),
        })
    }
    /// The `serialized_metadata` value of the MCAP `rosbag2` record.
    pub fn to_record_yaml(&self) -> Result<String, serde_yaml::Error> {
        serde_yaml::to_string(self)
    }
    /// Parses `metadata.yaml` text.
    pub fn from_file_yaml(text: &str) -> Result<Self, serde_yaml::Error> {
        serde_yaml::from_str::<MetadataFile>(text).map(|f| f.rosbag2_bagfile_information)
    }
}
