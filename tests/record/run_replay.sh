#!/usr/bin/env bash
# Records a live run (with three evaluate calls from a Cyclone peer), then plays the bag back (sim
# node stopped) while a Python cyclonedds subscriber listens: it must receive the recorded
# robot_state and markers, same content, same order, same pace. Then, with a fresh sim node and a
# second recorder, `bag play --services` must send the three recorded requests to the live server
# (answered), and the second recorder must see each replayed call from both sides: the server's
# REQUEST_RECEIVED and RESPONSE_SENT, and the player's own client's REQUEST_SENT and
# RESPONSE_RECEIVED — exactly 3 of each kind, 12 events. Usage: run_replay.sh BIN_DIR
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then exec "$(dirname "$0")/../interop/in_netns.sh" "$0" "$@"; fi
source "$(dirname "$0")/../interop/common.sh"
source "$(dirname "$0")/lib.sh"
BIN="$1"
need_python cyclonedds rosbags mcap mcap_ros2 numpy ruamel.yaml
rc=0
start_node sim 60 "$BIN/sim_node" --id 0 --ros-args -p publish_hz:=50.0
SIM=$LAST_PID
start_node rec 60 "$BIN/recorder" --out "$WORK/bag"
REC_PID=$LAST_PID
sleep 2
timeout 60 "$VSR_PYTHON" "$REC/peer_record.py" calls 3 || rc=1
sleep 2
stop_node "$REC_PID" || { echo "FAIL recorder exit code"; rc=1; }
stop_node "$SIM" || true
echo "INFO recorded: $(summary_of rec)"
timeout 90 "$VSR_PYTHON" "$REC/peer_record.py" listen "$WORK/got.json" 60 3 > "$WORK/listen.out" 2>&1 &
LISTEN=$!
PIDS+=("$LISTEN")
wait_file "$WORK/got.json.ready" 30
start_node play 60 "$BIN/recorder" bag play "$WORK/bag" --delay 1 --wait-for-subscribers --clock
PLAY=$LAST_PID
wait "$PLAY" || { echo "FAIL player exit code"; rc=1; }
echo "INFO player: $(grep '^{' "$WORK/play.out" | tail -n 1)"
wait "$LISTEN" || { echo "FAIL listener"; rc=1; }
cat "$WORK/listen.out"
timeout 60 "$VSR_PYTHON" "$REC/peer_record.py" replay "$WORK/bag" "$WORK/got.json" || rc=1

# Phase 2: the recorded service requests, to a live server.
start_node sim2 60 "$BIN/sim_node" --id 0 --ros-args -p live:=false
SIM2=$LAST_PID
start_node rec2 60 "$BIN/recorder" --out "$WORK/bag2"
REC2=$LAST_PID
sleep 1
start_node play2 60 "$BIN/recorder" bag play "$WORK/bag" --services --topics /vsr/sim_0/evaluate --delay 2
wait "$LAST_PID" || { echo "FAIL player (services) exit code"; rc=1; }
sleep 1
stop_node "$REC2" || { echo "FAIL recorder 2 exit code"; rc=1; }
stop_node "$SIM2" || true
P2="$(grep '^{' "$WORK/play2.out" | tail -n 1)"
R2="$(summary_of rec2)"
echo "INFO player (services): $P2"
echo "INFO recorder 2: $R2"
"$VSR_PYTHON" - "$P2" "$R2" <<'PY' || rc=1
import json, sys
p, r = json.loads(sys.argv[1]), json.loads(sys.argv[2])
ok1 = p["service_requests"] == 3 and p["service_responses"] == 3 and p["published"] == 0
print(("PASS" if ok1 else "FAIL") + f" replay-service-requests: sent {p['service_requests']}, answered {p['service_responses']}, topic messages {p['published']}")
ev = r["topics"].get("/vsr/sim_0/evaluate/_service_event", 0)
ok2 = ev == 12
print(("PASS" if ok2 else "FAIL") + f" replayed-requests-reach-the-server: {ev} service events recorded (want 12: "
      "3 calls x REQUEST_SENT + RESPONSE_RECEIVED from the player's client, REQUEST_RECEIVED + RESPONSE_SENT from the server)")
sys.exit(0 if ok1 and ok2 else 1)
PY
# The same, event by event, read back by rosbags from the second bag.
"$VSR_PYTHON" "$REC/expect_from_summary.py" "$WORK/rec2.out" "$WORK/expect2.json" || rc=1
"$VSR_PYTHON" - "$WORK/expect2.json" <<'PY' || rc=1
import json, sys
e = json.load(open(sys.argv[1]))
ev = "/vsr/sim_0/evaluate/_service_event"
e["event_kind_counts"] = {ev: {"0": 3, "1": 3, "2": 3, "3": 3}}
e["complete_calls"] = {ev: 3}
json.dump(e, open(sys.argv[1], "w"))
PY
if timeout 120 "$VSR_PYTHON" "$REC/../bag/check_bag.py" "$WORK/bag2" "$WORK/expect2.json" > "$WORK/check2.out"; then
  echo "PASS replayed-calls-client-and-server-events: $(grep -c '^PASS' "$WORK/check2.out") checks"
else
  echo "FAIL replayed-calls-client-and-server-events:"; cat "$WORK/check2.out"; rc=1
fi
grep -E "event kind counts|calls have all four" "$WORK/check2.out" || true
if [[ $rc != 0 ]]; then show_log rec; show_log play; show_log play2; show_log rec2; fi
exit $rc
