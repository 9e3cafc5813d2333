//! The registry of embedded `.msg`/`.srv` texts and the rosbag2 `ros2msg` schema builder.
//!
//! Schema convention (rosbag2 `LocalMessageDefinitionSource`, ROS-NOTES §3): the root text, then
//! every dependency once, depth-first in field order, each preceded by a line of 80 `=` and
//! `MSG: pkg/Type` (the type as the field names it, package-qualified, without `/msg/`; service
//! halves inside `_Event` types as `pkg/srv/Srv_Request`).

use std::fmt;

/// Why a schema definition could not be built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DefinitionError {
    /// The type (or a dependency of it) is not one this crate knows.
    UnknownType {
        /// The unresolved type, as `pkg/kind/Name`.
        name: String,
        /// The type whose field refers to it (empty for the root).
        referenced_by: String,
    },
}

impl fmt::Display for DefinitionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DefinitionError::UnknownType {
                name,
                referenced_by,
            } if referenced_by.is_empty() => {
                write!(f, "unknown ROS type {name:?}")
            }
            DefinitionError::UnknownType {
                name,
                referenced_by,
            } => {
                write!(f, "unknown ROS type {name:?} (a field of {referenced_by})")
            }
        }
    }
}

impl std::error::Error for DefinitionError {}

/// Embedded `.msg` texts by fully qualified name.
const MESSAGES: &[(&str, &str)] = &[
    ("vsr_msgs/msg/Gait", include_str!("../msg/Gait.msg")),
    ("vsr_msgs/msg/Elite", include_str!("../msg/Elite.msg")),
    (
        "vsr_msgs/msg/Evaluation",
        include_str!("../msg/Evaluation.msg"),
    ),
    (
        "vsr_msgs/msg/ArchiveSummary",
        include_str!("../msg/ArchiveSummary.msg"),
    ),
    (
        "vsr_msgs/msg/VoxelState",
        include_str!("../msg/VoxelState.msg"),
    ),
    (
        "vsr_msgs/msg/RobotState",
        include_str!("../msg/RobotState.msg"),
    ),
    (
        "vsr_msgs/msg/OptimisationProgress",
        include_str!("../msg/OptimisationProgress.msg"),
    ),
    (
        "vsr_msgs/msg/TerrainReport",
        include_str!("../msg/TerrainReport.msg"),
    ),
    (
        "builtin_interfaces/msg/Time",
        include_str!("../deps/builtin_interfaces/msg/Time.msg"),
    ),
    (
        "builtin_interfaces/msg/Duration",
        include_str!("../deps/builtin_interfaces/msg/Duration.msg"),
    ),
    (
        "std_msgs/msg/Header",
        include_str!("../deps/std_msgs/msg/Header.msg"),
    ),
    (
        "std_msgs/msg/ColorRGBA",
        include_str!("../deps/std_msgs/msg/ColorRGBA.msg"),
    ),
    (
        "geometry_msgs/msg/Point",
        include_str!("../deps/geometry_msgs/msg/Point.msg"),
    ),
    (
        "geometry_msgs/msg/Vector3",
        include_str!("../deps/geometry_msgs/msg/Vector3.msg"),
    ),
    (
        "geometry_msgs/msg/Quaternion",
        include_str!("../deps/geometry_msgs/msg/Quaternion.msg"),
    ),
    (
        "geometry_msgs/msg/Pose",
        include_str!("../deps/geometry_msgs/msg/Pose.msg"),
    ),
    (
        "sensor_msgs/msg/CompressedImage",
        include_str!("../deps/sensor_msgs/msg/CompressedImage.msg"),
    ),
    (
        "visualization_msgs/msg/UVCoordinate",
        include_str!("../deps/visualization_msgs/msg/UVCoordinate.msg"),
    ),
    (
        "visualization_msgs/msg/MeshFile",
        include_str!("../deps/visualization_msgs/msg/MeshFile.msg"),
    ),
    (
        "visualization_msgs/msg/Marker",
        include_str!("../deps/visualization_msgs/msg/Marker.msg"),
    ),
    (
        "visualization_msgs/msg/MarkerArray",
        include_str!("../deps/visualization_msgs/msg/MarkerArray.msg"),
    ),
    (
        "rosgraph_msgs/msg/Clock",
        include_str!("../deps/rosgraph_msgs/msg/Clock.msg"),
    ),
    (
        "service_msgs/msg/ServiceEventInfo",
        include_str!("../deps/service_msgs/msg/ServiceEventInfo.msg"),
    ),
];

/// Embedded `.srv` texts by fully qualified service name.
const SERVICES: &[(&str, &str)] = &[
    ("vsr_msgs/srv/Evaluate", include_str!("../srv/Evaluate.srv")),
    ("vsr_msgs/srv/Optimise", include_str!("../srv/Optimise.srv")),
    ("vsr_msgs/srv/GetGait", include_str!("../srv/GetGait.srv")),
    (
        "vsr_msgs/srv/ListArchives",
        include_str!("../srv/ListArchives.srv"),
    ),
    (
        "vsr_msgs/srv/GetArchive",
        include_str!("../srv/GetArchive.srv"),
    ),
    ("vsr_msgs/srv/RunGait", include_str!("../srv/RunGait.srv")),
    (
        "vsr_msgs/srv/StoreArchive",
        include_str!("../srv/StoreArchive.srv"),
    ),
];

/// Every fully qualified message type this crate embeds (messages, and for each service its
/// `_Request`, `_Response` and `_Event`), for tests and tools.
pub fn all_types() -> Vec<String> {
    let mut v: Vec<String> = MESSAGES.iter().map(|(n, _)| n.to_string()).collect();
    for (s, _) in SERVICES {
        for suffix in ["_Request", "_Response", "_Event"] {
            v.push(format!("{s}{suffix}"));
        }
    }
    v
}

/// The embedded `.msg` / `.srv` file text of a message or service (`pkg/msg/X`, `pkg/srv/X`).
pub fn source_text(ros_type: &str) -> Option<&'static str> {
    MESSAGES
        .iter()
        .chain(SERVICES.iter())
        .find(|(n, _)| *n == ros_type)
        .map(|(_, t)| *t)
}

/// Splits a `.srv` text at its `---` line into (request, response).
fn split_srv(text: &'static str) -> (&'static str, &'static str) {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        if line.trim() == "---" {
            return (&text[..offset], &text[offset + line.len()..]);
        }
        offset += line.len();
    }
    (text, "")
}

/// The `.msg`-form text of a type, including service halves and generated `_Event` types.
fn message_text(ros_type: &str) -> Option<String> {
    if let Some((_, t)) = MESSAGES.iter().find(|(n, _)| *n == ros_type) {
        return Some((*t).to_string());
    }
    let (srv, part) = ros_type.rsplit_once('_')?;
    let text = SERVICES.iter().find(|(n, _)| *n == srv)?.1;
    let short = srv.rsplit('/').next().unwrap_or(srv);
    let (req, resp) = split_srv(text);
    let pkg = srv.split('/').next().unwrap_or("");
    match part {
        "Request" => Some(qualify(req, pkg)),
        "Response" => Some(qualify(resp, pkg)),
        // rosidl's generated Srv_Event.msg (Jazzy service introspection).
        "Event" => Some(format!(
            "service_msgs/ServiceEventInfo info\n{short}_Request[<=1] request\n{short}_Response[<=1] response\n"
        )),
        _ => None,
    }
}

/// Rewrites relative field types (`Elite elite`) of a service half to package-qualified ones
/// (`vsr_msgs/Elite elite`). rosidl resolves a `.srv`'s relative types to `pkg/msg/`, but
/// rosbags resolves them against the schema's own name (`pkg/srv/…`), which would break the
/// `_Event` schemas in bags; the qualified form means the same to every reader.
fn qualify(text: &str, pkg: &str) -> String {
    let mut out = String::with_capacity(text.len() + 64);
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        let indent = &line[..line.len() - trimmed.len()];
        let ty = trimmed.split_whitespace().next().unwrap_or("");
        let base = ty.split('[').next().unwrap_or(ty);
        let base = base.split("<=").next().unwrap_or(base);
        let is_field = !ty.is_empty() && !ty.starts_with('#') && !base.contains('/');
        if is_field && !PRIMITIVES.contains(&base) {
            out.push_str(indent);
            out.push_str(pkg);
            out.push('/');
            out.push_str(trimmed);
        } else {
            out.push_str(line);
        }
    }
    out
}

const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
    "uint64", "float32", "float64", "string", "wstring",
];

/// The non-primitive field types of a `.msg` text, in field order, as
/// (`pkg/Name` as named in the schema header, fully qualified `pkg/kind/Name`).
fn field_dependencies(text: &str, owner: &str) -> Vec<(String, String)> {
    let (owner_pkg, owner_kind) = {
        let mut p = owner.split('/');
        (p.next().unwrap_or(""), p.next().unwrap_or("msg"))
    };
    let mut deps = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        let Some(ty) = line.split_whitespace().next() else {
            continue;
        };
        // Strip array suffixes (`[]`, `[4]`, `[<=1]`) and string bounds (`string<=8`).
        let base = ty.split('[').next().unwrap_or(ty);
        let base = base.split("<=").next().unwrap_or(base);
        if PRIMITIVES.contains(&base) {
            continue;
        }
        let parts: Vec<&str> = base.split('/').collect();
        let (pkg, name) = match parts.as_slice() {
            [name] => (owner_pkg, *name),
            [pkg, name] | [pkg, _, name] => (*pkg, *name),
            _ => continue,
        };
        // A relative `Srv_Request` inside a service type refers to the service's own halves.
        let kind = if parts.len() == 3 {
            parts[1]
        } else if owner_kind == "srv" && message_text(&format!("{pkg}/srv/{name}")).is_some() {
            "srv"
        } else {
            "msg"
        };
        // Service halves are named in full (`pkg/srv/Srv_Request`): rosbags resolves the
        // relative field type inside `pkg/srv/Srv_Event` to that package path, so the
        // header must match it for the definition to be self-consistent.
        let header = if kind == "srv" {
            format!("{pkg}/srv/{name}")
        } else {
            format!("{pkg}/{name}")
        };
        deps.push((header, format!("{pkg}/{kind}/{name}")));
    }
    deps
}

/// The rosbag2 `ros2msg` schema text of a fully qualified type (see the module doc).
pub fn definition_of(ros_type: &str) -> Result<String, DefinitionError> {
    let root = message_text(ros_type).ok_or_else(|| DefinitionError::UnknownType {
        name: ros_type.to_string(),
        referenced_by: String::new(),
    })?;
    let mut out = root.clone();
    let mut seen: Vec<String> = vec![ros_type.to_string()];
    append_dependencies(&root, ros_type, &mut seen, &mut out)?;
    Ok(out)
}

fn append_dependencies(
    text: &str,
    owner: &str,
    seen: &mut Vec<String>,
    out: &mut String,
) -> Result<(), DefinitionError> {
    for (header, full) in field_dependencies(text, owner) {
        if seen.contains(&full) {
            continue;
        }
        seen.push(full.clone());
        let dep_text = message_text(&full).ok_or_else(|| DefinitionError::UnknownType {
            name: full.clone(),
            referenced_by: owner.to_string(),
        })?;
        out.push('\n');
        out.push_str(&"=".repeat(80));
        out.push_str("\nMSG: ");
        out.push_str(&header);
        out.push('\n');
        out.push_str(&dep_text);
        append_dependencies(&dep_text, &full, seen, out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_definition_resolves() {
        for t in all_types() {
            let d = definition_of(&t).unwrap_or_else(|e| panic!("{t}: {e}"));
            assert!(!d.is_empty() || t.ends_with("_Request"), "{t} is empty");
        }
    }

    #[test]
    fn unknown_types_are_errors() {
        assert!(definition_of("vsr_msgs/msg/Nope").is_err());
        assert!(definition_of("vsr_msgs/srv/Nope_Request").is_err());
    }

    #[test]
    fn elite_schema_has_each_dependency_once_depth_first() {
        let d = definition_of("vsr_msgs/msg/RobotState").unwrap_or_default();
        let headers: Vec<&str> = d.lines().filter(|l| l.starts_with("MSG: ")).collect();
        assert_eq!(
            headers,
            [
                "MSG: std_msgs/Header",
                "MSG: builtin_interfaces/Time",
                "MSG: vsr_msgs/Gait",
                "MSG: vsr_msgs/VoxelState",
                "MSG: geometry_msgs/Point",
            ]
        );
        assert!(d.contains(&format!("\n{}\nMSG: std_msgs/Header\n", "=".repeat(80))));
    }

    #[test]
    fn srv_split_and_event() {
        let req = message_text("vsr_msgs/srv/GetGait_Request").unwrap_or_default();
        assert!(req.contains("string terrain") && !req.contains("---"));
        let resp = message_text("vsr_msgs/srv/GetGait_Response").unwrap_or_default();
        assert!(resp.starts_with("bool ok\n") && resp.contains("\nvsr_msgs/Elite elite\n"));
        let ev = definition_of("vsr_msgs/srv/GetGait_Event").unwrap_or_default();
        assert!(ev.starts_with("service_msgs/ServiceEventInfo info\nGetGait_Request[<=1] request"));
        assert!(ev.contains("MSG: vsr_msgs/srv/GetGait_Request\n"));
        assert!(ev.contains("MSG: vsr_msgs/Elite\n"));
        assert!(ev.contains("MSG: vsr_msgs/Gait\n"));
    }
}
