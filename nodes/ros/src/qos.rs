//! QoS profiles, set explicitly (ros2-client's own defaults are depth 1 and best-effort readers).

use std::time::Duration;

use ros2_client::{
    qos::{Durability, History, WhenFull},
    QosProfile,
};

/// ROS 2 default for topics: reliable, volatile, keep-last 10.
pub fn ros_default() -> QosProfile {
    QosProfile::publisher_default()
        .reliability_reliable(WhenFull::DEFAULT)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// ROS 2 sensor data: best-effort, volatile, keep-last 5.
pub fn sensor_data() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 5 })
}

/// ROS 2 services: reliable, volatile, keep-last 10.
pub fn services() -> QosProfile {
    ros_default()
}

/// `/clock`: best-effort, keep-last 1.
pub fn clock() -> QosProfile {
    QosProfile::subscription_default()
        .reliability_best_effort()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 1 })
}

/// `/rosout` as rclcpp offers it: reliable, transient-local, keep-last 1000, lifespan 10 s.
pub fn rosout() -> QosProfile {
    ros_default()
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1000 })
        .lifespan(Some(Duration::from_secs(10)))
}

/// Latched state (last value for late joiners): reliable, transient-local, keep-last 1.
pub fn latched() -> QosProfile {
    ros_default()
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ros2_client::qos::Reliability;

    #[test]
    fn profiles_are_what_ros_uses() {
        let d = ros_default();
        assert!(matches!(d.reliability, Reliability::Reliable { .. }));
        assert_eq!(d.durability, Durability::Volatile);
        assert_eq!(d.history, History::KeepLast { depth: 10 });
        assert_eq!(clock().reliability, Reliability::BestEffort);
        assert_eq!(clock().history, History::KeepLast { depth: 1 });
        assert_eq!(sensor_data().history, History::KeepLast { depth: 5 });
        assert_eq!(rosout().durability, Durability::TransientLocal);
        assert_eq!(rosout().lifespan, Some(Duration::from_secs(10)));
    }
}
