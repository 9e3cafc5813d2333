#!/usr/bin/env bash
# End-to-end + interop: two sim nodes, the optimiser and the repertoire as separate processes, a
# Python Cyclone DDS peer as the only client (peer_suite.py). The store starts with a corrupt
# file; after the main phase the repertoire is SIGKILLed and restarted and must still serve the
# archive. Usage: run_suite.sh BIN_DIR (holding sim_node, optimiser_node, repertoire_node).
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then exec "$(dirname "$0")/in_netns.sh" "$0" "$@"; fi
source "$(dirname "$0")/common.sh"
BIN="$1"
EP="${VSR_EPISODE_S:-2.0}"
export VSR_EPISODE_S="$EP" VSR_SUITE_STATE="$WORK/state.json"
mkdir -p "$WORK/store"
echo '{"format": "vsr-repertoire-archive/1", "id": "broken", "archive": [' > "$WORK/store/broken.json"
RUN=170
start_node sim1 $RUN "$BIN/sim_node" --id 1 --ros-args -p rate:=4.0 -p episode_s:=$EP
P_sim1=$LAST_PID
start_node sim2 $RUN "$BIN/sim_node" --id 2 --ros-args -p episode_s:=$EP -p live:=false
P_sim2=$LAST_PID
start_node opt $RUN "$BIN/optimiser_node" --ros-args -p episode_s:=$EP -p discover_timeout_s:=20.0
P_opt=$LAST_PID
start_node optl $RUN "$BIN/optimiser_node" --ros-args -r __node:=optimiser_local -p in_process:=true -p episode_s:=$EP
P_optl=$LAST_PID
start_node rep $RUN "$BIN/repertoire_node" --ros-args -p store:="$WORK/store"
REP=$LAST_PID
rc=0
timeout 60 "$VSR_PYTHON" "$HERE/peer_suite.py" main || rc=$?
if grep -q "store: skipped.*broken.json" "$WORK/rep.err"; then echo "PASS corrupt-file: reported and skipped"
else echo "FAIL corrupt-file: not reported"; rc=1; fi
ls "$WORK/store" | sed 's/^/INFO store file: /'
# The peer's three Cyclone-style get_parameters to sim_2: one warning with a mapping hint, and
# ros2-client's own per-request warning ("GetParameter request error") not repeated.
n_hint=$(grep -c "get_parameters: cannot decode a request" "$WORK/sim2.err" || true)
n_raw=$(grep -c "GetParameter request error" "$WORK/sim2.err" || true)
if [[ $n_hint == 1 && $n_raw == 1 ]] && grep "get_parameters: cannot decode a request" "$WORK/sim2.err" | grep -q "mapping mismatch?"; then
  echo "PASS param-mismatch-logged-once: $(grep "get_parameters: cannot decode a request" "$WORK/sim2.err" | sed 's/\x1b\[[0-9;]*m//g; s/^.*WARN *//' | cut -c1-160)…"
else
  echo "FAIL param-mismatch-logged-once: $n_hint hint(s), $n_raw GetParameter request error line(s) in sim_2's log (want 1 and 1)"; rc=1
fi
kill -KILL "$REP" 2>/dev/null || true
wait "$REP" 2>/dev/null || true
start_node rep2 $RUN "$BIN/repertoire_node" --ros-args -p store:="$WORK/store"
P_rep2=$LAST_PID
timeout 60 "$VSR_PYTHON" "$HERE/peer_suite.py" restart || rc=$?
# Graceful shutdown: SIGTERM, exit status 0, a "stopping" line, within the timeout.
for n in sim1 sim2 opt optl rep2; do
  pid_var="P_$n"; node_rc=0
  timeout 20 tail --pid="${!pid_var}" -f /dev/null & tp=$!
  stop_node "${!pid_var}" || node_rc=$?
  wait $tp 2>/dev/null || true
  if [[ $node_rc == 0 ]] && grep -q "stopping (Terminate)" "$WORK/$n.err"; then echo "PASS shutdown-$n: exit 0 on SIGTERM"
  else echo "FAIL shutdown-$n: exit $node_rc"; rc=1; fi
done
for n in sim1 sim2 opt optl rep2; do
  if grep -q "panicked" "$WORK/$n.err"; then echo "FAIL $n: panicked"; rc=1; fi
done
if [[ $rc != 0 ]]; then for n in sim1 sim2 opt optl rep rep2; do show_log $n; done; fi
[[ -f "$WORK/state.json" ]] && echo "FIGURES $(cat "$WORK/state.json")"
exit $rc
