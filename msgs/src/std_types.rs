//! The standard ROS 2 types the suite uses, laid out as in Jazzy (definitions in `deps/`).

/// `builtin_interfaces`: time stamps and durations on the wire.
pub mod builtin_interfaces {
    use serde::{Deserialize, Serialize};

    /// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the Unix epoch (or since
    /// the start of sim time).
    #[derive(
        Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
    )]
    pub struct Time {
        /// Whole seconds.
        pub sec: i32,
        /// Nanoseconds within the second, 0..1e9.
        pub nanosec: u32,
    }
    crate::ros_interface!(Time, "builtin_interfaces/msg/Time");

    impl Time {
        /// From nanoseconds (saturating at the `i32` seconds range, like rclcpp).
        pub fn from_nanos(nanos: i64) -> Self {
            let sec = nanos.div_euclid(1_000_000_000);
            let nanosec = nanos.rem_euclid(1_000_000_000) as u32;
            match i32::try_from(sec) {
                Ok(sec) => Time { sec, nanosec },
                Err(_) if sec < 0 => Time {
                    sec: i32::MIN,
                    nanosec: 0,
                },
                Err(_) => Time {
                    sec: i32::MAX,
                    nanosec: 999_999_999,
                },
            }
        }
        /// Nanoseconds since the epoch.
        pub fn to_nanos(&self) -> i64 {
            i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
        }
        /// The current wall-clock time.
        pub fn now() -> Self {
            let d = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap_or_default();
            Self::from_nanos(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
        }
        /// Seconds as a float.
        pub fn as_secs_f64(&self) -> f64 {
            f64::from(self.sec) + f64::from(self.nanosec) * 1e-9
        }
    }

    impl From<ros2_client::builtin_interfaces::Time> for Time {
        fn from(t: ros2_client::builtin_interfaces::Time) -> Self {
            Self::from_nanos(t.to_nanos())
        }
    }
    impl From<Time> for ros2_client::builtin_interfaces::Time {
        fn from(t: Time) -> Self {
            ros2_client::builtin_interfaces::Time::from_nanos(t.to_nanos())
        }
    }

    /// `builtin_interfaces/msg/Duration`.
    #[derive(
        Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize,
    )]
    pub struct Duration {
        /// Whole seconds.
        pub sec: i32,
        /// Nanoseconds within the second, 0..1e9.
        pub nanosec: u32,
    }
    crate::ros_interface!(Duration, "builtin_interfaces/msg/Duration");

    impl Duration {
        /// From nanoseconds (saturating).
        pub fn from_nanos(nanos: i64) -> Self {
            let t = Time::from_nanos(nanos);
            Duration {
                sec: t.sec,
                nanosec: t.nanosec,
            }
        }
        /// Total nanoseconds.
        pub fn to_nanos(&self) -> i64 {
            i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
        }
    }

    impl From<std::time::Duration> for Duration {
        fn from(d: std::time::Duration) -> Self {
            Self::from_nanos(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
        }
    }
    impl From<ros2_client::builtin_interfaces::Duration> for Duration {
        fn from(d: ros2_client::builtin_interfaces::Duration) -> Self {
            Self::from_nanos(d.to_nanos())
        }
    }
    impl From<Duration> for ros2_client::builtin_interfaces::Duration {
        fn from(d: Duration) -> Self {
            ros2_client::builtin_interfaces::Duration::from_nanos(d.to_nanos())
        }
    }
}

/// `std_msgs`.
pub mod std_msgs {
    use super::builtin_interfaces::Time;
    use serde::{Deserialize, Serialize};

    /// `std_msgs/msg/Header`: stamp and coordinate frame of stamped data.
    #[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct Header {
        /// Acquisition time (sim time when `use_sim_time`).
        pub stamp: Time,
        /// Coordinate frame (TF) the data is in.
        pub frame_id: String,
    }
    crate::ros_interface!(Header, "std_msgs/msg/Header");

    /// `std_msgs/msg/ColorRGBA`, components in 0..1.
    #[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct ColorRGBA {
        /// Red.
        pub r: f32,
        /// Green.
        pub g: f32,
        /// Blue.
        pub b: f32,
        /// Alpha (opacity).
        pub a: f32,
    }
    crate::ros_interface!(ColorRGBA, "std_msgs/msg/ColorRGBA");
}

/// `geometry_msgs`.
pub mod geometry_msgs {
    use serde::{Deserialize, Serialize};

    /// `geometry_msgs/msg/Point`, metres.
    #[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct Point {
        /// x.
        pub x: f64,
        /// y.
        pub y: f64,
        /// z.
        pub z: f64,
    }
    crate::ros_interface!(Point, "geometry_msgs/msg/Point");

    /// `geometry_msgs/msg/Vector3`.
    #[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct Vector3 {
        /// x.
        pub x: f64,
        /// y.
        pub y: f64,
        /// z.
        pub z: f64,
    }
    crate::ros_interface!(Vector3, "geometry_msgs/msg/Vector3");

    /// `geometry_msgs/msg/Quaternion`; the default is the identity (w = 1), as in the `.msg`.
    #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
    pub struct Quaternion {
        /// x.
        pub x: f64,
        /// y.
        pub y: f64,
        /// z.
        pub z: f64,
        /// w.
        pub w: f64,
    }
    crate::ros_interface!(Quaternion, "geometry_msgs/msg/Quaternion");

    impl Default for Quaternion {
        fn default() -> Self {
            Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }
        }
    }

    impl Quaternion {
        /// Rotation by `yaw` radians about +z.
        pub fn from_yaw(yaw: f64) -> Self {
            Quaternion {
                x: 0.0,
                y: 0.0,
                z: (yaw / 2.0).sin(),
                w: (yaw / 2.0).cos(),
            }
        }
    }

    /// `geometry_msgs/msg/Pose`.
    #[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct Pose {
        /// Position, metres.
        pub position: Point,
        /// Orientation.
        pub orientation: Quaternion,
    }
    crate::ros_interface!(Pose, "geometry_msgs/msg/Pose");
}

/// `sensor_msgs` (only what `Marker` needs).
pub mod sensor_msgs {
    use super::std_msgs::Header;
    use serde::{Deserialize, Serialize};

    /// `sensor_msgs/msg/CompressedImage` (a Jazzy `Marker`'s texture).
    #[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct CompressedImage {
        /// Stamp and frame.
        pub header: Header,
        /// "jpeg" or "png".
        pub format: String,
        /// The compressed image.
        pub data: Vec<u8>,
    }
    crate::ros_interface!(CompressedImage, "sensor_msgs/msg/CompressedImage");
}

/// `visualization_msgs`: RViz / Foxglove markers.
///
/// `Marker` has the 19-field layout with texture, uv_coordinates and mesh_file. That is the
/// layout of Humble, Iron and Jazzy alike (rosbags' generated ROS2_HUMBLE and ROS2_JAZZY type
/// stores agree, and the CDR test checks both); only Foxy/Galactic had the older 15 fields.
/// ROS-NOTES §4's "Humble lacks them" does not hold, so no feature switches this layout.
pub mod visualization_msgs {
    use super::builtin_interfaces::Duration;
    use super::geometry_msgs::{Point, Pose, Vector3};
    use super::sensor_msgs::CompressedImage;
    use super::std_msgs::{ColorRGBA, Header};
    use serde::{Deserialize, Serialize};

    /// `visualization_msgs/msg/UVCoordinate`: a texture coordinate in 0..1.
    #[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct UVCoordinate {
        /// u.
        pub u: f32,
        /// v.
        pub v: f32,
    }
    crate::ros_interface!(UVCoordinate, "visualization_msgs/msg/UVCoordinate");

    /// `visualization_msgs/msg/MeshFile`: a mesh sent inside a marker.
    #[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct MeshFile {
        /// File name (its extension tells the format).
        pub filename: String,
        /// File contents.
        pub data: Vec<u8>,
    }
    crate::ros_interface!(MeshFile, "visualization_msgs/msg/MeshFile");

    /// `visualization_msgs/msg/Marker` (Humble … Jazzy layout).
    #[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct Marker {
        /// Stamp and frame.
        pub header: Header,
        /// Namespace; with `id` it names the marker.
        pub ns: String,
        /// Id within the namespace.
        pub id: i32,
        /// Shape, one of the `Marker::*` type constants.
        #[serde(rename = "type")]
        pub type_: i32,
        /// `ADD`, `DELETE` or `DELETEALL`.
        pub action: i32,
        /// Pose in `header.frame_id`.
        pub pose: Pose,
        /// Size, metres (1,1,1 = default).
        pub scale: Vector3,
        /// Colour.
        pub color: ColorRGBA,
        /// How long the marker lives (0 = forever).
        pub lifetime: Duration,
        /// Re-transform into its frame every frame.
        pub frame_locked: bool,
        /// Points of list/strip types, metres.
        pub points: Vec<Point>,
        /// Per-point colours (empty or one per point).
        pub colors: Vec<ColorRGBA>,
        /// Texture URI.
        pub texture_resource: String,
        /// Embedded texture.
        pub texture: CompressedImage,
        /// Texture coordinates of the points.
        pub uv_coordinates: Vec<UVCoordinate>,
        /// Text of TEXT_VIEW_FACING markers.
        pub text: String,
        /// Mesh URI of MESH_RESOURCE markers.
        pub mesh_resource: String,
        /// Embedded mesh.
        pub mesh_file: MeshFile,
        /// Use the mesh's own materials.
        pub mesh_use_embedded_materials: bool,
    }
    crate::ros_interface!(Marker, "visualization_msgs/msg/Marker");

    #[allow(missing_docs)]
    impl Marker {
        pub const ARROW: i32 = 0;
        pub const CUBE: i32 = 1;
        pub const SPHERE: i32 = 2;
        pub const CYLINDER: i32 = 3;
        pub const LINE_STRIP: i32 = 4;
        pub const LINE_LIST: i32 = 5;
        pub const CUBE_LIST: i32 = 6;
        pub const SPHERE_LIST: i32 = 7;
        pub const POINTS: i32 = 8;
        pub const TEXT_VIEW_FACING: i32 = 9;
        pub const MESH_RESOURCE: i32 = 10;
        pub const TRIANGLE_LIST: i32 = 11;
        pub const ADD: i32 = 0;
        pub const MODIFY: i32 = 0;
        pub const DELETE: i32 = 2;
        pub const DELETEALL: i32 = 3;
    }

    /// `visualization_msgs/msg/MarkerArray`.
    #[derive(Clone, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct MarkerArray {
        /// The markers.
        pub markers: Vec<Marker>,
    }
    crate::ros_interface!(MarkerArray, "visualization_msgs/msg/MarkerArray");
}

/// `rosgraph_msgs`.
pub mod rosgraph_msgs {
    use super::builtin_interfaces::Time;
    use serde::{Deserialize, Serialize};

    /// `rosgraph_msgs/msg/Clock`, published on `/clock` (best-effort, depth 1; ROS-NOTES §4).
    /// Note ros2-client's own Spinner subscribes to `/clock` with the wrong type (ROS-NOTES §2).
    #[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
    pub struct Clock {
        /// Current sim time.
        pub clock: Time,
    }
    crate::ros_interface!(Clock, "rosgraph_msgs/msg/Clock");
}

/// `service_msgs` (Iron and later): service introspection.
pub mod service_msgs {
    use super::builtin_interfaces::Time;
    use serde::{Deserialize, Serialize};

    /// `service_msgs/msg/ServiceEventInfo`: the header of every `Srv_Event`.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
    pub struct ServiceEventInfo {
        /// `REQUEST_SENT`, `REQUEST_RECEIVED`, `RESPONSE_SENT` or `RESPONSE_RECEIVED`.
        pub event_type: u8,
        /// When the event happened.
        pub stamp: Time,
        /// Gid of the client of the call (`char[16]`).
        pub client_gid: [u8; 16],
        /// The client's sequence number of the call.
        pub sequence_number: i64,
    }
    crate::ros_interface!(ServiceEventInfo, "service_msgs/msg/ServiceEventInfo");

    impl ServiceEventInfo {
        /// The client sent the request.
        pub const REQUEST_SENT: u8 = 0;
        /// The server received the request.
        pub const REQUEST_RECEIVED: u8 = 1;
        /// The server sent the response.
        pub const RESPONSE_SENT: u8 = 2;
        /// The client received the response.
        pub const RESPONSE_RECEIVED: u8 = 3;
    }
}
