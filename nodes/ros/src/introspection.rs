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
//! Wiring: [`for_service`] returns the event writer of one service and side, creating it on
//! first use (its DDS type is derived from the service's own request topic on the participant,
//! so no type names are needed) and registering it process-wide; [`get`] looks a registered one
//! up by service name. The service loop and the call helper need one lookup each and a call per
//! event. Introspection is on unless
//! `VSR_SERVICE_INTROSPECTION` is `off`/`0`/`false` ([`enabled_from_env`]).

use std::collections::HashMap;
use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use ros2_client::dds::rustdds::{
    self,
    bytes::Bytes,
    no_key,
    policy::{Durability, History, Reliability},
    CDRSerializerAdapter, DataWriterStatus, DomainParticipant, QosPolicyBuilder,
    RepresentationIdentifier, StatusEvented, TopicDescription, TopicKind,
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

/// `pkg/srv/Srv_Event`, borrowing its payload: the info plus the request or the response
/// (sequences of at most one).
#[derive(Debug, Serialize)]
pub struct EventRef<'a, Req, Resp> {
    /// Kind, stamp, client, call.
    pub info: EventInfo,
    /// The request (request events).
    pub request: &'a [Req],
    /// The response (response events).
    pub response: &'a [Resp],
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

/// An already serialized CDR body (the writer adds the CDR_LE encapsulation header).
pub struct Body(Bytes);

/// Writes [`Body`] verbatim.
pub struct BodyAdapter;

impl no_key::SerializerAdapter<Body> for BodyAdapter {
    type Error = std::convert::Infallible;

    fn output_encoding() -> RepresentationIdentifier {
        RepresentationIdentifier::CDR_LE
    }

    fn to_bytes(value: &Body) -> Result<Bytes, Self::Error> {
        Ok(value.0.clone())
    }
}

/// The event writer of one service (one side). Not generic: each event is serialized as it is
/// published, so requests and responses are borrowed, never cloned.
pub struct Introspection {
    writer: no_key::DataWriter<Body, BodyAdapter>,
    service: String,
    role: Role,
    /// Readers matched to `writer`, from its publication-matched status events.
    matched: AtomicI32,
}

/// The DDS type name of a service's events: `pkg::srv::dds_::Srv_Event_`.
pub fn event_dds_type(pkg: &str, srv: &str) -> String {
    format!("{pkg}::srv::dds_::{srv}_Event_")
}

/// The ROS topic of a service's events: `<service>/_service_event`.
pub fn event_topic(service: &str) -> String {
    format!("{}{EVENT_TOPIC_SUFFIX}", service.trim_end_matches('/'))
}

/// `pkg::srv::dds_::Srv_Request_` → `pkg::srv::dds_::Srv_Event_`.
pub fn event_type_of_request(request_dds_type: &str) -> Option<String> {
    request_dds_type
        .strip_suffix("_Request_")
        .filter(|p| p.contains("::srv::dds_::"))
        .map(|p| format!("{p}_Event_"))
}

impl Introspection {
    /// An event writer for `service` (absolute ROS name) with DDS type `event_dds_type`.
    pub fn new(
        participant: &DomainParticipant,
        service: &str,
        event_dds_type: &str,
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
                event_dds_type.to_string(),
                &qos,
                TopicKind::NoKey,
            )
            .map_err(|e| err(&e))?;
        let publisher = participant.create_publisher(&qos).map_err(|e| err(&e))?;
        let writer = publisher
            .create_datawriter_no_key::<Body, BodyAdapter>(&topic, None)
            .map_err(|e| err(&e))?;
        Ok(Introspection {
            writer,
            service: service.to_string(),
            role,
            matched: AtomicI32::new(0),
        })
    }

    /// Readers of the event topic matched to this writer so far.
    pub fn matched_readers(&self) -> i32 {
        while let Some(st) = self.writer.try_recv_status() {
            if let DataWriterStatus::PublicationMatched { current, .. } = st {
                self.matched.store(current.count(), Ordering::Relaxed);
            }
        }
        self.matched.load(Ordering::Relaxed)
    }

    /// Waits at most `max` for the matched readers to acknowledge every event written (before a
    /// short-lived process exits). Returns whether they did.
    pub fn flush(&self, max: std::time::Duration) -> bool {
        self.writer.wait_for_acknowledgments(max).unwrap_or(false)
    }

    /// The service this reports for.
    pub fn service(&self) -> &str {
        &self.service
    }

    /// Which side this reports for.
    pub fn role(&self) -> Role {
        self.role
    }

    /// Publishes one event now; failures are logged, never returned (introspection must not
    /// break a call).
    pub fn publish<Req: Serialize, Resp: Serialize>(
        &self,
        event_type: u8,
        id: &RmwRequestId,
        request: Option<&Req>,
        response: Option<&Resp>,
    ) {
        let event = EventRef {
            info: EventInfo {
                event_type,
                stamp: Stamp::now(),
                client_gid: id.writer_gid.to_bytes16(),
                sequence_number: id.sequence_number,
            },
            request: request.map(std::slice::from_ref).unwrap_or_default(),
            response: response.map(std::slice::from_ref).unwrap_or_default(),
        };
        let body =
            match <CDRSerializerAdapter<EventRef<'_, Req, Resp>> as no_key::SerializerAdapter<
                EventRef<'_, Req, Resp>,
            >>::to_bytes(&event)
            {
                Ok(b) => b,
                Err(e) => {
                    tracing::debug!("{}: cannot serialize service event: {e}", self.service);
                    return;
                }
            };
        if self
            .writer
            .write(Body(body), Some(rustdds::Timestamp::now()))
            .is_err()
        {
            tracing::debug!(
                "{}: cannot publish service event {event_type}",
                self.service
            );
        }
    }

    /// Server side: the request `id` arrived.
    pub fn request_received<Req: Serialize>(&self, id: &RmwRequestId, request: &Req) {
        self.publish::<Req, ()>(REQUEST_RECEIVED, id, Some(request), None);
    }

    /// Server side: the response to `id` is being sent.
    pub fn response_sent<Resp: Serialize>(&self, id: &RmwRequestId, response: &Resp) {
        self.publish::<(), Resp>(RESPONSE_SENT, id, None, Some(response));
    }

    /// Client side: the request `id` was sent.
    pub fn request_sent<Req: Serialize>(&self, id: &RmwRequestId, request: &Req) {
        self.publish::<Req, ()>(REQUEST_SENT, id, Some(request), None);
    }

    /// Client side: the response to `id` arrived.
    pub fn response_received<Resp: Serialize>(&self, id: &RmwRequestId, response: &Resp) {
        self.publish::<(), Resp>(RESPONSE_RECEIVED, id, None, Some(response));
    }
}

type Registry = Mutex<HashMap<(String, Role), Arc<Introspection>>>;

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

fn register(
    participant: &DomainParticipant,
    service: &str,
    event_type: &str,
    role: Role,
) -> Result<Arc<Introspection>, IntrospectionError> {
    let mut reg = registry().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(i) = reg.get(&(service.to_string(), role)) {
        return Ok(Arc::clone(i));
    }
    let i = Arc::new(Introspection::new(participant, service, event_type, role)?);
    reg.insert((service.to_string(), role), Arc::clone(&i));
    Ok(i)
}

/// Creates (once) and registers the event writer of `service` (type `pkg/srv/srv`) for `role`;
/// `None` when introspection is off ([`enabled_from_env`]).
pub fn enable(
    participant: &DomainParticipant,
    service: &str,
    pkg: &str,
    srv: &str,
    role: Role,
) -> Result<Option<Arc<Introspection>>, IntrospectionError> {
    if !enabled_from_env() {
        return Ok(None);
    }
    register(participant, service, &event_dds_type(pkg, srv), role).map(Some)
}

/// The event writer of `service` for `role`: the registered one, or a new one whose type is
/// derived from the service's request topic `rq<service>Request` on this participant (a server
/// or client of the service must exist). `None` when off or when the type cannot be found.
pub fn for_service(
    participant: &DomainParticipant,
    service: &str,
    role: Role,
) -> Option<Arc<Introspection>> {
    if !enabled_from_env() {
        return None;
    }
    if let Some(i) = get(service, role) {
        return Some(i);
    }
    let topic = participant
        .find_topic(&format!("rq{service}Request"), std::time::Duration::ZERO)
        .ok()
        .flatten()?;
    let Some(event_type) = event_type_of_request(topic.get_type().name()) else {
        tracing::debug!(
            "{service}: request type {} is not a ROS service type",
            topic.get_type().name()
        );
        return None;
    };
    match register(participant, service, &event_type, role) {
        Ok(i) => Some(i),
        Err(e) => {
            tracing::warn!("{e}");
            None
        }
    }
}

/// [`Introspection::flush`] of every registered event writer, at most `max` each.
pub fn flush_all(max: std::time::Duration) {
    let all: Vec<Arc<Introspection>> = registry()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .values()
        .cloned()
        .collect();
    for i in all {
        i.flush(max);
    }
}

/// The registered event writer of `service` for `role`.
pub fn get(service: &str, role: Role) -> Option<Arc<Introspection>> {
    registry()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .get(&(service.to_string(), role))
        .cloned()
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
        assert_eq!(
            event_type_of_request("vsr_msgs::srv::dds_::GetGait_Request_").as_deref(),
            Some("vsr_msgs::srv::dds_::GetGait_Event_")
        );
        assert_eq!(event_type_of_request("vsr_msgs::msg::dds_::Gait_"), None);
    }

    #[test]
    fn event_layout_is_service_msgs() {
        // ServiceEventInfo: u8 @0, Time @4, char[16] @12, i64 @32 (aligned); then the two
        // sequences: request of 1 u32 (len @40, value @44), response empty (len @48).
        let ev = EventRef::<u32, u64> {
            info: EventInfo {
                event_type: REQUEST_RECEIVED,
                stamp: Stamp { sec: 1, nanosec: 2 },
                client_gid: [7; 16],
                sequence_number: 9,
            },
            request: &[5],
            response: &[],
        };
        let b = <CDRSerializerAdapter<EventRef<'_, u32, u64>> as no_key::SerializerAdapter<
            EventRef<'_, u32, u64>,
        >>::to_bytes(&ev)
        .expect("cdr");
        assert_eq!(b.len(), 52);
        assert_eq!(b[0], 1);
        assert_eq!(&b[4..8], &1i32.to_le_bytes());
        assert_eq!(&b[12..28], &[7; 16]);
        assert_eq!(&b[32..40], &9i64.to_le_bytes());
        assert_eq!(&b[40..44], &1u32.to_le_bytes());
        assert_eq!(&b[44..48], &5u32.to_le_bytes());
        assert_eq!(&b[48..52], &0u32.to_le_bytes());
    }
}
