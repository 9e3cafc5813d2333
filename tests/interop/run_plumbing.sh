#!/usr/bin/env bash
# vsr-ros plumbing against Cyclone DDS: discovery, --ros-args, /clock, rosout, a service with the
# Cyclone mapping, undecodable requests survived and logged once per peer.
# Usage: run_plumbing.sh DEMO_BINARY
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then exec "$(dirname "$0")/in_netns.sh" "$0" "$@"; fi
source "$(dirname "$0")/common.sh"
BIN="$1"
cat > "$WORK/params.yaml" <<YAML
/**:
  ros__parameters:
    factor: 2
/vsr_interop/plumb:
  ros__parameters:
    factor: 3
YAML
start_node demo 40 "$BIN" --ros-args -r __ns:=/vsr_interop -r __node:=plumb \
  --params-file "$WORK/params.yaml" -p greeting:=bonjour --enclave /x --log-level info
DEMO=$LAST_PID
rc=0
timeout 60 "$VSR_PYTHON" "$HERE/peer_plumbing.py" || rc=$?
# The node must still be alive after the bad requests, and stop cleanly on SIGTERM.
if kill -0 "$DEMO" 2>/dev/null; then echo "PASS alive: node survived the bad requests"; else echo "FAIL alive: node died"; rc=1; fi
node_rc=0; stop_node "$DEMO" || node_rc=$?
if [[ $node_rc == 0 ]]; then echo "PASS shutdown: exit 0 on SIGTERM"; else echo "FAIL shutdown: exit $node_rc"; rc=1; fi
warns=$(grep -c "mapping mismatch?" "$WORK/demo.err" || true)
if [[ $warns -ge 1 && $warns -le 2 ]]; then echo "PASS badlog: $warns mapping-mismatch warning(s) for 2 bad peers"; else echo "FAIL badlog: $warns warnings"; rc=1; fi
grep -m1 "mapping mismatch?" "$WORK/demo.err" || true
if [[ $rc != 0 ]]; then show_log demo; fi
exit $rc
