#!/usr/bin/env bash
# The Fast DDS scenario: sim node 1, the optimiser and the repertoire as separate processes with the
# Enhanced mapping (RMW_IMPLEMENTATION=rmw_fastrtps_cpp, or unset with VSR_FASTDDS_RMW=unset), the
# Fast DDS peer (peer.cpp) as a client of theirs and a server of its own, and a Rust (vsr-ros /
# ros2-client) client of the peer's server. Runs in a private network namespace with loopback only.
# Usage: run.sh BIN_DIR PEER CALL_EXE
#   BIN_DIR holds sim_node, optimiser_node and repertoire_node; CALL_EXE is the test binary of
#   nodes/tests/fastdds.rs, which, re-entered with VSR_FASTDDS_ROLE=client, is that Rust client.
# Prints PASS/FAIL lines; exits non-zero if any check failed.
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then
  export VSR_IN_NETNS=1
  exec unshare -n -- "$0" "$@"
fi
# Only lo exists here. Fast DDS and RustDDS discover each other by SPDP multicast, so lo needs
# multicast and a route for it.
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo 2>/dev/null || true

BIN="$1"
PEER="$2"
CALL_EXE="$3"
EP=1.0
WORK="$(mktemp -d /tmp/vsr-fastdds.XXXXXX)"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-29}"
unset VSR_SERVICE_MAPPING RUST_LOG
if [[ "${VSR_FASTDDS_RMW:-rmw_fastrtps_cpp}" == unset ]]; then
  unset RMW_IMPLEMENTATION
  echo "INFO RMW_IMPLEMENTATION unset (the ROS default)"
else
  export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
  echo "INFO RMW_IMPLEMENTATION=$RMW_IMPLEMENTATION"
fi

PIDS=()
cleanup() {
  local p
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && kill "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && wait "$p" 2>/dev/null || true; done
  [[ "${VSR_KEEP_WORK:-0}" == 1 ]] || rm -rf "$WORK"
}
trap cleanup EXIT
# start LOG CMD... : in the background, output to $WORK/LOG.{out,err}; every node also stops by
# itself after VSR_RUN_SECS. Sets LAST.
start() {
  local log="$1"; shift
  VSR_RUN_SECS=200 "$@" >"$WORK/$log.out" 2>"$WORK/$log.err" &
  LAST=$!
  PIDS+=("$LAST")
}
rc=0
pass() { echo "PASS $*"; }
fail() { echo "FAIL $*"; rc=1; }

mkdir -p "$WORK/store"
start sim "$BIN/sim_node" --id 1 --ros-args -p rate:=4.0 -p episode_s:=$EP
P_sim=$LAST
# A second sim node with the Cyclone mapping, out of the optimiser's way (/cyc, not /vsr/sim_*):
# its parameter services must still answer the Enhanced peer.
RMW_IMPLEMENTATION=rmw_cyclonedds_cpp start sim2 "$BIN/sim_node" --id 2 \
  --ros-args -r __ns:=/cyc -p episode_s:=$EP -p live:=false
P_sim2=$LAST
start opt "$BIN/optimiser_node" --ros-args -p episode_s:=$EP -p discover_timeout_s:=30.0
P_opt=$LAST
start rep "$BIN/repertoire_node" --ros-args -p store:="$WORK/store"
P_rep=$LAST
# wait_for FILE PATTERN SECS : until PATTERN appears in FILE (bounded).
wait_for() {
  local end=$((SECONDS + $3))
  until grep -q "$2" "$1" 2>/dev/null; do
    (( SECONDS < end )) || return 1
    sleep 0.2
  done
}
# The peer joins once the nodes are up, as `ros2 service call` would. Observed here: when the
# Fast DDS participant starts in the same instant as the RustDDS participants, some endpoint
# matches never happen (about half the runs on a loaded machine); a late joiner matches.
for n in sim:"sim node up" sim2:"sim node up" opt:"optimiser up" rep:"repertoire up"; do
  wait_for "$WORK/${n%%:*}.err" "${n#*:}" 60 || fail "start-${n%%:*}: no '${n#*:}' within 60 s"
done
sleep 2  # the Spinner creates the parameter services just after the "up" line
peer_rc=0
timeout 240 "$PEER" $EP > "$WORK/peer.out" 2>&1 &
P_peer=$!
PIDS+=("$P_peer")
# Ours as a client of the peer's GetGait server (/fastdds_peer/get_gait); started once the
# peer's server exists (the same late-joiner rule).
wait_for "$WORK/peer.out" "INFO server up" 30 || fail "peer: no 'server up' within 30 s"
sleep 2
start call env VSR_FASTDDS_ROLE=client "$CALL_EXE" --exact fastdds_peer_against_nodes_rmw_fastrtps --nocapture --test-threads=1
P_call=$LAST
wait "$P_peer" || peer_rc=$?
cat "$WORK/peer.out"
[[ $peer_rc == 0 ]] || fail "peer: exit status $peer_rc"

# The Rust client (vsr-ros / ros2-client, Enhanced) got the Fast DDS server's answer.
call_rc=0
timeout 30 tail --pid="$P_call" -f /dev/null || true
wait "$P_call" || call_rc=$?
if [[ $call_rc == 0 ]] && grep -q '"source": "fastdds"' "$WORK/call.out" \
   && grep -q '"archive_id": "fastdds-spiky"' "$WORK/call.out" && grep -q '"fitness": 4.25' "$WORK/call.out"; then
  pass "rust-client: got the Fast DDS server's reply (source fastdds, archive fastdds-spiky, fitness 4.25)"
else
  fail "rust-client: exit $call_rc, output: $(tr -d '\n' < "$WORK/call.out" | head -c 400) $(tail -n 3 "$WORK/call.err")"
fi

# The nodes really ran the Enhanced mapping.
for n in sim opt rep; do
  if grep -q "mapping Enhanced" "$WORK/$n.err"; then pass "mapping-$n: Enhanced"
  else fail "mapping-$n: no 'mapping Enhanced' in its log"; fi
done
if grep -q "mapping Cyclone" "$WORK/sim2.err"; then pass "mapping-sim2: Cyclone"
else fail "mapping-sim2: no 'mapping Cyclone' in its log"; fi

# The three Cyclone-style requests: exactly one warning, naming the mapping.
n_warn=$(grep -c "cannot decode a request" "$WORK/rep.err" || true)
if [[ $n_warn == 1 ]] && grep "cannot decode a request" "$WORK/rep.err" | grep -q "mapping mismatch"; then
  pass "mismatch-logged-once: $(grep "cannot decode a request" "$WORK/rep.err" | sed 's/\x1b\[[0-9;]*m//g; s/^.*WARN *//')"
else
  fail "mismatch-logged-once: $n_warn warnings in the repertoire's log (want 1, with a mapping hint)"
fi

# The peer's three Cyclone-style get_parameters to /cyc/sim_2 (ros2-client's parameter services
# are Enhanced only): one warning with a mapping hint, ros2-client's own per-request warning
# ("GetParameter request error") not repeated.
n_hint=$(grep -c "get_parameters: cannot decode a request" "$WORK/sim2.err" || true)
n_raw=$(grep -c "GetParameter request error" "$WORK/sim2.err" || true)
if [[ $n_hint == 1 && $n_raw == 1 ]] && grep "get_parameters: cannot decode a request" "$WORK/sim2.err" | grep -q "mapping mismatch?"; then
  pass "param-mismatch-logged-once: $(grep "get_parameters: cannot decode a request" "$WORK/sim2.err" | sed 's/\x1b\[[0-9;]*m//g; s/^.*WARN *//' | cut -c1-160)..."
else
  fail "param-mismatch-logged-once: $n_hint hint(s), $n_raw 'GetParameter request error' line(s) in sim2's log (want 1 and 1)"
fi

# Nobody died: every node still running, none panicked; then a clean SIGTERM.
for n in sim sim2 opt rep; do
  v="P_$n"
  if kill -0 "${!v}" 2>/dev/null && ! grep -q panicked "$WORK/$n.err"; then pass "alive-$n"
  else fail "alive-$n: the node is gone or panicked"; fi
done
for n in sim sim2 opt rep; do
  v="P_$n"; kill -TERM "${!v}" 2>/dev/null || true
  timeout 20 tail --pid="${!v}" -f /dev/null || true
  wait "${!v}" 2>/dev/null || true
done
if [[ $rc != 0 ]]; then
  for n in sim sim2 opt rep call; do echo "---- $n (stderr, last 30 lines) ----"; tail -n 30 "$WORK/$n.err" || true; done
fi
exit $rc
