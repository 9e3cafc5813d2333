//! Offered QoS profiles as rosbag2 stores them (`offered_qos_profiles`, ROS-NOTES §3).
//!
//! rosbag2 keeps, per topic, the QoS of every publisher it saw, as YAML:
//! * metadata version 9 (Jazzy and later): a YAML *list* of maps with string enums
//!   (`history: keep_last`, `reliability: reliable`, `durability: volatile`, `liveliness:
//!   automatic`);
//! * version ≤ 8 (Humble reads this): a YAML *string* holding that list with the rmw integer
//!   enums (history 1 keep_last / 2 keep_all / 3 unknown; reliability 1 reliable /
//!   2 best_effort; durability 1 transient_local / 2 volatile; liveliness 1 automatic /
//!   3 manual_by_topic). Humble cannot parse the v9 form.
//!
//! The MCAP channel metadata key `offered_qos_profiles` holds the same YAML text as a string.
//! Infinite durations are `{sec: 9223372036, nsec: 854775807}` (rmw's `RMW_DURATION_INFINITE`).

use serde_yaml::{Mapping, Value};

/// rmw history policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum History {
    /// Keep the last `depth` samples (the ROS default).
    #[default]
    KeepLast,
    /// Keep all samples.
    KeepAll,
    /// The middleware's default.
    SystemDefault,
    /// Unknown (rosbag2 writes this for topics whose publishers disagree).
    Unknown,
}

/// rmw reliability policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Reliability {
    /// Reliable (the ROS default).
    #[default]
    Reliable,
    /// Best effort (sensor data, `/clock`).
    BestEffort,
    /// The middleware's default.
    SystemDefault,
    /// Match the publishers (Iron and later).
    BestAvailable,
    /// Unknown.
    Unknown,
}

/// rmw durability policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Durability {
    /// Volatile (the ROS default).
    #[default]
    Volatile,
    /// Transient local (latched: `/tf_static`, `/rosout`).
    TransientLocal,
    /// The middleware's default.
    SystemDefault,
    /// Match the publishers (Iron and later).
    BestAvailable,
    /// Unknown.
    Unknown,
}

/// rmw liveliness policy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Liveliness {
    /// Automatic (the ROS default).
    #[default]
    Automatic,
    /// Manual by topic.
    ManualByTopic,
    /// The middleware's default.
    SystemDefault,
    /// Match the publishers (Iron and later).
    BestAvailable,
    /// Unknown.
    Unknown,
}

/// A duration of a QoS policy; `None` is infinite (rmw's `RMW_DURATION_INFINITE`).
pub type QosDuration = Option<std::time::Duration>;

/// One offered QoS profile, as rosbag2 records it for a topic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QosProfile {
    /// History kind.
    pub history: History,
    /// History depth (for `KeepLast`).
    pub depth: u32,
    /// Reliability.
    pub reliability: Reliability,
    /// Durability.
    pub durability: Durability,
    /// Deadline (`None` = infinite).
    pub deadline: QosDuration,
    /// Lifespan (`None` = infinite).
    pub lifespan: QosDuration,
    /// Liveliness kind.
    pub liveliness: Liveliness,
    /// Liveliness lease (`None` = infinite).
    pub liveliness_lease_duration: QosDuration,
    /// Do not mangle names with `rt/`, `rq/`, `rr/`.
    pub avoid_ros_namespace_conventions: bool,
}

impl Default for QosProfile {
    /// The ROS 2 default for topics: reliable, volatile, keep last 10 (ROS-NOTES §4).
    fn default() -> Self {
        QosProfile {
            history: History::KeepLast,
            depth: 10,
            reliability: Reliability::Reliable,
            durability: Durability::Volatile,
            deadline: None,
            lifespan: None,
            liveliness: Liveliness::Automatic,
            liveliness_lease_duration: None,
            avoid_ros_namespace_conventions: false,
        }
    }
}

impl QosProfile {
    /// Reliable, volatile, keep last `depth`.
    pub fn reliable(depth: u32) -> Self {
        QosProfile {
            depth,
            ..Self::default()
        }
    }
    /// Best effort, volatile, keep last `depth` (sensor data: depth 5; `/clock`: depth 1).
    pub fn best_effort(depth: u32) -> Self {
        QosProfile {
            depth,
            reliability: Reliability::BestEffort,
            ..Self::default()
        }
    }
    /// Reliable, transient local, keep last `depth` (latched topics).
    pub fn transient_local(depth: u32) -> Self {
        QosProfile {
            depth,
            durability: Durability::TransientLocal,
            ..Self::default()
        }
    }
}

/// Which YAML form to write (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QosFormat {
    /// Metadata v9: string enums (Jazzy and later).
    Strings,
    /// Metadata ≤ v8: rmw integer enums (Humble).
    Integers,
}

const INFINITE_SEC: u64 = 9_223_372_036;
const INFINITE_NSEC: u64 = 854_775_807;

fn duration_value(d: QosDuration) -> Value {
    let (sec, nsec) = match d {
        None => (INFINITE_SEC, INFINITE_NSEC),
        Some(d) => (d.as_secs(), u64::from(d.subsec_nanos())),
    };
    let mut m = Mapping::new();
    m.insert("sec".into(), sec.into());
    m.insert("nsec".into(), nsec.into());
    Value::Mapping(m)
}

fn enum_value(format: QosFormat, name: &'static str, int: u64) -> Value {
    match format {
        QosFormat::Strings => Value::String(name.to_string()),
        QosFormat::Integers => Value::Number(int.into()),
    }
}

impl QosProfile {
    /// This profile as a YAML map in the given form.
    pub fn to_yaml_value(&self, format: QosFormat) -> Value {
        let history = match self.history {
            History::SystemDefault => ("system_default", 0),
            History::KeepLast => ("keep_last", 1),
            History::KeepAll => ("keep_all", 2),
            History::Unknown => ("unknown", 3),
        };
        let reliability = match self.reliability {
            Reliability::SystemDefault => ("system_default", 0),
            Reliability::Reliable => ("reliable", 1),
            Reliability::BestEffort => ("best_effort", 2),
            Reliability::Unknown => ("unknown", 3),
            Reliability::BestAvailable => ("best_available", 4),
        };
        let durability = match self.durability {
            Durability::SystemDefault => ("system_default", 0),
            Durability::TransientLocal => ("transient_local", 1),
            Durability::Volatile => ("volatile", 2),
            Durability::Unknown => ("unknown", 3),
            Durability::BestAvailable => ("best_available", 4),
        };
        let liveliness = match self.liveliness {
            Liveliness::SystemDefault => ("system_default", 0),
            Liveliness::Automatic => ("automatic", 1),
            Liveliness::ManualByTopic => ("manual_by_topic", 3),
            Liveliness::Unknown => ("unknown", 4),
            Liveliness::BestAvailable => ("best_available", 5),
        };
        let mut m = Mapping::new();
        m.insert("history".into(), enum_value(format, history.0, history.1));
        m.insert("depth".into(), u64::from(self.depth).into());
        m.insert(
            "reliability".into(),
            enum_value(format, reliability.0, reliability.1),
        );
        m.insert(
            "durability".into(),
            enum_value(format, durability.0, durability.1),
        );
        m.insert("deadline".into(), duration_value(self.deadline));
        m.insert("lifespan".into(), duration_value(self.lifespan));
        m.insert(
            "liveliness".into(),
            enum_value(format, liveliness.0, liveliness.1),
        );
        m.insert(
            "liveliness_lease_duration".into(),
            duration_value(self.liveliness_lease_duration),
        );
        m.insert(
            "avoid_ros_namespace_conventions".into(),
            self.avoid_ros_namespace_conventions.into(),
        );
        Value::Mapping(m)
    }

    /// Parses one profile map (either form; unknown values become `Unknown`).
    pub fn from_yaml_value(v: &Value) -> Result<Self, String> {
        let m = v
            .as_mapping()
            .ok_or_else(|| format!("a QoS profile must be a map, got {v:?}"))?;
        let get = |k: &str| m.get(Value::String(k.to_string()));
        let mut q = QosProfile::default();
        let token = |k: &str| -> Option<String> {
            match get(k)? {
                Value::String(s) => Some(s.to_ascii_lowercase()),
                Value::Number(n) => Some(n.to_string()),
                _ => None,
            }
        };
        if let Some(t) = token("history") {
            q.history = match t.as_str() {
                "keep_last" | "1" => History::KeepLast,
                "keep_all" | "2" => History::KeepAll,
                "system_default" | "0" => History::SystemDefault,
                _ => History::Unknown,
            };
        }
        if let Some(d) = get("depth").and_then(Value::as_u64) {
            q.depth = u32::try_from(d).unwrap_or(u32::MAX);
        }
        if let Some(t) = token("reliability") {
            q.reliability = match t.as_str() {
                "reliable" | "1" => Reliability::Reliable,
                "best_effort" | "2" => Reliability::BestEffort,
                "system_default" | "0" => Reliability::SystemDefault,
                "best_available" | "4" => Reliability::BestAvailable,
                _ => Reliability::Unknown,
            };
        }
        if let Some(t) = token("durability") {
            q.durability = match t.as_str() {
                "volatile" | "2" => Durability::Volatile,
                "transient_local" | "1" => Durability::TransientLocal,
                "system_default" | "0" => Durability::SystemDefault,
                "best_available" | "4" => Durability::BestAvailable,
                _ => Durability::Unknown,
            };
        }
        if let Some(t) = token("liveliness") {
            q.liveliness = match t.as_str() {
                "automatic" | "1" => Liveliness::Automatic,
                "manual_by_topic" | "3" => Liveliness::ManualByTopic,
                "system_default" | "0" => Liveliness::SystemDefault,
                "best_available" | "5" => Liveliness::BestAvailable,
                _ => Liveliness::Unknown,
            };
        }
        q.deadline = parse_duration(get("deadline"));
        q.lifespan = parse_duration(get("lifespan"));
        q.liveliness_lease_duration = parse_duration(get("liveliness_lease_duration"));
        if let Some(b) = get("avoid_ros_namespace_conventions").and_then(Value::as_bool) {
            q.avoid_ros_namespace_conventions = b;
        }
        Ok(q)
    }
}

fn parse_duration(v: Option<&Value>) -> QosDuration {
    let m = v?.as_mapping()?;
    let sec = m
        .get(Value::String("sec".into()))
        .and_then(Value::as_u64)
        .unwrap_or(0);
    let nsec = m
        .get(Value::String("nsec".into()))
        .and_then(Value::as_u64)
        .unwrap_or(0);
    if sec >= INFINITE_SEC || (sec == 0 && nsec == 0) {
        // rosbag2 writes 0/0 for "default" and the infinite marker for infinite; both mean
        // "no limit" to a publisher.
        return None;
    }
    Some(std::time::Duration::new(
        sec,
        u32::try_from(nsec.min(999_999_999)).unwrap_or(0),
    ))
}

/// The profiles as a YAML list value.
pub fn profiles_to_value(profiles: &[QosProfile], format: QosFormat) -> Value {
    Value::Sequence(profiles.iter().map(|p| p.to_yaml_value(format)).collect())
}

/// The profiles as YAML text (the MCAP channel metadata value, and the v≤8 metadata.yaml
/// string).
pub fn profiles_to_string(profiles: &[QosProfile], format: QosFormat) -> String {
    if profiles.is_empty() {
        return String::new();
    }
    serde_yaml::to_string(&profiles_to_value(profiles, format))
        .map(|s| s.trim_end().to_string())
        .unwrap_or_default()
}

/// Parses `offered_qos_profiles` in any of its forms: a YAML list, or a string holding one
/// (string or integer enums). An empty string is no profiles.
pub fn parse_profiles(v: &Value) -> Result<Vec<QosProfile>, String> {
    match v {
        Value::Null => Ok(Vec::new()),
        Value::String(s) => parse_profiles_str(s),
        Value::Sequence(items) => items.iter().map(QosProfile::from_yaml_value).collect(),
        other => Err(format!(
            "offered_qos_profiles must be a list or a string, got {other:?}"
        )),
    }
}

/// Parses the YAML text of `offered_qos_profiles` (as in MCAP channel metadata).
pub fn parse_profiles_str(s: &str) -> Result<Vec<QosProfile>, String> {
    if s.trim().is_empty() {
        return Ok(Vec::new());
    }
    let v: Value = serde_yaml::from_str(s).map_err(|e| format!("offered_qos_profiles: {e}"))?;
    match v {
        Value::String(_) => Err("offered_qos_profiles: nested string".to_string()),
        other => parse_profiles(&other),
    }
}

/// The ros2-client QoS to publish a recorded topic with (`vsr bag play`). Policies rosbag2
/// records as system default / unknown / best available become the ROS defaults (reliable,
/// volatile, automatic); a keep-last depth of 0 becomes 10.
impl From<&QosProfile> for ros2_client::QosProfile {
    fn from(q: &QosProfile) -> Self {
        use ros2_client::qos as r;
        let depth = if q.depth == 0 { 10 } else { q.depth as usize };
        ros2_client::QosProfile {
            reliability: match q.reliability {
                Reliability::BestEffort => r::Reliability::BestEffort,
                _ => r::Reliability::Reliable {
                    when_full: r::WhenFull::DEFAULT,
                },
            },
            durability: match q.durability {
                Durability::TransientLocal => r::Durability::TransientLocal,
                _ => r::Durability::Volatile,
            },
            history: match q.history {
                History::KeepAll => r::History::KeepAll,
                _ => r::History::KeepLast { depth },
            },
            deadline: q.deadline,
            lifespan: q.lifespan,
            liveliness: match q.liveliness {
                Liveliness::ManualByTopic => r::Liveliness::ManualByTopic,
                _ => r::Liveliness::Automatic,
            },
            liveliness_lease: q.liveliness_lease_duration,
        }
    }
}

/// The QoS a ros2-client publisher offers, to record with its topic.
impl From<&ros2_client::QosProfile> for QosProfile {
    fn from(q: &ros2_client::QosProfile) -> Self {
        use ros2_client::qos as r;
        let (history, depth) = match q.history {
            r::History::KeepLast { depth } => {
                (History::KeepLast, u32::try_from(depth).unwrap_or(u32::MAX))
            }
            r::History::KeepAll => (History::KeepAll, 0),
        };
        QosProfile {
            history,
            depth,
            reliability: match q.reliability {
                r::Reliability::BestEffort => Reliability::BestEffort,
                r::Reliability::Reliable { .. } => Reliability::Reliable,
            },
            durability: match q.durability {
                r::Durability::Volatile => Durability::Volatile,
                r::Durability::TransientLocal => Durability::TransientLocal,
            },
            deadline: q.deadline,
            lifespan: q.lifespan,
            liveliness: match q.liveliness {
                r::Liveliness::Automatic => Liveliness::Automatic,
                r::Liveliness::ManualByTopic => Liveliness::ManualByTopic,
            },
            liveliness_lease_duration: q.liveliness_lease,
            avoid_ros_namespace_conventions: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms_roundtrip() {
        let profiles = vec![
            QosProfile::default(),
            QosProfile {
                lifespan: Some(std::time::Duration::from_secs(10)),
                ..QosProfile::transient_local(1000)
            },
            QosProfile::best_effort(1),
        ];
        for f in [QosFormat::Strings, QosFormat::Integers] {
            let s = profiles_to_string(&profiles, f);
            assert_eq!(parse_profiles_str(&s), Ok(profiles.clone()), "{s}");
        }
        let s = profiles_to_string(&profiles[..1], QosFormat::Strings);
        assert!(
            s.contains("history: keep_last") && s.contains("sec: 9223372036"),
            "{s}"
        );
        let s = profiles_to_string(&profiles[..1], QosFormat::Integers);
        assert!(
            s.contains("history: 1") && s.contains("durability: 2"),
            "{s}"
        );
    }

    #[test]
    fn ros2_client_conversion_roundtrips() {
        for q in [
            QosProfile::default(),
            QosProfile::best_effort(5),
            QosProfile {
                lifespan: Some(std::time::Duration::from_secs(10)),
                ..QosProfile::transient_local(1000)
            },
        ] {
            let r: ros2_client::QosProfile = (&q).into();
            assert_eq!(QosProfile::from(&r), q);
        }
        let r: ros2_client::QosProfile = (&QosProfile::best_effort(0)).into();
        assert_eq!(r.history, ros2_client::qos::History::KeepLast { depth: 10 });
    }

    #[test]
    fn bad_qos_is_an_error() {
        assert!(parse_profiles_str("- 3").is_err());
        assert!(parse_profiles_str("{a: [").is_err());
        assert_eq!(parse_profiles_str(""), Ok(vec![]));
    }
}
