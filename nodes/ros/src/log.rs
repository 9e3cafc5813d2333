//! Logging: `tracing` to stderr (for `ros2 launch` output) and rosout.

use ros2_client::{builtin_interfaces::Time, ros2::LogLevel, NodeLoggingHandle, RosoutRaw};

/// Default filter: our crates at `level`; RustDDS off (its datagram-size warnings, the expected
/// `/clock` type clash of ros2-client's own sim-time reader and shutdown chatter are noise);
/// ros2-client's own copy of rosout lines off ([`RosLogger`] writes them itself); its warning for
/// every Enhanced-mapping request without a related sample identity (it falls back to the
/// request's own identity, which is what the reply needs) off; its "ROS_DISTRO is not set" warning
/// off (that is normal without a ROS install; [`crate::RosNode::start`] warns on a real mismatch).
pub fn default_filter(level: &str) -> String {
    format!(
        "{level},rustdds=off,ros2_client=warn,ros2_client::rosout=off,\
         ros2_client::service::wrappers=error,ros2_client::distributions=error"
    )
}

/// Maps a ROS log level name (`debug`, `info`, `warn`, `error`, `fatal`) to a tracing one.
pub fn tracing_level(ros_level: &str) -> Option<&'static str> {
    match ros_level.to_ascii_lowercase().as_str() {
        "debug" => Some("debug"),
        "info" => Some("info"),
        "warn" | "warning" => Some("warn"),
        "error" | "fatal" => Some("error"),
        _ => None,
    }
}

/// Installs the stderr subscriber once. `RUST_LOG` wins over `ros_level`.
pub fn init_tracing(ros_level: Option<&str>) {
    let level = ros_level.and_then(tracing_level).unwrap_or("info");
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default_filter(level)));
    // Colour only on a terminal: under `vsr launch` or a log file the escapes are noise.
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(ansi)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}

/// Severity for [`RosLogger`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// Debug.
    Debug,
    /// Info.
    Info,
    /// Warning.
    Warn,
    /// Error.
    Error,
}

impl Severity {
    /// Parses a ROS level name.
    pub fn parse(s: &str) -> Option<Severity> {
        match s.to_ascii_lowercase().as_str() {
            "debug" => Some(Severity::Debug),
            "info" => Some(Severity::Info),
            "warn" | "warning" => Some(Severity::Warn),
            "error" | "fatal" => Some(Severity::Error),
            _ => None,
        }
    }
}

/// Logs to rosout and to stderr (a `tracing` event with target `vsr`).
pub struct RosLogger {
    handle: NodeLoggingHandle,
    name: String,
    min: Severity,
}

impl RosLogger {
    /// A logger for a node; messages below `min` are dropped.
    pub fn new(handle: NodeLoggingHandle, name: &str, min: Severity) -> Self {
        Self {
            handle,
            name: name.to_string(),
            min,
        }
    }

    /// Logs one message.
    pub fn log(&self, sev: Severity, msg: &str) {
        if sev < self.min {
            return;
        }
        let level = match sev {
            Severity::Debug => LogLevel::Debug,
            Severity::Info => LogLevel::Info,
            Severity::Warn => LogLevel::Warn,
            Severity::Error => LogLevel::Error,
        };
        match sev {
            Severity::Debug => tracing::debug!(target: "vsr", "[{}] {msg}", self.name),
            Severity::Info => tracing::info!(target: "vsr", "[{}] {msg}", self.name),
            Severity::Warn => tracing::warn!(target: "vsr", "[{}] {msg}", self.name),
            Severity::Error => tracing::error!(target: "vsr", "[{}] {msg}", self.name),
        }
        self.handle
            .rosout_raw(Time::now(), level, &self.name, msg, "", "", 0);
    }

    /// Info.
    pub fn info(&self, msg: impl AsRef<str>) {
        self.log(Severity::Info, msg.as_ref());
    }
    /// Warning.
    pub fn warn(&self, msg: impl AsRef<str>) {
        self.log(Severity::Warn, msg.as_ref());
    }
    /// Error.
    pub fn error(&self, msg: impl AsRef<str>) {
        self.log(Severity::Error, msg.as_ref());
    }
    /// Debug.
    pub fn debug(&self, msg: impl AsRef<str>) {
        self.log(Severity::Debug, msg.as_ref());
    }
}
