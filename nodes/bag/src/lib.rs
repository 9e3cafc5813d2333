//! rosbag2-compatible MCAP bags for the vsr suite (issue 6, library half).
//!
//! * [`BagWriter`] records topics and service calls (as Jazzy service events on
//!   `<service>/_service_event`) into a rosbag2 bag directory — `metadata.yaml` plus one `.mcap`
//!   — following rosbag2's mcap storage conventions (ROS-NOTES §3), so that `ros2 bag`,
//!   rosbags, mcap-ros2-support and Foxglove read it. Chunks are written out at least every
//!   second, so a killed recorder loses at most the last second.
//! * [`recover`] rebuilds the summary and `metadata.yaml` of a bag whose writer was killed.
//! * [`BagReader`] yields messages in log-time order with channel, QoS and timing, and
//!   [`schedule`] turns them into a replay plan (`--rate`, `--topics`, `--clock`, service
//!   requests) for `vsr bag play`; [`info`] summarises a bag (for `vsr bag info`).
//!
//! Every failure is a [`BagError`] naming the path and the problem.

#![warn(missing_docs)]

mod error;
mod info;
pub mod metadata;
mod play;
pub mod qos;
mod reader;
mod recover;
mod writer;

pub use error::{BagError, Result};
pub use info::{info, BagInfo, ServiceInfo, TopicInfo};
pub use metadata::MetadataVersion;
pub use play::{schedule, ClockTicks, Plan, PlanIter, PlayItem, PlayOptions, MAX_CLOCK_HZ};
pub use qos::QosProfile;
pub use reader::{BagMessage, BagReader, ChannelInfo, SERVICE_EVENT_SUFFIX};
pub use recover::{recover, FileRecovery, RecoveryReport};
pub use writer::{
    now_ns, BagWriter, BagWriterOptions, CallSide, ChannelId, Compression, ServiceCall,
    ServiceChannel, TopicStats, WriterStats,
};
