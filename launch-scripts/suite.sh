#!/usr/bin/env bash
# The vsr suite with the built binaries and no ROS: two sim nodes, the optimiser, the repertoire
# and the recorder (bag BAGS/<UTC timestamp>), each its own process, output prefixed by node name;
# Ctrl-C/SIGTERM stops them all (SIGTERM, then SIGKILL after 10 s; the recorder closes its bag).
# `vsr launch` does the same plus the bootstrap and restarts.
#
#   launch-scripts/suite.sh [--bin DIR] [--store DIR] [--episode S] [--sims N] [--bags BAGS] [--no-record]
#
# DIR defaults to $VSR_BIN_DIR, else target/release next to this script's repository; BAGS to ./bags.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
BIN="${VSR_BIN_DIR:-$HERE/../target/release}"
STORE=vsr-store EPISODE=25 SIMS=2 RECORD=1 BAGS=bags
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) BIN="$2"; shift 2 ;;
    --store) STORE="$2"; shift 2 ;;
    --episode) EPISODE="$2"; shift 2 ;;
    --sims) SIMS="$2"; shift 2 ;;
    --bags) BAGS="$2"; shift 2 ;;
    --no-record) RECORD=0; shift ;;
    -h|--help) sed -n 2,9p "$0"; exit 0 ;;
    *) echo "suite.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
for exe in sim_node optimiser_node repertoire_node; do
  [[ -x "$BIN/$exe" ]] || { echo "suite.sh: $BIN/$exe not found (cargo build --release -p vsr-nodes, or --bin DIR)" >&2; exit 1; }
done
PIDS=()
# start NAME EXE ARGS... : the node itself is the background job ($! is its PID); its output goes
# through a prefixing sed that ignores INT/TERM and ends when the node closes its output, so
# a node's last lines (the recorder's bag summary) are never cut off.
start() {
  local name="$1"; shift
  "$@" > >(trap '' INT TERM; exec sed -u "s/^/[$name] /") 2>&1 &
  PIDS+=("$!")
}
stop() {
  trap - INT TERM EXIT
  local p
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for _ in $(seq 100); do
    local alive=0
    for p in "${PIDS[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [[ $alive == 0 ]] && break
    sleep 0.1
  done
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  wait || true
}
trap stop INT TERM EXIT
for i in $(seq 1 "$SIMS"); do
  extra=()
  [[ $i -gt 1 ]] && extra=(-p live:=false -p publish_clock:=false)
  start "sim_$i" "$BIN/sim_node" --id "$i" --ros-args -p "episode_s:=$EPISODE" "${extra[@]}"
done
start optimiser "$BIN/optimiser_node" --ros-args -p "episode_s:=$EPISODE"
start repertoire "$BIN/repertoire_node" --ros-args -p "store:=$STORE"
if [[ $RECORD == 1 && -x "$BIN/recorder" ]]; then
  start recorder "$BIN/recorder" --out "$BAGS/$(date -u +%Y_%m_%d-%H_%M_%S)"
fi
echo "[suite] up. Try: vsr call get-gait --terrain spiky"
echo "[suite]      ros2 service call /vsr/repertoire/get_gait vsr_msgs/srv/GetGait \"{terrain: spiky}\""
wait
