//! ROS 2 plumbing for the vsr suite on ros2-client 0.12 (pure Rust DDS): context from the
//! environment, `--ros-args`, explicit QoS, the service mapping, `/clock` as `rosgraph_msgs/Clock`,
//! rosout + stderr logging, graceful shutdown and a service loop that survives bad requests.
//! See `shared/docs/ROS-NOTES.md` for why each piece exists.

pub mod args;
pub mod client;
pub mod clock;
pub mod env;
pub mod graph;
pub mod introspection;
pub mod log;
pub mod node;
pub mod qos;
pub mod server;
pub mod shutdown;

pub use args::{NodeIdentity, RosArgs};
pub use node::{NodeError, NodeSpec, RosNode};
pub use ros2_client;
pub use server::serve;
pub use shutdown::{Shutdown, StopReason};
