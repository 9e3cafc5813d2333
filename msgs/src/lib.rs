//! `vsr_msgs`: the ROS 2 interfaces of the vsr suite, as Rust types.
//!
//! This directory is two things at once:
//! * the ROS 2 interface package `vsr_msgs` (`package.xml`, `CMakeLists.txt`, `msg/*.msg`,
//!   `srv/*.srv`) that a ROS user builds with colcon, and
//! * this crate, whose structs match those files field for field, in order, with the same
//!   primitive widths — CDR carries no field names (ROS-NOTES §1 "Types", pitfall 8).
//!
//! The `.msg`/`.srv` files are the single source of truth: they are embedded with
//! `include_str!`, and [`RosInterface::definition`] builds the rosbag2 `ros2msg` schema text
//! from them (ROS-NOTES §3). A test compares the CDR bytes of every type with rosbags'
//! independent serializer built from the same files.
//!
//! Standard ROS types that the suite publishes (`std_msgs/Header`, `geometry_msgs/Point`,
//! `visualization_msgs/MarkerArray`, `rosgraph_msgs/Clock`, `service_msgs/ServiceEventInfo`, …)
//! live in modules named after their ROS packages ([`std_msgs`], [`geometry_msgs`], …).
//! `visualization_msgs/Marker` has the Humble/Jazzy layout (see [`visualization_msgs`]).
//!
//! Every message implements [`ros2_client::Message`] and [`RosInterface`]; every service has a
//! `…Request`/`…Response` pair and a marker type implementing [`RosService`].

#![warn(missing_docs)]

pub mod cdr;
mod definition;
pub mod msg;
pub mod srv;
mod std_types;

pub use definition::{all_types, definition_of, source_text, DefinitionError};
pub use msg::*;
pub use srv::*;
pub use std_types::{
    builtin_interfaces, geometry_msgs, rosgraph_msgs, sensor_msgs, service_msgs, std_msgs,
    visualization_msgs,
};

/// The ROS package name of this crate's own interfaces.
pub const PACKAGE: &str = "vsr_msgs";

/// A ROS 2 message type (or one half of a service) whose Rust struct matches its `.msg` file.
///
/// `TYPE` is the fully qualified ROS name (`vsr_msgs/msg/Gait`, `vsr_msgs/srv/GetGait_Request`),
/// the form used in rosbag2 schemas and `metadata.yaml`.
pub trait RosInterface:
    ros2_client::Message + Clone + std::fmt::Debug + PartialEq + Default + 'static
{
    /// Fully qualified ROS type name, `pkg/msg/Type` or `pkg/srv/Srv_Request|_Response|_Event`.
    const TYPE: &'static str;

    /// The DDS type name rmw uses on the wire: `pkg::msg::dds_::Type_` (ROS-NOTES §1 "Types").
    fn dds_type_name() -> String {
        dds_type_name(Self::TYPE)
    }

    /// The rosbag2 `ros2msg` schema text: the type's own definition followed by each dependency
    /// once, depth-first, each as `"\n" + "="*80 + "\nMSG: pkg/Type\n" + text` (ROS-NOTES §3).
    fn definition() -> String {
        // Every TYPE of this crate is in the registry and all its dependencies resolve; the
        // `every_definition_resolves` unit test checks that, so this cannot fail at run time.
        definition_of(Self::TYPE).unwrap_or_else(|e| panic!("vsr_msgs registry: {e}"))
    }

    /// The ros2-client type name for creating topics (messages only; for service halves use
    /// [`RosService::service_type_name`]).
    fn message_type_name() -> ros2_client::MessageTypeName {
        let (pkg, _, name) = split_type(Self::TYPE);
        ros2_client::MessageTypeName::new(pkg, name)
    }
}

/// A ROS 2 service type: its request and response halves and its names.
///
/// ros2-client has no service trait of its own (its `create_server::<Req, Resp>` takes the two
/// message types and a [`ros2_client::ServiceTypeName`]); this ties them together.
pub trait RosService: 'static {
    /// The request message (`pkg/srv/Srv_Request`).
    type Request: RosInterface;
    /// The response message (`pkg/srv/Srv_Response`).
    type Response: RosInterface;
    /// Fully qualified ROS service type, `pkg/srv/Srv`.
    const TYPE: &'static str;

    /// The ros2-client service type name (it derives `pkg::srv::dds_::Srv_Request_` and
    /// `Srv_Response_` from it).
    fn service_type_name() -> ros2_client::ServiceTypeName {
        let (pkg, _, name) = split_type(Self::TYPE);
        ros2_client::ServiceTypeName::new(pkg, name)
    }

    /// The type of the service's introspection events, `pkg/srv/Srv_Event`, recorded by
    /// rosbag2 (Jazzy) on `<service>/_service_event` (ROS-NOTES §3).
    fn event_type() -> String {
        format!("{}_Event", Self::TYPE)
    }

    /// The full `ros2msg` definition of `Srv_Event` (`service_msgs/ServiceEventInfo info`,
    /// `Srv_Request[<=1] request`, `Srv_Response[<=1] response` and their dependencies): the
    /// schema ROS-NOTES §3 prescribes for `_service_event` channels.
    fn event_definition() -> String {
        definition_of(&Self::event_type()).unwrap_or_else(|e| panic!("vsr_msgs registry: {e}"))
    }
}

/// One service introspection event (`pkg/srv/Srv_Event`, Jazzy's `service_msgs`
/// convention): the `info`, and the request or the response (a sequence of at most one).
#[derive(Clone, Debug, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ServiceEvent<Req, Resp> {
    /// Which of the four events this is, when, and which client/call it belongs to.
    pub info: service_msgs::ServiceEventInfo,
    /// The request (present in REQUEST_SENT / REQUEST_RECEIVED events).
    pub request: Vec<Req>,
    /// The response (present in RESPONSE_SENT / RESPONSE_RECEIVED events).
    pub response: Vec<Resp>,
}

impl<Req, Resp> ros2_client::Message for ServiceEvent<Req, Resp>
where
    Req: serde::Serialize + serde::de::DeserializeOwned,
    Resp: serde::Serialize + serde::de::DeserializeOwned,
{
}

/// `pkg/kind/Name` → `pkg::kind::dds_::Name_`.
pub fn dds_type_name(ros_type: &str) -> String {
    let (pkg, kind, name) = split_type(ros_type);
    format!("{pkg}::{kind}::dds_::{name}_")
}

/// Splits `pkg/kind/Name` (or `pkg/Name`, kind defaulting to `msg`).
fn split_type(ros_type: &str) -> (&str, &str, &str) {
    let mut parts = ros_type.splitn(3, '/');
    match (parts.next(), parts.next(), parts.next()) {
        (Some(p), Some(k), Some(n)) => (p, k, n),
        (Some(p), Some(n), None) => (p, "msg", n),
        _ => ("", "msg", ros_type),
    }
}

/// Implements [`ros2_client::Message`] and [`RosInterface`] for a struct.
macro_rules! ros_interface {
    ($t:ty, $name:expr) => {
        impl ros2_client::Message for $t {}
        impl $crate::RosInterface for $t {
            const TYPE: &'static str = $name;
        }
    };
}
pub(crate) use ros_interface;

/// Declares the marker type of a service and implements [`RosService`] for it.
macro_rules! ros_service {
    ($(#[$doc:meta])* $srv:ident, $req:ty, $resp:ty, $name:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
        pub struct $srv;
        impl $crate::RosService for $srv {
            type Request = $req;
            type Response = $resp;
            const TYPE: &'static str = $name;
        }
        $crate::ros_interface!($req, concat!($name, "_Request"));
        $crate::ros_interface!($resp, concat!($name, "_Response"));
    };
}
pub(crate) use ros_service;
