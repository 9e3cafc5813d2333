//! Logging: `tracing` to stderr (for `ros2 launch` output) and rosout.
//!
//! ros2-client and RustDDS log through the `log` crate; [`init_tracing`] bridges that into
//! `tracing` through [`ParamRequestBridge`], which turns ros2-client's warning for every
//! undecodable parameter-service request into one warning with a hint (see
//! [`ParamMismatchLog`]).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, Weak};

use ros2_client::{builtin_interfaces::Time, ros2::LogLevel, NodeLoggingHandle, RosoutRaw};
use tracing_log::log;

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

/// Installs the stderr subscriber once, and the `log` bridge ([`ParamRequestBridge`]). `RUST_LOG`
/// wins over `ros_level`.
pub fn init_tracing(ros_level: Option<&str>) {
    use tracing_log::AsLog;
    let level = ros_level.and_then(tracing_level).unwrap_or("info");
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default_filter(level)));
    // Colour only on a terminal: under `vsr launch` or a log file the escapes are noise.
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let subscriber = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(ansi)
        .with_writer(std::io::stderr)
        .with_target(false)
        .finish();
    // What `fmt().try_init()` does, with our bridge in place of a bare `LogTracer`.
    if tracing::subscriber::set_global_default(subscriber).is_ok()
        && log::set_boxed_logger(Box::new(ParamRequestBridge::new())).is_ok()
    {
        log::set_max_level(tracing::level_filters::LevelFilter::current().as_log());
    }
}

/// The node whose logger reports parameter-request mismatches to rosout as well (the latest
/// node started in this process; weak, so a node that is gone is not written to).
static MISMATCH_LOGGER: Mutex<Option<Weak<RosLogger>>> = Mutex::new(None);

/// Makes `logger` the one [`ParamRequestBridge`] reports through (rosout and stderr).
pub fn set_mismatch_logger(logger: &Arc<RosLogger>) {
    if let Ok(mut l) = MISMATCH_LOGGER.lock() {
        *l = Some(Arc::downgrade(logger));
    }
}

/// The messages with which ros2-client 0.12 (`src/node.rs`, the Spinner) reports a parameter
/// request it cannot read, and the service each belongs to.
const PARAM_REQUEST_ERRORS: [(&str, &str); 6] = [
    ("GetParameter request error", "get_parameters"),
    ("GetParameterTypes request error", "get_parameter_types"),
    ("SetParameters request error", "set_parameters"),
    (
        "SetParametersAtomically request error",
        "set_parameters_atomically",
    ),
    ("ListParameter request error", "list_parameters"),
    ("DescribeParameters request error", "describe_parameters"),
];

/// The hint for an undecodable parameter request: ros2-client serves the parameter services
/// with the Enhanced mapping only, so this is what `ros2 param` on rmw_cyclonedds_cpp causes.
pub const PARAM_MAPPING_HINT: &str = "mapping mismatch? ros2-client serves the parameter services \
     of every vsr node (get_parameters, set_parameters, list_parameters, ...) with the Enhanced \
     mapping (rmw_fastrtps_cpp, the ROS default) only, whatever RMW_IMPLEMENTATION says; a client \
     on rmw_cyclonedds_cpp (Cyclone mapping) gets no reply. Run `ros2 param` with \
     RMW_IMPLEMENTATION=rmw_fastrtps_cpp";

/// What to do with one `log` record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Verdict {
    /// Not a parameter-request error: log it as it is.
    Pass,
    /// The first parameter-request error of this process: log this message (with the hint) at
    /// warn level instead.
    First(String),
    /// A later one: log it at debug level only.
    Repeat,
}

/// Logs undecodable parameter-service requests once per process, with a hint about the service
/// mapping (issue 9: "a mapping mismatch is logged once, clearly"). ros2-client logs a warning
/// for every such request (`GetParameter request error Deserialization { … }`, with no hint),
/// and `ros2 param` on rmw_cyclonedds_cpp sends one per call; we cannot change ros2-client, so
/// the records are recognised by target (`ros2_client…`) and text.
#[derive(Debug, Default)]
pub struct ParamMismatchLog {
    warned: AtomicBool,
    count: AtomicU64,
}

impl ParamMismatchLog {
    /// A log that has warned about nothing yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Undecodable parameter requests seen so far.
    pub fn count(&self) -> u64 {
        self.count.load(Ordering::Relaxed)
    }

    /// Classifies a record of `target` whose text is `message`.
    pub fn classify(&self, target: &str, message: &str) -> Verdict {
        if !target.starts_with("ros2_client") {
            return Verdict::Pass;
        }
        let Some((_, service)) = PARAM_REQUEST_ERRORS
            .iter()
            .find(|(prefix, _)| message.starts_with(prefix))
        else {
            return Verdict::Pass;
        };
        self.count.fetch_add(1, Ordering::Relaxed);
        if self.warned.swap(true, Ordering::Relaxed) {
            return Verdict::Repeat;
        }
        Verdict::First(format!(
            "{service}: cannot decode a request (ros2-client: {message}); {PARAM_MAPPING_HINT}. \
             Ignored; further undecodable parameter requests are logged at debug level"
        ))
    }
}

/// The process's `log` logger: `tracing_log::LogTracer` (every record becomes a `tracing`
/// event, filtered and printed like our own), except for ros2-client's parameter-request errors,
/// which [`ParamMismatchLog`] reduces to one warning with a hint (to rosout too, through the
/// node's logger when there is one) and debug-level repeats.
pub struct ParamRequestBridge {
    inner: tracing_log::LogTracer,
    mismatch: ParamMismatchLog,
}

impl ParamRequestBridge {
    /// A bridge that has seen nothing yet.
    pub fn new() -> Self {
        Self {
            inner: tracing_log::LogTracer::new(),
            mismatch: ParamMismatchLog::new(),
        }
    }
}

impl Default for ParamRequestBridge {
    fn default() -> Self {
        Self::new()
    }
}

impl log::Log for ParamRequestBridge {
    fn enabled(&self, metadata: &log::Metadata<'_>) -> bool {
        self.inner.enabled(metadata)
    }

    fn log(&self, record: &log::Record<'_>) {
        // Only warnings can be the records we look for; skip formatting everything else.
        if record.level() != log::Level::Warn {
            return self.inner.log(record);
        }
        let text = record.args().to_string();
        match self.mismatch.classify(record.target(), &text) {
            Verdict::Pass => self.inner.log(record),
            Verdict::First(msg) => {
                let node = MISMATCH_LOGGER
                    .lock()
                    .ok()
                    .and_then(|l| l.as_ref().and_then(Weak::upgrade));
                match node {
                    Some(lg) => lg.warn(&msg),
                    None => tracing::warn!(target: "vsr", "{msg}"),
                }
            }
            Verdict::Repeat => self.inner.log(
                &log::Record::builder()
                    .args(format_args!(
                        "{text} (undecodable parameter request #{})",
                        self.mismatch.count()
                    ))
                    .level(log::Level::Debug)
                    .target(record.target())
                    .module_path(record.module_path())
                    .file(record.file())
                    .line(record.line())
                    .build(),
            ),
        }
    }

    fn flush(&self) {
        self.inner.flush()
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    const ERR: &str =
        "GetParameter request error Deserialization { reason: \"unexpected end of input\" }";

    #[test]
    fn parameter_request_errors_are_logged_once_with_a_hint() {
        let l = ParamMismatchLog::new();
        assert_eq!(
            l.classify("rustdds::rtps", ERR),
            Verdict::Pass,
            "other crates pass"
        );
        assert_eq!(
            l.classify("ros2_client::node", "Simulated clock receive error"),
            Verdict::Pass
        );
        assert_eq!(
            l.classify("ros2_client::node", "GetParameter response error Timeout"),
            Verdict::Pass,
            "only request errors"
        );
        let Verdict::First(m) = l.classify("ros2_client::node", ERR) else {
            panic!("the first one is logged")
        };
        assert!(m.starts_with("get_parameters: cannot decode a request (ros2-client: GetParameter"));
        assert!(
            m.contains("mapping mismatch?") && m.contains("RMW_IMPLEMENTATION=rmw_fastrtps_cpp")
        );
        for other in [
            ERR,
            "ListParameter request error Deserialization { reason: \"x\" }",
            "SetParameters request error Deserialization { reason: \"x\" }",
            "DescribeParameters request error Deserialization { reason: \"x\" }",
        ] {
            assert_eq!(
                l.classify("ros2_client::node", other),
                Verdict::Repeat,
                "{other}"
            );
        }
        assert_eq!(l.count(), 5);
        // Each service is named by its own message.
        let l = ParamMismatchLog::new();
        let Verdict::First(m) = l.classify("ros2_client::node", "ListParameter request error X")
        else {
            panic!("first")
        };
        assert!(m.starts_with("list_parameters: "), "{m}");
        let l = ParamMismatchLog::new();
        let Verdict::First(m) =
            l.classify("ros2_client::node", "GetParameterTypes request error X")
        else {
            panic!("first")
        };
        assert!(m.starts_with("get_parameter_types: "), "{m}");
    }
}
