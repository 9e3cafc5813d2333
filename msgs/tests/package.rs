//! The ROS package files agree with the crate: every `msg/*.msg` and `srv/*.srv` is listed in
//! CMakeLists.txt's rosidl_generate_interfaces and embedded in the crate's registry, and
//! package.xml carries the rosidl interface-package declarations.

use std::path::PathBuf;

fn pkg() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &str, ext: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(pkg().join(dir))
        .expect("read dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(ext))
        .collect();
    v.sort();
    v
}

#[test]
fn cmake_lists_every_interface_file() {
    let cmake = std::fs::read_to_string(pkg().join("CMakeLists.txt")).expect("CMakeLists.txt");
    let msgs = files("msg", ".msg");
    let srvs = files("srv", ".srv");
    assert_eq!(msgs.len(), 8, "{msgs:?}");
    assert_eq!(srvs.len(), 7, "{srvs:?}");
    for f in &msgs {
        assert!(
            cmake.contains(&format!("\"msg/{f}\"")),
            "CMakeLists.txt does not list msg/{f}"
        );
    }
    for f in &srvs {
        assert!(
            cmake.contains(&format!("\"srv/{f}\"")),
            "CMakeLists.txt does not list srv/{f}"
        );
    }
    assert_eq!(
        cmake.matches("\"msg/").count() + cmake.matches("\"srv/").count(),
        msgs.len() + srvs.len()
    );
    assert!(cmake.contains("DEPENDENCIES builtin_interfaces std_msgs geometry_msgs"));
}

#[test]
fn registry_embeds_every_interface_file_verbatim() {
    for f in files("msg", ".msg") {
        let name = format!("vsr_msgs/msg/{}", f.trim_end_matches(".msg"));
        let text = std::fs::read_to_string(pkg().join("msg").join(&f)).expect("read");
        assert_eq!(vsr_msgs::source_text(&name), Some(text.as_str()), "{name}");
    }
    for f in files("srv", ".srv") {
        let name = format!("vsr_msgs/srv/{}", f.trim_end_matches(".srv"));
        let text = std::fs::read_to_string(pkg().join("srv").join(&f)).expect("read");
        assert_eq!(vsr_msgs::source_text(&name), Some(text.as_str()), "{name}");
        assert_eq!(
            text.lines().filter(|l| l.trim() == "---").count(),
            1,
            "{f} needs one ---"
        );
        assert!(
            text.contains("---\nbool ok\nstring message\n"),
            "{f}: the response must start with ok, message"
        );
    }
}

#[test]
fn package_xml_is_a_rosidl_interface_package() {
    let xml = std::fs::read_to_string(pkg().join("package.xml")).expect("package.xml");
    for needle in [
        "<package format=\"3\">",
        "<name>vsr_msgs</name>",
        "<buildtool_depend>rosidl_default_generators</buildtool_depend>",
        "<exec_depend>rosidl_default_runtime</exec_depend>",
        "<member_of_group>rosidl_interface_packages</member_of_group>",
        "<depend>builtin_interfaces</depend>",
        "<depend>std_msgs</depend>",
        "<depend>geometry_msgs</depend>",
        "<build_type>ament_cmake</build_type>",
    ] {
        assert!(xml.contains(needle), "package.xml lacks {needle}");
    }
}

#[test]
fn names_follow_ros_conventions() {
    use vsr_msgs::{RosInterface, RosService};
    assert_eq!(
        vsr_msgs::Gait::dds_type_name(),
        "vsr_msgs::msg::dds_::Gait_"
    );
    assert_eq!(
        vsr_msgs::GetGaitRequest::dds_type_name(),
        "vsr_msgs::srv::dds_::GetGait_Request_"
    );
    assert_eq!(
        vsr_msgs::GetGait::event_type(),
        "vsr_msgs/srv/GetGait_Event"
    );
    let t = vsr_msgs::RobotState::message_type_name();
    assert_eq!(
        (t.package_name(), t.type_name()),
        ("vsr_msgs", "RobotState")
    );
    assert_eq!(t.dds_msg_type(), "vsr_msgs::msg::dds_::RobotState_");
    let s = vsr_msgs::Evaluate::service_type_name();
    assert_eq!((s.package_name(), s.type_name()), ("vsr_msgs", "Evaluate"));
    assert_eq!(
        vsr_msgs::visualization_msgs::MarkerArray::TYPE,
        "visualization_msgs/msg/MarkerArray"
    );
}

/// rosidl's naming rules (rosidl_adapter/parser.py): message names UpperCamel, field names
/// lower snake without double or trailing underscores, constants UPPER_SNAKE. rosbags' parser
/// is more lenient, so check them here — colcon would reject the package otherwise.
#[test]
fn names_satisfy_rosidl_rules() {
    let field_ok = |n: &str| {
        n.chars().next().is_some_and(|c| c.is_ascii_lowercase())
            && n.chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
            && !n.contains("__")
            && !n.ends_with('_')
    };
    let type_ok = |n: &str| {
        n.chars().next().is_some_and(|c| c.is_ascii_uppercase())
            && n.chars().all(|c| c.is_ascii_alphanumeric())
    };
    for (dir, ext) in [("msg", ".msg"), ("srv", ".srv")] {
        for f in files(dir, ext) {
            assert!(
                type_ok(f.trim_end_matches(ext)),
                "{f}: type names must be UpperCamel"
            );
            let text = std::fs::read_to_string(pkg().join(dir).join(&f)).expect("read");
            for line in text.lines() {
                let line = line.split('#').next().unwrap_or("").trim();
                if line.is_empty() || line == "---" {
                    continue;
                }
                let mut parts = line.split_whitespace();
                let (ty, name) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
                assert!(
                    parts.next().is_none(),
                    "{f}: unexpected default value or tokens in {line:?}"
                );
                assert!(
                    field_ok(name),
                    "{f}: field name {name:?} breaks rosidl's rules"
                );
                let base = ty
                    .split('[')
                    .next()
                    .unwrap_or(ty)
                    .rsplit('/')
                    .next()
                    .unwrap_or(ty);
                let primitive = base.chars().next().is_some_and(|c| c.is_ascii_lowercase());
                assert!(primitive || type_ok(base), "{f}: type {ty:?}");
            }
        }
    }
}
