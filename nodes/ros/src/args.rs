//! `--ros-args` parsing, which ros2-client does not do.
//!
//! Supported, as rcl does: `-p`/`--param name:=yaml_value`, `--params-file FILE` (sections `/**`,
//! `**`, `<node>`, `/<ns>/<node>` and `<ns>/<node>`, each with `ros__parameters`; nested maps are
//! flattened with `.`), `-r`/`--remap` (`__ns:=`, `__node:=`, `__name:=`, `from:=to` and
//! `node:from:=to`), `--log-level [name:=]level`. `-e`/`--enclave VALUE`, the rosout/stdout log
//! switches and any unknown flag are ignored. Parsing of ROS arguments stops at `--`.
//!
//! Precedence: parameter files in command-line order (in each, wildcard sections first, then the
//! node's own sections), then `-p` values in order: the last one wins.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ros2_client::ParameterValue;

/// Errors in `--ros-args`.
#[derive(Debug, thiserror::Error)]
pub enum ArgsError {
    /// A flag that needs a value came last.
    #[error("--ros-args: {0} needs a value")]
    MissingValue(String),
    /// `-p`/`-r` argument without `:=`.
    #[error("--ros-args: {flag} expects NAME:=VALUE, got {arg:?}")]
    BadAssignment {
        /// The flag.
        flag: String,
        /// The argument given.
        arg: String,
    },
    /// A parameter value that is not a ROS parameter type.
    #[error("parameter {name}: {reason}")]
    BadValue {
        /// Parameter name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A parameter file that cannot be read or parsed.
    #[error("params file {path}: {reason}")]
    ParamsFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A bad `__ns`/`__node` value.
    #[error("--ros-args: {0}")]
    BadName(String),
}

/// A topic or service remapping rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// Only for this node name, if given (`node:from:=to`).
    pub node: Option<String>,
    /// Name to match (as written; resolved against the node's namespace when applied).
    pub from: String,
    /// Replacement.
    pub to: String,
}

/// Everything found after `--ros-args`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `-p` values, in order.
    pub params: Vec<(String, ParameterValue)>,
    /// `--params-file` paths, in order.
    pub params_files: Vec<PathBuf>,
    /// `-r __ns:=` value.
    pub namespace: Option<String>,
    /// `-r __node:=` / `__name:=` value.
    pub node_name: Option<String>,
    /// Topic/service remaps, in order.
    pub remaps: Vec<Remap>,
    /// `--log-level` (the global one, or the one for this node if named).
    pub log_level: Option<String>,
    /// `--log-level name:=level` entries.
    pub logger_levels: Vec<(String, String)>,
    /// Flags that were ignored (for a log line).
    pub ignored: Vec<String>,
}

/// The node's final namespace and base name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NodeIdentity {
    /// Namespace, starting with `/`.
    pub namespace: String,
    /// Base name.
    pub name: String,
}

impl NodeIdentity {
    /// `/ns/name`.
    pub fn fully_qualified_name(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.name)
        } else {
            format!("{}/{}", self.namespace, self.name)
        }
    }

    /// Resolves a topic or service name to an absolute name (`~` is the node's private namespace).
    pub fn resolve(&self, name: &str) -> String {
        if name.starts_with('/') {
            name.to_string()
        } else if let Some(rest) = name.strip_prefix("~/") {
            format!("{}/{}", self.fully_qualified_name(), rest)
        } else if name == "~" {
            self.fully_qualified_name()
        } else if self.namespace == "/" {
            format!("/{name}")
        } else {
            format!("{}/{}", self.namespace, name)
        }
    }
}

const IGNORED_SWITCHES: &[&str] = &[
    "--enable-rosout-logs",
    "--disable-rosout-logs",
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
];
const IGNORED_WITH_VALUE: &[&str] = &["-e", "--enclave", "--log-config-file", "--log-file-name"];

impl RosArgs {
    /// Splits `args` (without the program name) into the node's own arguments and the ROS ones.
    pub fn parse(args: &[String]) -> Result<(RosArgs, Vec<String>), ArgsError> {
        let mut ros = RosArgs::default();
        let mut rest = Vec::new();
        let mut in_ros = false;
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            if !in_ros {
                if arg == "--ros-args" {
                    in_ros = true;
                } else {
                    rest.push(arg.clone());
                }
                continue;
            }
            let mut value = |flag: &str| -> Result<String, ArgsError> {
                it.next()
                    .cloned()
                    .ok_or_else(|| ArgsError::MissingValue(flag.to_string()))
            };
            match arg.as_str() {
                "--" => in_ros = false,
                "--ros-args" => {}
                "-p" | "--param" => {
                    let v = value(arg)?;
                    let (name, val) = split_assign(arg, &v)?;
                    let pv = parse_param_value(name, val)?;
                    ros.params.push((name.to_string(), pv));
                }
                "--params-file" => ros.params_files.push(PathBuf::from(value(arg)?)),
                "-r" | "--remap" => {
                    let v = value(arg)?;
                    let (from, to) = split_assign(arg, &v)?;
                    match from {
                        "__ns" => ros.namespace = Some(normalise_namespace(to)?),
                        "__node" | "__name" => {
                            if to.is_empty() || to.contains('/') {
                                return Err(ArgsError::BadName(format!("bad node name {to:?}")));
                            }
                            ros.node_name = Some(to.to_string());
                        }
                        _ => {
                            let (node, from) = match from.split_once(':') {
                                Some((n, f)) if !n.is_empty() => (Some(n.to_string()), f),
                                _ => (None, from),
                            };
                            ros.remaps.push(Remap {
                                node,
                                from: from.to_string(),
                                to: to.to_string(),
                            });
                        }
                    }
                }
                "--log-level" => {
                    let v = value(arg)?;
                    match v.split_once(":=") {
                        Some((name, level)) => ros
                            .logger_levels
                            .push((name.to_string(), level.to_lowercase())),
                        None => ros.log_level = Some(v.to_lowercase()),
                    }
                }
                a if IGNORED_WITH_VALUE.contains(&a) => {
                    let v = value(arg)?;
                    ros.ignored.push(format!("{a} {v}"));
                }
                a if IGNORED_SWITCHES.contains(&a) => ros.ignored.push(a.to_string()),
                a => ros.ignored.push(a.to_string()),
            }
        }
        Ok((ros, rest))
    }

    /// The node's identity after `__ns`/`__node` remapping.
    pub fn identity(&self, default_namespace: &str, default_name: &str) -> NodeIdentity {
        NodeIdentity {
            namespace: self
                .namespace
                .clone()
                .unwrap_or_else(|| default_namespace.to_string()),
            name: self
                .node_name
                .clone()
                .unwrap_or_else(|| default_name.to_string()),
        }
    }

    /// The log level for this node: `--log-level <node>:=x` beats a global `--log-level x`.
    pub fn log_level_for(&self, node_name: &str) -> Option<String> {
        self.logger_levels
            .iter()
            .rev()
            .find(|(n, _)| n == node_name)
            .map(|(_, l)| l.clone())
            .or_else(|| self.log_level.clone())
    }

    /// Applies the remap rules to a topic/service name; returns the absolute name to use.
    pub fn remap(&self, id: &NodeIdentity, name: &str) -> String {
        let resolved = id.resolve(name);
        for r in &self.remaps {
            if r.node.as_deref().is_some_and(|n| n != id.name) {
                continue;
            }
            if id.resolve(&r.from) == resolved {
                return id.resolve(&r.to);
            }
        }
        resolved
    }

    /// Every parameter override for this node: files first (in order), then `-p` values.
    pub fn parameter_overrides(
        &self,
        id: &NodeIdentity,
    ) -> Result<BTreeMap<String, ParameterValue>, ArgsError> {
        let mut out = BTreeMap::new();
        for f in &self.params_files {
            for (k, v) in read_params_file(f, id)? {
                out.insert(k, v);
            }
        }
        for (k, v) in &self.params {
            out.insert(k.clone(), v.clone());
        }
        Ok(out)
    }
}

fn split_assign<'a>(flag: &str, arg: &'a str) -> Result<(&'a str, &'a str), ArgsError> {
    match arg.split_once(":=") {
        Some((a, b)) if !a.is_empty() => Ok((a, b)),
        _ => Err(ArgsError::BadAssignment {
            flag: flag.to_string(),
            arg: arg.to_string(),
        }),
    }
}

fn normalise_namespace(ns: &str) -> Result<String, ArgsError> {
    let ns = if ns.starts_with('/') {
        ns.to_string()
    } else {
        format!("/{ns}")
    };
    let trimmed = if ns.len() > 1 {
        ns.trim_end_matches('/').to_string()
    } else {
        ns
    };
    if trimmed.contains("//") {
        return Err(ArgsError::BadName(format!("bad namespace {trimmed:?}")));
    }
    Ok(trimmed)
}

/// Parses a `-p` value as YAML, like rcl.
pub fn parse_param_value(name: &str, text: &str) -> Result<ParameterValue, ArgsError> {
    let y: serde_yaml::Value = serde_yaml::from_str(text).map_err(|e| ArgsError::BadValue {
        name: name.to_string(),
        reason: format!("not YAML: {e}"),
    })?;
    yaml_to_param(name, &y)
}

fn yaml_to_param(name: &str, y: &serde_yaml::Value) -> Result<ParameterValue, ArgsError> {
    use serde_yaml::Value as Y;
    let bad = |reason: &str| ArgsError::BadValue {
        name: name.to_string(),
        reason: reason.to_string(),
    };
    Ok(match y {
        Y::Bool(b) => ParameterValue::Boolean(*b),
        Y::Number(n) => {
            if let Some(i) = n.as_i64() {
                ParameterValue::Integer(i)
            } else {
                ParameterValue::Double(n.as_f64().ok_or_else(|| bad("number out of range"))?)
            }
        }
        Y::String(s) => ParameterValue::String(s.clone()),
        Y::Sequence(items) => {
            if items.is_empty() {
                return Ok(ParameterValue::StringArray(Vec::new()));
            }
            if items.iter().all(|i| i.is_bool()) {
                ParameterValue::BooleanArray(items.iter().filter_map(|i| i.as_bool()).collect())
            } else if items.iter().all(|i| i.is_i64()) {
                ParameterValue::IntegerArray(items.iter().filter_map(|i| i.as_i64()).collect())
            } else if items.iter().all(|i| i.is_number()) {
                ParameterValue::DoubleArray(items.iter().filter_map(|i| i.as_f64()).collect())
            } else if items.iter().all(|i| i.is_string()) {
                ParameterValue::StringArray(
                    items
                        .iter()
                        .filter_map(|i| i.as_str().map(str::to_string))
                        .collect(),
                )
            } else {
                return Err(bad(
                    "arrays must hold one type (bool, integer, double or string)",
                ));
            }
        }
        Y::Null => return Err(bad("null is not a parameter value")),
        Y::Mapping(_) => return Err(bad("a map is not a parameter value")),
        Y::Tagged(t) => return yaml_to_param(name, &t.value),
    })
}

fn flatten(
    prefix: &str,
    m: &serde_yaml::Mapping,
    out: &mut Vec<(String, ParameterValue)>,
) -> Result<(), ArgsError> {
    for (k, v) in m {
        let key = match k {
            serde_yaml::Value::String(s) => s.clone(),
            other => serde_yaml::to_string(other)
                .unwrap_or_default()
                .trim()
                .to_string(),
        };
        let full = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match v {
            serde_yaml::Value::Mapping(inner) => flatten(&full, inner, out)?,
            other => out.push((full.clone(), yaml_to_param(&full, other)?)),
        }
    }
    Ok(())
}

/// Reads the parameters that apply to node `id` from a ROS 2 parameter file.
pub fn read_params_file(
    path: &Path,
    id: &NodeIdentity,
) -> Result<Vec<(String, ParameterValue)>, ArgsError> {
    let err = |reason: String| ArgsError::ParamsFile {
        path: path.to_path_buf(),
        reason,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let doc: serde_yaml::Value =
        serde_yaml::from_str(&text).map_err(|e| err(format!("not YAML: {e}")))?;
    let top = doc
        .as_mapping()
        .ok_or_else(|| err("top level must be a map of node names".into()))?;
    let fqn = id.fully_qualified_name();
    let fqn_rel = fqn.trim_start_matches('/').to_string();
    let mut wildcard = Vec::new();
    let mut own = Vec::new();
    for (k, v) in top {
        let Some(key) = k.as_str() else { continue };
        let is_wild = key == "/**" || key == "**";
        let is_own = key == id.name
            || key == fqn
            || key == fqn_rel
            || key == format!("/**/{}", id.name)
            || key == format!("**/{}", id.name);
        if !is_wild && !is_own {
            continue;
        }
        let section = v
            .as_mapping()
            .ok_or_else(|| err(format!("section {key:?} must be a map")))?;
        let Some(params) = section.get("ros__parameters") else {
            return Err(err(format!("section {key:?} has no ros__parameters")));
        };
        let params = params
            .as_mapping()
            .ok_or_else(|| err(format!("{key:?}.ros__parameters must be a map")))?;
        let target = if is_wild { &mut wildcard } else { &mut own };
        flatten("", params, target)?;
    }
    wildcard.extend(own);
    Ok(wildcard)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(s: &[&str]) -> Vec<String> {
        s.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn splits_user_and_ros_args_and_stops_at_double_dash() {
        let (ros, rest) = RosArgs::parse(&v(&[
            "--store",
            "/tmp/s",
            "--ros-args",
            "-p",
            "budget:=100",
            "-r",
            "__ns:=/robots",
            "--",
            "tail",
        ]))
        .expect("parse");
        assert_eq!(rest, v(&["--store", "/tmp/s", "tail"]));
        assert_eq!(
            ros.params,
            vec![("budget".to_string(), ParameterValue::Integer(100))]
        );
        assert_eq!(ros.namespace.as_deref(), Some("/robots"));
    }

    #[test]
    fn yaml_values() {
        let p = |s| parse_param_value("x", s).expect("value");
        assert_eq!(p("true"), ParameterValue::Boolean(true));
        assert_eq!(p("3"), ParameterValue::Integer(3));
        assert_eq!(p("2.5"), ParameterValue::Double(2.5));
        assert_eq!(p("spiky"), ParameterValue::String("spiky".into()));
        assert_eq!(p("'42'"), ParameterValue::String("42".into()));
        assert_eq!(p("[1, 2]"), ParameterValue::IntegerArray(vec![1, 2]));
        assert_eq!(p("[1, 2.5]"), ParameterValue::DoubleArray(vec![1.0, 2.5]));
        assert_eq!(
            p("[a, b]"),
            ParameterValue::StringArray(vec!["a".into(), "b".into()])
        );
        assert!(parse_param_value("x", "[1, a]").is_err());
        assert!(parse_param_value("x", "{a: 1}").is_err());
    }

    #[test]
    fn bad_assignments_and_missing_values() {
        assert!(matches!(
            RosArgs::parse(&v(&["--ros-args", "-p", "novalue"])),
            Err(ArgsError::BadAssignment { .. })
        ));
        assert!(matches!(
            RosArgs::parse(&v(&["--ros-args", "-p"])),
            Err(ArgsError::MissingValue(_))
        ));
        assert!(matches!(
            RosArgs::parse(&v(&["--ros-args", "-r", "__node:=a/b"])),
            Err(ArgsError::BadName(_))
        ));
    }

    #[test]
    fn node_name_namespace_and_remaps() {
        let (ros, _) = RosArgs::parse(&v(&[
            "--ros-args",
            "-r",
            "__node:=sim_7",
            "-r",
            "__ns:=vsr/",
            "-r",
            "robot_state:=/other/state",
            "-r",
            "someone_else:/vsr/markers:=/nope",
            "--enclave",
            "/e",
            "--disable-rosout-logs",
            "--weird-flag",
            "--log-level",
            "DEBUG",
        ]))
        .expect("parse");
        let id = ros.identity("/", "sim");
        assert_eq!(id.fully_qualified_name(), "/vsr/sim_7");
        assert_eq!(ros.remap(&id, "robot_state"), "/other/state");
        assert_eq!(ros.remap(&id, "/vsr/robot_state"), "/other/state");
        assert_eq!(ros.remap(&id, "/vsr/markers"), "/vsr/markers");
        assert_eq!(ros.remap(&id, "~/evaluate"), "/vsr/sim_7/evaluate");
        assert_eq!(ros.log_level_for("sim_7").as_deref(), Some("debug"));
        assert_eq!(ros.ignored.len(), 3);
    }

    #[test]
    fn node_specific_log_level_wins() {
        let (ros, _) = RosArgs::parse(&v(&[
            "--ros-args",
            "--log-level",
            "warn",
            "--log-level",
            "sim:=debug",
        ]))
        .expect("parse");
        assert_eq!(ros.log_level_for("sim").as_deref(), Some("debug"));
        assert_eq!(ros.log_level_for("other").as_deref(), Some("warn"));
    }

    #[test]
    fn params_file_sections_and_precedence() {
        let dir = std::env::temp_dir().join(format!("vsr-ros-args-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let f = dir.join("p.yaml");
        std::fs::write(
            &f,
            "/vsr/repertoire:\n  ros__parameters:\n    store: /own\n    nested:\n      depth: 3\n\
             /**:\n  ros__parameters:\n    store: /wild\n    use_sim_time: true\n\
             other_node:\n  ros__parameters:\n    store: /other\n",
        )
        .expect("write");
        let (ros, _) = RosArgs::parse(&v(&[
            "--ros-args",
            "--params-file",
            f.to_str().expect("utf8"),
            "-p",
            "nested.depth:=4",
        ]))
        .expect("parse");
        let id = ros.identity("/vsr", "repertoire");
        let o = ros.parameter_overrides(&id).expect("overrides");
        assert_eq!(o["store"], ParameterValue::String("/own".into()));
        assert_eq!(o["use_sim_time"], ParameterValue::Boolean(true));
        assert_eq!(o["nested.depth"], ParameterValue::Integer(4));
        let other = ros.identity("/", "x");
        let o2 = ros.parameter_overrides(&other).expect("overrides");
        assert_eq!(o2["store"], ParameterValue::String("/wild".into()));
        std::fs::write(&f, "/**:\n  not_params: 1\n").expect("write");
        assert!(ros.parameter_overrides(&id).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
