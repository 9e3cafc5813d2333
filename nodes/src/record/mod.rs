//! Issue 6, DDS side: the recorder (`/vsr/recorder`, `vsr record`) and `vsr bag info | recover |
//! play`, on `vsr_bag` (bag files) and ros2-client/RustDDS (the wire).
//!
//! * [`run_record`]: subscribes to every topic of the suite — the known list, plus any
//!   `/vsr/...` topic (and `<service>/_service_event`) discovered in the DDS graph whose type is
//!   in `vsr_msgs` — with the publishers' QoS, and writes the raw CDR samples (log time =
//!   receive, publish time = the DDS source timestamp) into a rosbag2 bag.
//! * [`run_bag`] / [`BagArgs`]: `info`, `recover` and `play` (recorded timing and QoS, `/clock`,
//!   and, with `--services`, the recorded requests sent to the live servers).
//!
//! Samples travel as raw bytes in both directions ([`raw`]), so what is recorded is exactly
//! what was on the wire and what is replayed is exactly what was recorded.

pub mod cli;
pub mod player;
pub mod raw;
pub mod recorder;
pub mod types;

pub use cli::{run_bag, run_bag_args, BagArgs, BagCommand};
pub use player::{play, PlayArgs, PlaySummary};
pub use recorder::{record, run_record, run_record_cli, RecordArgs, RecordSummary};
