//! `/clock` as `rosgraph_msgs/Clock` (ros2-client's own sim-time reader uses a different type,
//! see ROS-NOTES §2), and a reader of it for nodes with `use_sim_time`.

use std::sync::atomic::{AtomicI64, Ordering};
use std::sync::Arc;

use futures::StreamExt;
use ros2_client::{builtin_interfaces::Time, Message, MessageTypeName, Name, Node, Publisher};
use serde::{Deserialize, Serialize};

use crate::qos;

/// `rosgraph_msgs/msg/Clock`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub struct Clock {
    /// The simulation time.
    pub clock: Time,
}
impl Message for Clock {}

/// Converts seconds to a ROS time stamp (negative and non-finite values become 0).
pub fn time_from_secs(t: f64) -> Time {
    if t.is_finite() && t > 0.0 {
        Time::from_nanos((t * 1e9).round().min(i64::MAX as f64) as i64)
    } else {
        Time::ZERO
    }
}

/// Publishes `/clock`.
pub struct ClockPublisher {
    publisher: Publisher<Clock>,
}

impl ClockPublisher {
    /// Creates the `/clock` publisher (best-effort, depth 1).
    pub fn new(node: &mut Node) -> Result<Self, ros2_client::CreateError> {
        let name = Name::new("/", "clock").map_err(|e| ros2_client::CreateError::BadParameter {
            reason: e.to_string(),
        })?;
        let topic = node.create_topic(
            &name,
            MessageTypeName::new("rosgraph_msgs", "Clock"),
            &qos::clock(),
        )?;
        Ok(Self {
            publisher: node.create_publisher(&topic, None)?,
        })
    }

    /// Publishes a sim time in seconds.
    pub fn publish_secs(&self, t: f64) {
        if let Err(e) = self.publisher.publish(Clock {
            clock: time_from_secs(t),
        }) {
            tracing::debug!("clock publish failed: {e}");
        }
    }
}

/// The latest `/clock` value, shared.
#[derive(Clone, Default)]
pub struct SimClock {
    nanos: Arc<AtomicI64>,
}

impl SimClock {
    /// Subscribes to `/clock` and returns the shared clock plus the task that feeds it.
    pub fn subscribe(
        node: &mut Node,
    ) -> Result<(SimClock, impl std::future::Future<Output = ()> + Send), ros2_client::CreateError>
    {
        let name = Name::new("/", "clock").map_err(|e| ros2_client::CreateError::BadParameter {
            reason: e.to_string(),
        })?;
        let topic = node.create_topic(
            &name,
            MessageTypeName::new("rosgraph_msgs", "Clock"),
            &qos::clock(),
        )?;
        let sub = node.create_subscription::<Clock>(&topic, None)?;
        let clock = SimClock::default();
        let c = clock.clone();
        let task = async move {
            let stream = sub.async_stream();
            futures::pin_mut!(stream);
            while let Some(item) = stream.next().await {
                if let Ok((m, _)) = item {
                    c.nanos.store(m.clock.to_nanos(), Ordering::Relaxed);
                }
            }
        };
        Ok((clock, task))
    }

    /// Latest sim time; `None` before the first `/clock` message.
    pub fn now(&self) -> Option<Time> {
        match self.nanos.load(Ordering::Relaxed) {
            0 => None,
            n => Some(Time::from_nanos(n)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_to_time() {
        assert_eq!(time_from_secs(1.5).to_nanos(), 1_500_000_000);
        assert_eq!(time_from_secs(f64::NAN), Time::ZERO);
        assert_eq!(time_from_secs(-3.0), Time::ZERO);
    }
}
