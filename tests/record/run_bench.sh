#!/usr/bin/env bash
# Recorder throughput: a sim node publishing robot state (and markers, /clock) at full rate
# (publish_hz 1000, the node's maximum) for DURATION s (default 10); prints messages/s and MB/s
# from the recorder's summary and fails on any write error and on any dropped message
# (sequence-number gap) on every reliable topic it recorded — the reliability of each is read from
# the bag's own metadata.yaml (the publishers' offered QoS); every DDS sample carries a sequence
# number, so every topic is checked. Gaps on best-effort topics (/clock) are printed, not failed.
# VSR_BENCH_SIMS=N runs N sim nodes on the same topics (only the first publishes /clock).
# Usage: run_bench.sh BIN_DIR [DURATION]
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then exec "$(dirname "$0")/../interop/in_netns.sh" "$0" "$@"; fi
source "$(dirname "$0")/../interop/common.sh"
source "$(dirname "$0")/lib.sh"
BIN="$1"
DUR="${2:-10}"
need_python json ruamel.yaml
SIMS=()
for ((k = 0; k < ${VSR_BENCH_SIMS:-1}; k++)); do
  start_node "sim$k" 120 "$BIN/sim_node" --id "$k" --ros-args -p publish_hz:=1000.0 -p publish_clock:=$([[ $k == 0 ]] && echo true || echo false)
  SIMS+=("$LAST_PID")
done
sleep 1
start_node rec 120 "$BIN/recorder" --out "$WORK/bag" --duration "$DUR" --no-discovery
REC_PID=$LAST_PID
rc=0
wait "$REC_PID" || { echo "FAIL recorder exit code"; rc=1; }
for p in "${SIMS[@]}"; do stop_node "$p" || true; done
S="$(summary_of rec)"
"$VSR_PYTHON" - "$S" "$WORK/bag/metadata.yaml" <<'PY' || rc=1
import json, sys
from ruamel.yaml import YAML
s = json.loads(sys.argv[1])
secs = s["seconds"]
n, b = s["messages"], s["bytes"]
rs = s["topics"].get("/vsr/robot_state", 0)
gaps = s["gaps_by_topic"]
print(f"BENCH recorder: {n} messages in {secs:.2f} s = {n / secs:.0f} msg/s, {b / secs / 1e6:.2f} MB/s "
      f"(robot_state {rs / secs:.0f} msg/s); gaps {gaps}, write errors {s['write_errors']}")
meta = YAML(typ="safe").load(open(sys.argv[2]))["rosbag2_bagfile_information"]
reliability = {}
for t in meta["topics_with_message_count"]:
    m = t["topic_metadata"]
    q = m["offered_qos_profiles"]
    q = YAML(typ="safe").load(q) if isinstance(q, str) else q
    reliability[m["name"]] = {str(p.get("reliability")) for p in q or []}
ok = rs > 0 and s["write_errors"] == 0
for topic in sorted(s["topics"]):
    rel = reliability.get(topic, set())
    g = gaps.get(topic, 0)
    if rel == {"reliable"} or rel == {"1"}:
        good = g == 0
        ok = ok and good
        print(("PASS" if good else "FAIL") + f" bench-no-gaps {topic}: reliable, {s['topics'][topic]} messages, {g} lost")
    else:
        print(f"INFO {topic}: {'/'.join(sorted(rel)) or 'unknown'} QoS, {s['topics'][topic]} messages, {g} lost (not a failure)")
print(("PASS" if ok else "FAIL") + " bench-zero-drops: every reliable topic recorded without sequence gaps, no write error")
sys.exit(0 if ok else 1)
PY
exit $rc
