//! What the ROS environment variables say: domain, service mapping, discovery range.

use ros2_client::ServiceMapping;

/// Errors in the ROS environment.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum EnvError {
    /// `ROS_DOMAIN_ID` is not an integer in 0..=232.
    #[error("ROS_DOMAIN_ID={0:?} is not a domain id (an integer from 0 to 232)")]
    BadDomain(String),
    /// An RMW we cannot talk to, or an unknown mapping name.
    #[error("{0}")]
    BadMapping(String),
}

/// Highest domain id for which the RTPS port formula stays below 65535.
pub const MAX_DOMAIN_ID: u16 = 232;

/// Parses a `ROS_DOMAIN_ID` value; unset or empty means 0, as in rcl.
pub fn parse_domain_id(value: Option<&str>) -> Result<u16, EnvError> {
    match value.map(str::trim) {
        None | Some("") => Ok(0),
        Some(s) => match s.parse::<u16>() {
            Ok(d) if d <= MAX_DOMAIN_ID => Ok(d),
            _ => Err(EnvError::BadDomain(s.to_string())),
        },
    }
}

/// The domain id from `ROS_DOMAIN_ID`.
pub fn domain_id_from_env() -> Result<u16, EnvError> {
    parse_domain_id(std::env::var("ROS_DOMAIN_ID").ok().as_deref())
}

/// Parses a mapping name: `enhanced`, `cyclone` or `basic`.
pub fn parse_mapping_name(name: &str) -> Result<ServiceMapping, EnvError> {
    match name.trim().to_ascii_lowercase().as_str() {
        "enhanced" | "fastdds" | "fastrtps" => Ok(ServiceMapping::Enhanced),
        "cyclone" | "cyclonedds" => Ok(ServiceMapping::Cyclone),
        "basic" => Ok(ServiceMapping::Basic),
        other => Err(EnvError::BadMapping(format!(
            "unknown service mapping {other:?} (expected enhanced, cyclone or basic)"
        ))),
    }
}

/// The service mapping an RMW implementation uses on the wire.
///
/// Unset or `rmw_fastrtps_cpp`/`rmw_fastrtps_dynamic_cpp` → Enhanced (the ROS 2 default);
/// `rmw_cyclonedds_cpp` → Cyclone; `rmw_connextdds` → Enhanced, or Basic when
/// `RMW_CONNEXT_REQUEST_REPLY_MAPPING=basic`.
pub fn mapping_for_rmw(
    rmw: Option<&str>,
    connext_mapping: Option<&str>,
) -> Result<ServiceMapping, EnvError> {
    match rmw.map(str::trim) {
        None | Some("") | Some("rmw_fastrtps_cpp") | Some("rmw_fastrtps_dynamic_cpp") => {
            Ok(ServiceMapping::Enhanced)
        }
        Some("rmw_cyclonedds_cpp") => Ok(ServiceMapping::Cyclone),
        Some("rmw_connextdds") | Some("rmw_connextdds_pro") => {
            match connext_mapping.map(|s| s.trim().to_ascii_lowercase()) {
                Some(m) if m == "basic" => Ok(ServiceMapping::Basic),
                _ => Ok(ServiceMapping::Enhanced),
            }
        }
        Some(other) => Err(EnvError::BadMapping(format!(
            "RMW_IMPLEMENTATION={other:?} is not a DDS RMW this suite can talk to; \
             set VSR_SERVICE_MAPPING=enhanced|cyclone|basic to override"
        ))),
    }
}

/// The mapping from `VSR_SERVICE_MAPPING` (override), else from `RMW_IMPLEMENTATION`.
pub fn service_mapping_from_env() -> Result<ServiceMapping, EnvError> {
    if let Ok(m) = std::env::var("VSR_SERVICE_MAPPING") {
        if !m.trim().is_empty() {
            return parse_mapping_name(&m);
        }
    }
    mapping_for_rmw(
        std::env::var("RMW_IMPLEMENTATION").ok().as_deref(),
        std::env::var("RMW_CONNEXT_REQUEST_REPLY_MAPPING")
            .ok()
            .as_deref(),
    )
}

/// True if discovery must stay on this host: `ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`,
/// `ROS_LOCALHOST_ONLY=1` or `VSR_LOOPBACK_ONLY=1`.
pub fn loopback_only_from_env() -> bool {
    let is = |k: &str, v: &str| {
        std::env::var(k)
            .map(|x| x.trim().eq_ignore_ascii_case(v))
            .unwrap_or(false)
    };
    is("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        || is("ROS_LOCALHOST_ONLY", "1")
        || is("VSR_LOOPBACK_ONLY", "1")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn domain_ids() {
        assert_eq!(parse_domain_id(None), Ok(0));
        assert_eq!(parse_domain_id(Some("")), Ok(0));
        assert_eq!(parse_domain_id(Some(" 7 ")), Ok(7));
        assert_eq!(parse_domain_id(Some("232")), Ok(232));
        assert!(parse_domain_id(Some("233")).is_err());
        assert!(parse_domain_id(Some("-1")).is_err());
        assert!(parse_domain_id(Some("seven")).is_err());
    }

    #[test]
    fn mappings() {
        assert_eq!(mapping_for_rmw(None, None), Ok(ServiceMapping::Enhanced));
        assert_eq!(
            mapping_for_rmw(Some("rmw_fastrtps_cpp"), None),
            Ok(ServiceMapping::Enhanced)
        );
        assert_eq!(
            mapping_for_rmw(Some("rmw_cyclonedds_cpp"), None),
            Ok(ServiceMapping::Cyclone)
        );
        assert_eq!(
            mapping_for_rmw(Some("rmw_connextdds"), Some("basic")),
            Ok(ServiceMapping::Basic)
        );
        assert_eq!(
            mapping_for_rmw(Some("rmw_connextdds"), None),
            Ok(ServiceMapping::Enhanced)
        );
        assert!(mapping_for_rmw(Some("rmw_zenoh_cpp"), None).is_err());
        assert_eq!(parse_mapping_name("Cyclone"), Ok(ServiceMapping::Cyclone));
        assert!(parse_mapping_name("nope").is_err());
    }
}
