#!/usr/bin/env bash
# SIGKILLs the recorder (by its PID) mid-run while a Python listener also receives robot_state;
# `bag info` must then say, in one line and with exit code 2, that the bag is unfinished and
# `vsr bag recover` rebuilds it; `bag recover` must rebuild it, every message must decode, and at
# most the last second before the kill may be missing. Then the other ways a recording and a
# replay end: SIGINT (Ctrl-C) closes a recorder cleanly (the bag reads without recover),
# `bag play --loop` plays the bag again and again until SIGINT, and `bag play --clock` at a tiny
# --rate starts at once and stops at once (clock ticks are not planned ahead).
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
code=0; out=$("$BIN/recorder" bag info "$WORK/bag" 2>&1) || code=$?
if [[ $code == 0 ]]; then
  echo "FAIL bag-info-before-recover: succeeded on a killed bag"; rc=1
elif [[ $code == 2 && $(printf '%s\n' "$out" | wc -l) == 1 && "$out" == "error: "*"metadata.yaml"*"vsr bag recover"* \
        && "$out" != *panicked* ]]; then
  echo "PASS bag-info-before-recover: exit 2, one line: $out"
else
  echo "FAIL bag-info-before-recover: exit $code, want 2 and one line naming metadata.yaml and vsr bag recover: $out"; rc=1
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

# SIGINT (what Ctrl-C sends) closes the recorder cleanly: exit 0, and the bag reads as it is.
start_node sim2 60 "$BIN/sim_node" --id 0 --ros-args -p publish_hz:=50.0
SIM2=$LAST_PID
start_node rec_int 60 "$BIN/recorder" --out "$WORK/bag_int"
REC_INT=$LAST_PID
sleep 4
kill -INT "$REC_INT"
code=0; wait "$REC_INT" || code=$?
stop_node "$SIM2" || true
S_INT="$(summary_of rec_int)"
echo "INFO SIGINT recorder: $S_INT"
if [[ $code == 0 && "$S_INT" == *'"stop":"Interrupt"'* && -f "$WORK/bag_int/metadata.yaml" ]] \
   && "$BIN/recorder" bag info "$WORK/bag_int" > "$WORK/info_int.txt" 2>&1; then
  echo "PASS sigint-closes-the-bag: exit 0, stop Interrupt, bag info reads it without recover"
else
  echo "FAIL sigint-closes-the-bag: exit $code, summary $S_INT: $(cat "$WORK/info_int.txt")"; rc=1
fi
"$VSR_PYTHON" "$REC/expect_from_summary.py" "$WORK/rec_int.out" "$WORK/expect_int.json" || rc=1
timeout 120 "$VSR_PYTHON" "$REC/../bag/check_bag.py" "$WORK/bag_int" "$WORK/expect_int.json" > "$WORK/check_int.out" \
  && echo "PASS sigint-bag-read-by-rosbags-and-mcap: $(grep -c '^PASS' "$WORK/check_int.out") checks" \
  || { echo "FAIL sigint-bag-read-by-rosbags-and-mcap:"; cat "$WORK/check_int.out"; rc=1; }

# bag play --loop: ~4 s of bag at rate 10 is a pass every ~0.4 s; SIGINT after 4 s.
N_INT=$("$VSR_PYTHON" -c 'import json,sys; print(json.loads(sys.argv[1])["messages"])' "$S_INT")
start_node loop 60 "$BIN/recorder" bag play "$WORK/bag_int" --loop --rate 10
LOOP=$LAST_PID
sleep 4
kill -INT "$LOOP"
code=0; wait "$LOOP" || code=$?
P_LOOP="$(grep '^{' "$WORK/loop.out" | tail -n 1 || true)"; [[ -n "$P_LOOP" ]] || P_LOOP='{}'
echo "INFO loop player: $P_LOOP"
"$VSR_PYTHON" - "$code" "$P_LOOP" "$N_INT" <<'PY' || rc=1
import json, sys
code, p, n = int(sys.argv[1]), json.loads(sys.argv[2]), int(sys.argv[3])
loops, pub = p.get("loops", 0), p.get("published", 0)
ok = code == 0 and loops >= 2 and pub >= loops * n
print(("PASS" if ok else "FAIL") + f" bag-play-loop: exit {code}, {loops} full passes, {pub} messages published "
      f"(>= 2 passes of {n}), stopped by SIGINT")
sys.exit(0 if ok else 1)
PY

# bag play --clock at a tiny rate: nothing is planned ahead (was: ~1e12 ticks in one Vec).
start_node tiny 60 "$BIN/recorder" bag play "$WORK/bag_int" --rate 1e-9 --clock
TINY=$LAST_PID
t0=$(date +%s%N)
sleep 3
t_int=$(date +%s%N)
kill -INT "$TINY"
code=0; wait "$TINY" || code=$?
t1=$(date +%s%N)
P_TINY="$(grep '^{' "$WORK/tiny.out" | tail -n 1 || true)"; [[ -n "$P_TINY" ]] || P_TINY='{}'
echo "INFO tiny-rate player: $P_TINY"
"$VSR_PYTHON" - "$code" "$P_TINY" "$(( (t1 - t_int) / 1000000 ))" "$(( (t1 - t0) / 1000000 ))" <<'PY' || rc=1
import json, sys
code, p, stop_ms, total_ms = int(sys.argv[1]), json.loads(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
ticks = p.get("clock_ticks", 0)
# 40 Hz for ~3 s, less the player's start-up
ok = code == 0 and 20 <= ticks <= 200 and stop_ms < 3000
print(("PASS" if ok else "FAIL") + f" bag-play-tiny-rate-clock: exit {code}, {ticks} clock ticks in {total_ms} ms, "
      f"stopped {stop_ms} ms after SIGINT")
sys.exit(0 if ok else 1)
PY
if [[ $rc != 0 ]]; then show_log rec; cat "$WORK/listen.out"; show_log rec_int; show_log loop; show_log tiny; fi
exit $rc
