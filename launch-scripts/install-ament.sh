#!/usr/bin/env bash
# Lays the built executables and vsr_msgs out as ament packages under PREFIX, so that
# `ros2 run vsr_nodes sim_node` and `ros2 launch vsr_nodes suite.launch.xml` find them:
#
#   PREFIX/lib/vsr_nodes/{sim_node,optimiser_node,repertoire_node,recorder,vsr}
#   PREFIX/share/vsr_nodes/{package.xml,launch/suite.launch.xml}
#   PREFIX/share/vsr_msgs/{package.xml,msg/*.msg,srv/*.srv}
#   PREFIX/share/ament_index/resource_index/packages/{vsr_nodes,vsr_msgs}
#   PREFIX/bin/vsr, PREFIX/setup.sh (puts PREFIX on AMENT_PREFIX_PATH and PATH)
#
#   launch-scripts/install-ament.sh PREFIX [--bin DIR]      (DIR: $VSR_BIN_DIR or target/release)
#
# vsr_msgs is installed as interface *files* only (what `ros2 interface show` and package lookup
# use); for `ros2 topic echo` of our types, `colcon build` msgs/ in a ROS workspace.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
PREFIX="${1:-}"
[[ -n "$PREFIX" && "$PREFIX" != -* ]] || { echo "usage: install-ament.sh PREFIX [--bin DIR]" >&2; exit 2; }
shift
BIN="${VSR_BIN_DIR:-$ROOT/target/release}"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) BIN="$2"; shift 2 ;;
    *) echo "install-ament.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
for exe in sim_node optimiser_node repertoire_node vsr; do
  [[ -x "$BIN/$exe" ]] || { echo "install-ament.sh: $BIN/$exe not found (cargo build --release -p vsr-nodes)" >&2; exit 1; }
done
mkdir -p "$PREFIX"
PREFIX="$(cd "$PREFIX" && pwd)"
LIB="$PREFIX/lib/vsr_nodes" SHARE="$PREFIX/share"
INDEX="$SHARE/ament_index/resource_index/packages"
mkdir -p "$LIB" "$SHARE/vsr_nodes/launch" "$SHARE/vsr_msgs/msg" "$SHARE/vsr_msgs/srv" "$INDEX" "$PREFIX/bin"
for exe in sim_node optimiser_node repertoire_node recorder vsr; do
  [[ -x "$BIN/$exe" ]] && install -m 0755 "$BIN/$exe" "$LIB/$exe"
done
ln -sf "../lib/vsr_nodes/vsr" "$PREFIX/bin/vsr"
install -m 0644 "$HERE/suite.launch.xml" "$SHARE/vsr_nodes/launch/suite.launch.xml"
VERSION=$(sed -n 's/^version *= *"\(.*\)"/\1/p' "$ROOT/Cargo.toml" | head -n1)
cat > "$SHARE/vsr_nodes/package.xml" <<XML
<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>vsr_nodes</name>
  <version>${VERSION:-0.1.0}</version>
  <description>The vsr suite's ROS 2 nodes (pure Rust, ros2-client/RustDDS): sim, optimiser, repertoire, recorder.</description>
  <maintainer email="vsr@example.invalid">vsr developers</maintainer>
  <license>MIT OR Apache-2.0</license>
  <exec_depend>vsr_msgs</exec_depend>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
XML
install -m 0644 "$ROOT/msgs/package.xml" "$SHARE/vsr_msgs/package.xml"
install -m 0644 "$ROOT"/msgs/msg/*.msg "$SHARE/vsr_msgs/msg/"
install -m 0644 "$ROOT"/msgs/srv/*.srv "$SHARE/vsr_msgs/srv/"
: > "$INDEX/vsr_nodes"
: > "$INDEX/vsr_msgs"
mkdir -p "$SHARE/ament_index/resource_index/rosidl_interfaces"
( cd "$SHARE/vsr_msgs" && ls msg/*.msg srv/*.srv ) > "$SHARE/ament_index/resource_index/rosidl_interfaces/vsr_msgs"
cat > "$PREFIX/setup.sh" <<SH
# source this: puts the vsr ament packages on the ROS search paths
export AMENT_PREFIX_PATH="$PREFIX\${AMENT_PREFIX_PATH:+:\$AMENT_PREFIX_PATH}"
export PATH="$PREFIX/bin:\$PATH"
SH
echo "installed vsr_nodes and vsr_msgs into $PREFIX (source $PREFIX/setup.sh)"
