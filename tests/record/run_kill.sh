#!/usr/bin/env bash
# SIGKILLs the recorder (by its PID) mid-run while a Python listener also receives robot_state;
# `bag info` must then say the bag is unfinished, `bag recover` must rebuild it, every message
# must decode, and at most the last second before the kill may be missing.
# Usage: run_kill.sh BIN_DIR
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then exec "$(dirname "$0")/../interop/in_netns.sh" "$0" "$@"; fi
source "$(dirname "$0")/../interop/common.sh"
source "$(dirname "$0")/lib.sh"
BIN="$1"
need_python cyclonedds rosbags mcap mcap_ros2 numpy ruamel.yaml
rc=0
start_node sim 60 "$BIN/sim_node" --id 0 --ros-args -p publish_hz:=100.0
SIM=$LAST_PID
timeout 90 "$VSR_PYTHON" "$REC/peer_record.py" listen "$WORK/got.json" 14 30 > "$WORK/listen.out" 2>&1 &
LISTEN=$!
PIDS+=("$LISTEN")
start_node rec 60 "$BIN/recorder" --out "$WORK/bag"
REC_PID=$LAST_PID
sleep 7
KILL_NS=$(date +%s%N)
kill -KILL "$REC_PID"
wait "$REC_PID" 2>/dev/null || true
echo "INFO killed recorder $REC_PID at $KILL_NS"
wait "$LISTEN" || { echo "FAIL listener"; rc=1; }
stop_node "$SIM" || true
if out=$("$BIN/recorder" bag info "$WORK/bag" 2>&1); then
  echo "FAIL bag-info-before-recover: succeeded on a killed bag"; rc=1
else
  echo "PASS bag-info-before-recover: $out"
fi
"$BIN/recorder" bag recover "$WORK/bag" || { echo "FAIL recover"; rc=1; }
"$BIN/recorder" bag info "$WORK/bag" > "$WORK/info.txt" && echo "PASS bag-info-after-recover" || { echo "FAIL bag-info-after-recover"; rc=1; }
cat "$WORK/info.txt"
# Expected counts for check_bag.py from the recovered metadata (our reader), checked by three others.
"$VSR_PYTHON" - "$WORK/bag" "$WORK/expect.json" <<'PY' || rc=1
import json, sys, pathlib
from ruamel.yaml import YAML
m = YAML(typ="safe").load((pathlib.Path(sys.argv[1]) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
counts = {t["topic_metadata"]["name"]: t["message_count"] for t in m["topics_with_message_count"]}
json.dump({"counts": counts}, open(sys.argv[2], "w"))
print("INFO recovered counts", counts)
PY
timeout 120 "$VSR_PYTHON" "$REC/../bag/check_bag.py" "$WORK/bag" "$WORK/expect.json" || rc=1
timeout 60 "$VSR_PYTHON" "$REC/peer_record.py" kill "$WORK/bag" "$WORK/got.json" "$KILL_NS" || rc=1
if [[ $rc != 0 ]]; then show_log rec; cat "$WORK/listen.out"; fi
exit $rc
