//! The error type of every fallible operation of this crate.

use std::path::PathBuf;

/// What went wrong with a bag. Messages name the path and the problem, and say what to do
/// where there is something to do (e.g. `vsr bag recover`).
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// The path does not exist.
    #[error("{0}: no such file or directory")]
    NotFound(PathBuf),
    /// An I/O operation on a path failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A new bag must go into a new (or empty) directory, as with `ros2 bag record -o`.
    #[error("{0}: already exists and is not empty (a bag directory must be new)")]
    AlreadyExists(PathBuf),
    /// The file does not start with the MCAP magic.
    #[error("{path}: not an MCAP file ({reason})")]
    NotMcap {
        /// The file.
        path: PathBuf,
        /// What was found.
        reason: String,
    },
    /// The file has no footer/summary: its writer was killed or is still writing.
    #[error("{path}: truncated or unfinished MCAP file ({reason}); `vsr bag recover` rebuilds it")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// The MCAP profile is not `ros2` (rosbags refuses such files, ROS-NOTES §3).
    #[error("{path}: MCAP profile is {profile:?}, not \"ros2\": not a rosbag2 bag")]
    NotRos2 {
        /// The file.
        path: PathBuf,
        /// The profile found.
        profile: String,
    },
    /// A bag directory without `metadata.yaml`.
    #[error("{0}: no metadata.yaml, so not a finished rosbag2 bag; `vsr bag recover` rebuilds it")]
    MissingMetadata(PathBuf),
    /// `metadata.yaml` could not be parsed or names files that are not there.
    #[error("{path}: bad metadata.yaml: {reason}")]
    BadMetadata {
        /// The metadata file.
        path: PathBuf,
        /// The problem.
        reason: String,
    },
    /// A bag directory with no `.mcap` file.
    #[error("{0}: no .mcap file in the bag directory")]
    NoStorageFile(PathBuf),
    /// The MCAP reader or writer failed.
    #[error("{path}: MCAP: {source}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// The mcap crate's error.
        #[source]
        source: mcap::McapError,
    },
    /// A message could not be CDR-encoded or decoded.
    #[error("CDR: {0}")]
    Cdr(#[from] vsr_msgs::cdr::CdrError),
    /// rosbag2 records one type per topic.
    #[error("topic {topic} is already recorded with type {existing}, not {requested}")]
    TypeConflict {
        /// The topic.
        topic: String,
        /// Its recorded type.
        existing: String,
        /// The type asked for.
        requested: String,
    },
    /// A channel handle from another writer.
    #[error("unknown channel handle {0}")]
    UnknownChannel(usize),
    /// A write after `close`, or after a failed flush closed the file.
    #[error("the bag writer is closed")]
    Closed,
    /// Raw message bytes without a plain-CDR encapsulation header.
    #[error("message for {topic} is not CDR with a 4-byte encapsulation header: {reason}")]
    BadPayload {
        /// The topic.
        topic: String,
        /// The problem.
        reason: String,
    },
    /// Zstd chunk compression was asked for without the `zstd` feature.
    #[error("zstd compression requested, but vsr-bag was built without its `zstd` feature")]
    CompressionUnavailable,
    /// The periodic background flush failed; the bag is readable up to the last good chunk.
    #[error("background flush failed: {0}")]
    Background(String),
    /// A replay option is out of range.
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// YAML (metadata) could not be written.
    #[error("YAML: {0}")]
    Yaml(#[from] serde_yaml::Error),
}

/// Shorthand for results of this crate.
pub type Result<T, E = BagError> = std::result::Result<T, E>;

pub(crate) fn io_err(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> BagError {
    let path = path.into();
    move |source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            BagError::NotFound(path)
        } else {
            BagError::Io { path, source }
        }
    }
}

pub(crate) fn mcap_err(path: impl Into<PathBuf>) -> impl FnOnce(mcap::McapError) -> BagError {
    let path = path.into();
    move |source| match source {
        mcap::McapError::BadMagic => BagError::NotMcap {
            path,
            reason: "bad magic bytes".to_string(),
        },
        mcap::McapError::BadFooter | mcap::McapError::UnexpectedEof => BagError::Truncated {
            path,
            reason: source.to_string(),
        },
        source => BagError::Mcap { path, source },
    }
}
