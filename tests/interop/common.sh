# Shared by the interop runners (sourced). Sets up a Cyclone DDS config pinned to lo, the ROS
# environment of an rmw_cyclonedds_cpp peer, and helpers to start our node binaries in the
# background (PIDs kept, only those PIDs killed; every node also exits by itself via VSR_RUN_SECS).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VSR_PYTHON="${VSR_PYTHON:-$HERE/../../.venv/bin/python}"
WORK="$(mktemp -d /tmp/vsr-interop.XXXXXX)"
if [[ "${VSR_INTEROP_UNICAST:-0}" == 1 ]]; then
  cat > "$WORK/cyclone.xml" <<XML
<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces>
<AllowMulticast>false</AllowMulticast></General>
<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
<Peers><Peer address="localhost"/></Peers></Discovery></Domain></CycloneDDS>
XML
else
  cat > "$WORK/cyclone.xml" <<XML
<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces>
<AllowMulticast>true</AllowMulticast></General></Domain></CycloneDDS>
XML
fi
export CYCLONEDDS_URI="file://$WORK/cyclone.xml"
export RMW_IMPLEMENTATION=rmw_cyclonedds_cpp
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-17}"
if [[ -n "${VSR_INTEROP_RUST_LOG:-}" ]]; then export RUST_LOG="$VSR_INTEROP_RUST_LOG"; else unset RUST_LOG; fi
PIDS=()

cleanup() {
  local p
  for p in "${PIDS[@]:-}"; do
    [[ -n "$p" ]] && kill "$p" 2>/dev/null || true
  done
  for p in "${PIDS[@]:-}"; do
    [[ -n "$p" ]] && wait "$p" 2>/dev/null || true
  done
  if [[ "${VSR_KEEP_WORK:-0}" != 1 ]]; then rm -rf "$WORK"; fi
}
trap cleanup EXIT

# start_node LOGNAME RUN_SECS BINARY ARGS... : starts a node in the background; sets LAST_PID.
start_node() {
  local log="$1" secs="$2"; shift 2
  VSR_RUN_SECS="$secs" "$@" >"$WORK/$log.out" 2>"$WORK/$log.err" &
  LAST_PID=$!
  PIDS+=("$LAST_PID")
}

# stop_node PID : SIGTERM one node we started, wait for it; returns its exit code.
stop_node() {
  local pid="$1" rc=0
  kill -TERM "$pid" 2>/dev/null || true
  wait "$pid" || rc=$?
  return $rc
}

show_log() {
  echo "---- $1 (stderr, last 40 lines) ----"
  tail -n 40 "$WORK/$1.err" || true
}
