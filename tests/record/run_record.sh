#!/usr/bin/env bash
# Records a live run (a sim node publishing robot state, markers and /clock at its full rate,
# publish_hz 1000; evaluate calls from a
# Cyclone DDS peer, whose service events our server publishes), then opens the bag with rosbags
# (Reader, AnyReader) and mcap + mcap_ros2 (tests/bag/check_bag.py), expecting the counts the
# recorder reported. Then the same at 100 Hz with --humble --zstd. Usage: run_record.sh BIN_DIR
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then exec "$(dirname "$0")/../interop/in_netns.sh" "$0" "$@"; fi
source "$(dirname "$0")/../interop/common.sh"
source "$(dirname "$0")/lib.sh"
BIN="$1"
need_python cyclonedds rosbags mcap mcap_ros2 numpy ruamel.yaml
rc=0
one_run() {  # NAME VERSION DISTRO HZ EXTRA_RECORDER_ARGS...
  local name="$1" version="$2" distro="$3" hz="$4"; shift 4
  start_node "sim_$name" 60 "$BIN/sim_node" --id 0 --ros-args -p publish_hz:="$hz" -p episode_s:=5.0
  local sim=$LAST_PID
  start_node "rec_$name" 60 "$BIN/recorder" --out "$WORK/bag_$name" "$@"
  local rec=$LAST_PID
  sleep 2
  timeout 60 "$VSR_PYTHON" "$REC/peer_record.py" calls 3 || rc=1
  sleep 1
  stop_node "$rec" || { echo "FAIL recorder $name exit code"; rc=1; }
  stop_node "$sim" || true
  echo "INFO $name: $(summary_of "rec_$name")"
  "$VSR_PYTHON" "$REC/expect_from_summary.py" "$WORK/rec_$name.out" "$WORK/expect_$name.json" "$version" "$distro" || rc=1
  # The three calls are sequential: the server's REQUEST_RECEIVED (1) then RESPONSE_SENT (2) each.
  "$VSR_PYTHON" -c "
import json
p='$WORK/expect_$name.json'; e=json.load(open(p))
e['event_kinds']={'/vsr/sim_0/evaluate/_service_event': [1, 2, 1, 2, 1, 2]}
json.dump(e, open(p, 'w'))" || rc=1
  "$VSR_PYTHON" -c "
import json,sys
s=[json.loads(l) for l in open('$WORK/rec_$name.out') if l.startswith('{')][-1]
t=s['topics']
ok=t.get('/vsr/robot_state',0)>=100 and t.get('/vsr/markers',0)>=100 and t.get('/clock',0)>=100
print(('PASS' if ok else 'FAIL')+' $name-topics: robot_state/markers/clock recorded', t)
ev=t.get('/vsr/sim_0/evaluate/_service_event',0)
print(('PASS' if ev==6 else 'FAIL')+' $name-service-events: 3 calls -> %d events (REQUEST_RECEIVED+RESPONSE_SENT each)'%ev)
g=s['gaps_by_topic'].get('/vsr/robot_state',0)
print(('PASS' if g==0 else 'FAIL')+' $name-no-drops: robot_state gaps=%d'%g)
sys.exit(0 if ok and ev==6 and g==0 else 1)
" || rc=1
  timeout 120 "$VSR_PYTHON" "$REC/../bag/check_bag.py" "$WORK/bag_$name" "$WORK/expect_$name.json" || rc=1
  if "$BIN/recorder" bag info "$WORK/bag_$name" > "$WORK/info_$name.txt"; then
    grep -q "Topic: /vsr/robot_state" "$WORK/info_$name.txt" && echo "PASS $name-bag-info" || { echo "FAIL $name-bag-info"; rc=1; }
    cat "$WORK/info_$name.txt"
  else
    echo "FAIL $name-bag-info exit code"; rc=1
  fi
  if [[ $rc != 0 ]]; then show_log "rec_$name"; show_log "sim_$name"; fi
}
one_run jazzy 9 jazzy 1000.0
one_run humble 8 humble 100.0 --humble --zstd
grep -q "compression: zstd" "$WORK/info_humble.txt" && echo "PASS humble-zstd-chunks" || { echo "FAIL humble-zstd-chunks"; rc=1; }
exit $rc
