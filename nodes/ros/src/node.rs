//! A ROS node set up the way ROS users expect: domain, mapping, `--ros-args`, parameters, logging.

use std::collections::BTreeMap;
use std::net::{IpAddr, Ipv4Addr};
use std::sync::Arc;

use ros2_client::{
    dds::rustdds::DomainParticipantBuilder, Client, Context, Message, MessageTypeName, Name, Node,
    NodeName, NodeOptions, ParameterValue, Publisher, QosProfile, Server, ServiceMapping,
    ServiceTypeName, Subscription,
};
use serde::{de::DeserializeOwned, Serialize};

use crate::args::{ArgsError, NodeIdentity, RosArgs};
use crate::env::{self, EnvError};
use crate::log::{init_tracing, RosLogger, Severity};
use crate::qos;
use crate::server::BadRequestLog;

/// Why a node could not start.
#[derive(Debug, thiserror::Error)]
pub enum NodeError {
    /// Bad `--ros-args`.
    #[error(transparent)]
    Args(#[from] ArgsError),
    /// Bad environment.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A parameter override of the wrong type, or an invalid value.
    #[error("parameter {name}: {reason}")]
    Parameter {
        /// Name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// DDS / ros2-client failure.
    #[error("ROS: {0}")]
    Ros(String),
}

fn ros_err(e: impl std::fmt::Debug) -> NodeError {
    NodeError::Ros(format!("{e:?}"))
}

/// What a node is called and which parameters it has (with defaults).
#[derive(Debug, Clone)]
pub struct NodeSpec {
    /// Default namespace (e.g. `/vsr`).
    pub namespace: String,
    /// Default base name.
    pub name: String,
    /// Declared parameters and their defaults.
    pub parameters: Vec<(String, ParameterValue)>,
}

/// A started node: ros2-client `Node` plus what we parsed.
pub struct RosNode {
    /// The ros2-client node (create entities before sharing it).
    pub node: Node,
    /// Its context.
    pub context: Context,
    /// Final namespace and name.
    pub identity: NodeIdentity,
    /// Service mapping used by every server and client of this node.
    pub mapping: ServiceMapping,
    /// The parsed ROS arguments.
    pub args: RosArgs,
    /// Effective parameter values (defaults merged with overrides).
    pub params: BTreeMap<String, ParameterValue>,
    /// rosout + stderr logger.
    pub logger: Arc<RosLogger>,
}

/// Converts an override to the declared type (integers are accepted for doubles).
fn coerce(
    name: &str,
    default: &ParameterValue,
    v: ParameterValue,
) -> Result<ParameterValue, NodeError> {
    use ParameterValue as P;
    Ok(match (default, v) {
        (P::Double(_), P::Integer(i)) => P::Double(i as f64),
        (P::DoubleArray(_), P::IntegerArray(a)) => {
            P::DoubleArray(a.into_iter().map(|i| i as f64).collect())
        }
        (P::String(_), P::Integer(i)) => P::String(i.to_string()),
        (P::String(_), P::Double(d)) => P::String(d.to_string()),
        (P::String(_), P::Boolean(b)) => P::String(b.to_string()),
        (_, P::StringArray(a))
            if a.is_empty()
                && matches!(
                    default,
                    P::DoubleArray(_) | P::IntegerArray(_) | P::BooleanArray(_) | P::StringArray(_)
                ) =>
        {
            match default {
                P::DoubleArray(_) => P::DoubleArray(vec![]),
                P::IntegerArray(_) => P::IntegerArray(vec![]),
                P::BooleanArray(_) => P::BooleanArray(vec![]),
                _ => P::StringArray(vec![]),
            }
        }
        (d, v) if std::mem::discriminant(d) == std::mem::discriminant(&v) => v,
        (d, v) => {
            return Err(NodeError::Parameter {
                name: name.to_string(),
                reason: format!(
                    "expects {:?}, got {:?}",
                    d.to_parameter_type(),
                    v.to_parameter_type()
                ),
            })
        }
    })
}

/// A parameter value as it is written after `-p name:=` (YAML).
fn yaml_value(v: &ParameterValue) -> String {
    use ParameterValue as P;
    fn list<T>(items: &[T], f: impl Fn(&T) -> String) -> String {
        format!("[{}]", items.iter().map(f).collect::<Vec<_>>().join(", "))
    }
    fn text(s: &str) -> String {
        let plain = !s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/'))
            && s.parse::<f64>().is_err()
            && !matches!(s, "true" | "false" | "null" | "~");
        if plain {
            s.to_string()
        } else {
            format!("'{}'", s.replace('\'', "''"))
        }
    }
    match v {
        P::NotSet => "~".into(),
        P::Boolean(b) => b.to_string(),
        P::Integer(i) => i.to_string(),
        P::Double(d) => format!("{d:?}"),
        P::String(s) => text(s),
        P::ByteArray(a) => list(a, |x| x.to_string()),
        P::BooleanArray(a) => list(a, |x| x.to_string()),
        P::IntegerArray(a) => list(a, |x| x.to_string()),
        P::DoubleArray(a) => list(a, |x| format!("{x:?}")),
        P::StringArray(a) => list(a, |x| text(x)),
    }
}

/// The rule for `set_parameters` on a running node (ros2-client's parameter validator): every
/// vsr node reads its parameters once, at start-up, so a new value would be stored and reported
/// but change nothing. Such a set is refused (the caller gets `successful = false` and this
/// reason) instead of silently accepted; setting a parameter to the value it already has is
/// allowed (that changes nothing either, and keeps `ros2 param load` of a dump working).
/// `use_sim_time` is not ours: ros2-client checks and applies it itself.
pub fn read_at_startup(
    startup: &BTreeMap<String, ParameterValue>,
    name: &str,
    value: &ParameterValue,
) -> Result<(), String> {
    match startup.get(name) {
        Some(v) if v == value => Ok(()),
        _ => Err(format!(
            "parameter {name} is read at start-up only, so changing it on a running node would \
             have no effect; restart the node with --ros-args -p {name}:={}",
            yaml_value(value)
        )),
    }
}

impl RosNode {
    /// Starts a node from the process arguments (without the program name). Returns the node and
    /// the arguments that were not ROS arguments.
    ///
    /// Reads `ROS_DOMAIN_ID`, `RMW_IMPLEMENTATION` (or `VSR_SERVICE_MAPPING`), the discovery range
    /// (`ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`, `ROS_LOCALHOST_ONLY=1`, `VSR_LOOPBACK_ONLY=1`)
    /// and `--ros-args`; installs the stderr logger. A parameter `service_mapping`, if declared and
    /// not empty, overrides the environment's mapping.
    pub fn start(spec: &NodeSpec, argv: &[String]) -> Result<(RosNode, Vec<String>), NodeError> {
        let (args, rest) = RosArgs::parse(argv)?;
        let identity = args.identity(&spec.namespace, &spec.name);
        init_tracing(args.log_level_for(&identity.name).as_deref());
        if !args.ignored.is_empty() {
            tracing::debug!("ignored ROS arguments: {:?}", args.ignored);
        }
        let overrides = args.parameter_overrides(&identity)?;
        let mut params = BTreeMap::new();
        for (k, d) in &spec.parameters {
            let v = match overrides.get(k) {
                Some(o) => coerce(k, d, o.clone())?,
                None => d.clone(),
            };
            params.insert(k.clone(), v);
        }
        for k in overrides.keys() {
            if !params.contains_key(k) && k != "use_sim_time" {
                tracing::warn!(
                    "parameter override {k} ignored: {} has no such parameter",
                    identity.name
                );
            }
        }
        if let Ok(d) = std::env::var("ROS_DISTRO") {
            let built = ros2_client::COMPILED_ROS_DISTRO.as_str();
            if !d.trim().is_empty() && !d.trim().eq_ignore_ascii_case(built) {
                tracing::warn!(
                    "ROS_DISTRO={d} but this build speaks {built} (the Gid layout differs between \
                     Humble and later); build with the matching feature"
                );
            }
        }
        let domain = env::domain_id_from_env()?;
        let mut mapping = env::service_mapping_from_env()?;
        if let Some(ParameterValue::String(m)) = params.get("service_mapping") {
            if !m.trim().is_empty() {
                mapping = env::parse_mapping_name(m)?;
            }
        }
        let mut builder = DomainParticipantBuilder::new(domain);
        if env::loopback_only_from_env() {
            builder = builder.with_only_networks([IpAddr::V4(Ipv4Addr::LOCALHOST)]);
        }
        let dp = builder.build().map_err(ros_err)?;
        let context = Context::from_domain_participant(dp).map_err(ros_err)?;
        let startup = params.clone();
        let mut options = NodeOptions::new()
            .enable_rosout(true)
            .parameter_validator(Box::new(move |name, value| {
                read_at_startup(&startup, name, value)
            }));
        for (k, v) in &params {
            options = options.declare_parameter(k, v.clone());
        }
        let node_name = NodeName::new(&identity.namespace, &identity.name).map_err(ros_err)?;
        let node = context.new_node(node_name, options).map_err(ros_err)?;
        if let Some(v) = overrides.get("use_sim_time") {
            node.set_parameter("use_sim_time", v.clone())
                .map_err(|e| NodeError::Parameter {
                    name: "use_sim_time".into(),
                    reason: e,
                })?;
        }
        let min = args
            .log_level_for(&identity.name)
            .as_deref()
            .and_then(Severity::parse)
            .unwrap_or(Severity::Info);
        let logger = Arc::new(RosLogger::new(node.logging_handle(), &identity.name, min));
        crate::log::set_mismatch_logger(&logger);
        tracing::info!(
            "{} on domain {domain}, service mapping {mapping:?}",
            identity.fully_qualified_name()
        );
        Ok((
            RosNode {
                node,
                context,
                identity,
                mapping,
                args,
                params,
                logger,
            },
            rest,
        ))
    }

    /// The absolute, remapped name for `name` (relative names resolve in the node's namespace).
    pub fn name(&self, name: &str) -> Result<Name, NodeError> {
        let full = self.args.remap(&self.identity, name);
        Name::parse(&full).map_err(|e| NodeError::Ros(format!("bad name {full:?}: {e:?}")))
    }

    /// Effective value of a declared parameter.
    pub fn param(&self, name: &str) -> Option<&ParameterValue> {
        self.params.get(name)
    }

    /// A double (or integer) parameter.
    pub fn param_f64(&self, name: &str) -> Option<f64> {
        match self.params.get(name)? {
            ParameterValue::Double(d) => Some(*d),
            ParameterValue::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// An integer parameter.
    pub fn param_i64(&self, name: &str) -> Option<i64> {
        match self.params.get(name)? {
            ParameterValue::Integer(i) => Some(*i),
            _ => None,
        }
    }

    /// A string parameter.
    pub fn param_str(&self, name: &str) -> Option<&str> {
        match self.params.get(name)? {
            ParameterValue::String(s) => Some(s),
            _ => None,
        }
    }

    /// A boolean parameter.
    pub fn param_bool(&self, name: &str) -> Option<bool> {
        match self.params.get(name)? {
            ParameterValue::Boolean(b) => Some(*b),
            _ => None,
        }
    }

    /// A publisher on `name` (remapped) with `qos`.
    pub fn publisher<T: Message + Serialize>(
        &mut self,
        name: &str,
        pkg: &str,
        ty: &str,
        qos: &QosProfile,
    ) -> Result<Publisher<T>, NodeError> {
        let n = self.name(name)?;
        let topic = self
            .node
            .create_topic(&n, MessageTypeName::new(pkg, ty), qos)
            .map_err(ros_err)?;
        self.node.create_publisher(&topic, None).map_err(ros_err)
    }

    /// A subscription on `name` (remapped) with `qos`.
    pub fn subscription<T: Message + DeserializeOwned + 'static>(
        &mut self,
        name: &str,
        pkg: &str,
        ty: &str,
        qos: &QosProfile,
    ) -> Result<Subscription<T>, NodeError> {
        let n = self.name(name)?;
        let topic = self
            .node
            .create_topic(&n, MessageTypeName::new(pkg, ty), qos)
            .map_err(ros_err)?;
        self.node.create_subscription(&topic, None).map_err(ros_err)
    }

    /// A service server with the node's mapping and service QoS, plus its bad-request log.
    pub fn server<Req: Message + Clone + 'static, Resp: Message + 'static>(
        &mut self,
        name: &str,
        pkg: &str,
        srv: &str,
    ) -> Result<(Server<Req, Resp>, BadRequestLog, String), NodeError> {
        let n = self.name(name)?;
        let full = self.args.remap(&self.identity, name);
        let s = self
            .node
            .create_server::<Req, Resp>(
                self.mapping,
                &n,
                &ServiceTypeName::new(pkg, srv),
                qos::services(),
                qos::services(),
            )
            .map_err(ros_err)?;
        let log = BadRequestLog::new(&full, self.mapping, self.context.domain_participant());
        Ok((s, log, full))
    }

    /// A service client with the node's mapping and service QoS.
    pub fn client<Req: Message + Clone + 'static, Resp: Message + 'static>(
        &mut self,
        name: &str,
        pkg: &str,
        srv: &str,
    ) -> Result<Client<Req, Resp>, NodeError> {
        let n = self.name(name)?;
        self.node
            .create_client::<Req, Resp>(
                self.mapping,
                &n,
                &ServiceTypeName::new(pkg, srv),
                qos::services(),
                qos::services(),
            )
            .map_err(ros_err)
    }

    /// Starts the node's Spinner on the current tokio runtime (parameter services, graph events,
    /// `wait_for_service`).
    pub fn spawn_spinner(&mut self) -> Result<tokio::task::JoinHandle<()>, NodeError> {
        let spinner = self.node.spinner().map_err(ros_err)?;
        Ok(tokio::spawn(async move {
            if let Err(e) = spinner.spin().await {
                tracing::warn!("spinner stopped: {e:?}");
            }
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_running_node_refuses_new_parameter_values() {
        let startup: BTreeMap<String, ParameterValue> = [
            ("episode_s".to_string(), ParameterValue::Double(2.0)),
            (
                "store".to_string(),
                ParameterValue::String("vsr-store".into()),
            ),
            ("live".to_string(), ParameterValue::Boolean(true)),
        ]
        .into_iter()
        .collect();
        assert_eq!(
            read_at_startup(&startup, "episode_s", &ParameterValue::Double(2.0)),
            Ok(())
        );
        let e = read_at_startup(&startup, "episode_s", &ParameterValue::Double(5.0))
            .expect_err("a new value is refused");
        assert!(e.contains("read at start-up"), "{e}");
        assert!(
            e.ends_with("restart the node with --ros-args -p episode_s:=5.0"),
            "{e}"
        );
        let e = read_at_startup(
            &startup,
            "store",
            &ParameterValue::String("/tmp/my store".into()),
        )
        .expect_err("refused");
        assert!(e.ends_with("-p store:='/tmp/my store'"), "{e}");
        let e = read_at_startup(&startup, "live", &ParameterValue::Boolean(false))
            .expect_err("refused");
        assert!(e.ends_with("-p live:=false"), "{e}");
        assert_eq!(yaml_value(&ParameterValue::String("1.5".into())), "'1.5'");
        assert_eq!(
            yaml_value(&ParameterValue::DoubleArray(vec![0.5, 1.0])),
            "[0.5, 1.0]"
        );
        assert_eq!(yaml_value(&ParameterValue::Integer(3)), "3");
    }
}
