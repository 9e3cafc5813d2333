//! ROS 2 (Iron/Jazzy) service introspection, which ros2-client lacks (ROS-NOTES §3).
//!
//! For a service `/a/b` of type `pkg/srv/Srv`, an [`Introspection`] publishes
//! `pkg/srv/Srv_Event` messages on `/a/b/_service_event` (DDS `rt/a/b/_service_event`, type
//! `pkg::srv::dds_::Srv_Event_`, reliable, volatile, keep-last 10): a server reports
//! `REQUEST_RECEIVED` and `RESPONSE_SENT`, a client `REQUEST_SENT` and `RESPONSE_RECEIVED`.
//! Each event carries `service_msgs/ServiceEventInfo` (kind, stamp, the client's 16-byte gid, the
//! call's sequence number) and the request or the response as a sequence of at most one, as
//! rclcpp does with `RCL_SERVICE_INTROSPECTION_CONTENTS`. `ros2 bag record --all-services` and
//! the suite's recorder record these topics.
//!
//! Wiring: [`enable`] creates the event writer for one service and side and registers it
//! process-wide; the service loop and the call helper look it up with [`get`] by service name,
//! so neither needs a new parameter. Introspection is on unless
//! `VSR_SERVICE_INTROSPECTION` is `off`/`0`/`false` ([`enabled_from_env`]).

use std::any::Any;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use ros2_client::dds::rustdds::{
    self,
    no_key::DataWriterCdr,
    policy::{Durability, History, Reliability},
    DomainParticipant, QosPolicyBuilder, TopicKind,
};
use ros2_client::request_id::RmwRequestId;
use serde::{Deserialize, Serialize};

/// `service_msgs/msg/ServiceEventInfo.event_type`: the client sent the request.
pub const REQUEST_SENT: u8 = 0;
/// The server received the request.
pub const REQUEST_RECEIVED: u8 = 1;
/// The server sent the response.
pub const RESPONSE_SENT: u8 = 2;
/// The client received the response.
pub const RESPONSE_RECEIVED: u8 = 3;

/// Suffix of the event topic of a service.
pub const EVENT_TOPIC_SUFFIX: &str = "/_service_event";

/// Which end of a service an [`Introspection`] reports for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Role {
    /// A server: `REQUEST_RECEIVED`, `RESPONSE_SENT`.
    Server,
    /// A client: `REQUEST_SENT`, `RESPONSE_RECEIVED`.
    Client,
}

/// `builtin_interfaces/Time`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Stamp {
    /// Seconds since the epoch.
    pub sec: i32,
    /// Nanoseconds in the second.
    pub nanosec: u32,
}

impl Stamp {
    /// Now (system clock).
    pub fn now() -> Stamp {
        let d = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        Stamp {
            sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX),
            nanosec: d.subsec_nanos(),
        }
    }
}

/// `service_msgs/msg/ServiceEventInfo` (field for field; CDR has no names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EventInfo {
    /// One of [`REQUEST_SENT`] … [`RESPONSE_RECEIVED`].
    pub event_type: u8,
    /// When it happened.
    pub stamp: Stamp,
    /// Gid of the client of the call (`char[16]`).
    pub client_gid: [u8; 16],
    /// The client's sequence number of the call.
    pub sequence_number: i64,
}

/// `pkg/srv/Srv_Event`: the info plus the request or the response (sequences of at most one).
#[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Event<Req, Resp> {
    /// Kind, stamp, client, call.
    pub info: EventInfo,
    /// The request (request events).
    pub request: Vec<Req>,
    /// The response (response events).
    pub response: Vec<Resp>,
}

/// Why introspection could not be set up.
#[derive(Debug, thiserror::Error)]
#[error("service introspection for {service}: {reason}")]
pub struct IntrospectionError {
    /// The service.
    pub service: String,
    /// What failed.
    pub reason: String,
}

/// The event writer of one service (one side).
pub struct Introspection<Req, Resp> {
    writer: DataWriterCdr<Event<Req, Resp>>,
    service: String,
    role: Role,
}

/// The DDS type name of a service's events: `pkg::srv::dds_::Srv_Event_`.
pub fn event_dds_type(pkg: &str, srv: &str) -> String {
    format!("{pkg}::srv::dds_::{srv}_Event_")
}

/// The ROS topic of a service's events: `<service>/_service_event`.
pub fn event_topic(service: &str) -> String {
    format!("{}{EVENT_TOPIC_SUFFIX}", service.trim_end_matches('/'))
}

impl<Req, Resp> Introspection<Req, Resp>
where
    Req: Serialize + Clone,
    Resp: Serialize + Clone,
{
    /// An event writer for `service` (absolute ROS name) of type `pkg/srv/srv` on `participant`.
    pub fn new(
        participant: &DomainParticipant,
        service: &str,
        pkg: &str,
        srv: &str,
        role: Role,
    ) -> Result<Self, IntrospectionError> {
        let err = |e: &dyn std::fmt::Debug| IntrospectionError {
            service: service.to_string(),
            reason: format!("{e:?}"),
        };
        let qos = QosPolicyBuilder::new()
            .reliability(Reliability::Reliable {
                max_blocking_time: rustdds::Duration::from_millis(100),
            })
            .durability(Durability::Volatile)
            .history(History::KeepLast { depth: 10 })
            .build();
        let topic = participant
            .create_topic(
                format!("rt{}", event_topic(service)),
                event_dds_type(pkg, srv),
                &qos,
                TopicKind::NoKey,
            )
            .map_err(|e| err(&e))?;
        let publisher = participant.create_publisher(&qos).map_err(|e| err(&e))?;
        let writer = publisher
            .create_datawriter_no_key_cdr::<Event<Req, Resp>>(&topic, None)
            .map_err(|e| err(&e))?;
        Ok(Introspection {
            writer,
            service: service.to_string(),
            role,
        })
    }

    /// The service this reports for.
    pub fn service(&self) -> &str {
        &self.service
    }

    /// Publishes one event now; failures are logged, never returned (introspection must not
    /// break a call).
    pub fn publish(
        &self,
        event_type: u8,
        id: &RmwRequestId,
        request: Option<&Req>,
        response: Option<&Resp>,
    ) {
        let event = Event {
            info: EventInfo {
                event_type,
                stamp: Stamp::now(),
                client_gid: id.writer_gid.to_bytes16(),
                sequence_number: id.sequence_number,
            },
            request: request.into_iter().cloned().collect(),
            response: response.into_iter().cloned().collect(),
        };
        if let Err(e) = self.writer.write(event, Some(rustdds::Timestamp::now())) {
            tracing::debug!(
                "{}: cannot publish service event {event_type}: {e:?}",
                self.service
            );
        }
    }

    /// Server side: the request `id` arrived.
    pub fn request_received(&self, id: &RmwRequestId, request: &Req) {
        debug_assert_eq!(self.role, Role::Server);
        self.publish(REQUEST_RECEIVED, id, Some(request), None);
    }

    /// Server side: the response to `id` is being sent.
    pub fn response_sent(&self, id: &RmwRequestId, response: &Resp) {
        debug_assert_eq!(self.role, Role::Server);
        self.publish(RESPONSE_SENT, id, None, Some(response));
    }

    /// Client side: the request `id` was sent.
    pub fn request_sent(&self, id: &RmwRequestId, request: &Req) {
        debug_assert_eq!(self.role, Role::Client);
        self.publish(REQUEST_SENT, id, Some(request), None);
    }

    /// Client side: the response to `id` arrived.
    pub fn response_received(&self, id: &RmwRequestId, response: &Resp) {
        debug_assert_eq!(self.role, Role::Client);
        self.publish(RESPONSE_RECEIVED, id, None, Some(response));
    }
}

type Registry = Mutex<HashMap<(String, Role), Arc<dyn Any + Send + Sync>>>;

fn registry() -> &'static Registry {
    static REGISTRY: OnceLock<Registry> = OnceLock::new();
    REGISTRY.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Whether the suite publishes service events: yes unless `VSR_SERVICE_INTROSPECTION` is
/// `off`, `0`, `false` or `no`.
pub fn enabled_from_env() -> bool {
    match std::env::var("VSR_SERVICE_INTROSPECTION") {
        Ok(v) => !matches!(
            v.trim().to_ascii_lowercase().as_str(),
            "off" | "0" | "false" | "no"
        ),
        Err(_) => true,
    }
}

/// Creates (once) and registers the event writer of `service` (type `pkg/srv/srv`) for `role`;
/// returns it, or `None` when introspection is off ([`enabled_from_env`]).
pub fn enable<Req, Resp>(
    participant: &DomainParticipant,
    service: &str,
    pkg: &str,
    srv: &str,
    role: Role,
) -> Result<Option<Arc<Introspection<Req, Resp>>>, IntrospectionError>
where
    Req: Serialize + Clone + Send + Sync + 'static,
    Resp: Serialize + Clone + Send + Sync + 'static,
{
    if !enabled_from_env() {
        return Ok(None);
    }
    if let Some(i) = get::<Req, Resp>(service, role) {
        return Ok(Some(i));
    }
    let i = Arc::new(Introspection::<Req, Resp>::new(
        participant,
        service,
        pkg,
        srv,
        role,
    )?);
    registry()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert((service.to_string(), role), i.clone());
    Ok(Some(i))
}

/// The registered event writer of `service` for `role`, if [`enable`] was called with these
/// request and response types.
pub fn get<Req, Resp>(service: &str, role: Role) -> Option<Arc<Introspection<Req, Resp>>>
where
    Req: Send + Sync + 'static,
    Resp: Send + Sync + 'static,
{
    let any = registry()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(&(service.to_string(), role))
        .cloned()?;
    any.downcast::<Introspection<Req, Resp>>().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        assert_eq!(
            event_dds_type("vsr_msgs", "Evaluate"),
            "vsr_msgs::srv::dds_::Evaluate_Event_"
        );
        assert_eq!(
            event_topic("/vsr/sim_0/evaluate"),
            "/vsr/sim_0/evaluate/_service_event"
        );
    }
}
