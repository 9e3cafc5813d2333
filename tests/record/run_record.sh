#!/usr/bin/env bash
# Records a live run (a sim node publishing robot state, markers and /clock at its full rate,
# publish_hz 1000; evaluate calls from a Cyclone DDS peer, whose service events our server
# publishes, and one from `vsr call`, our client, which publishes the client side too), then
# opens the bag with rosbags (Reader, AnyReader) and mcap + mcap_ros2 (tests/bag/check_bag.py),
# expecting the counts the recorder reported and the server's service events of each call,
# exactly (`vsr call`'s own client-side events are printed, not required: a client that lives for
# one call can finish before a running recorder has matched its new event writer; the player's
# client-side events are required exactly in run_replay.sh). The
# jazzy run also has a latched /vsr/terrain report published before the recorder starts (the
# recorder must still get it, as from `vsr launch`) and a volatile one during the run (as from
# `vsr call report-terrain`): each recorded once. Then the same at 100 Hz with --humble --zstd.
# Usage: run_record.sh BIN_DIR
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
  local sim=$LAST_PID terrain=""
  if [[ $name == jazzy ]]; then
    # A latched terrain report that exists before the recorder does.
    timeout 90 "$VSR_PYTHON" "$REC/peer_record.py" terrain "$WORK/terrain.ready" "$WORK/terrain.go" 80 \
      > "$WORK/terrain.out" 2>&1 &
    terrain=$!
    PIDS+=("$terrain")
    wait_file "$WORK/terrain.ready" 30 || rc=1
    sleep 1
  fi
  start_node "rec_$name" 60 "$BIN/recorder" --out "$WORK/bag_$name" "$@"
  local rec=$LAST_PID
  sleep 2
  timeout 60 "$VSR_PYTHON" "$REC/peer_record.py" calls 3 || rc=1
  if [[ $name == jazzy ]]; then
    # Our own client: REQUEST_SENT and RESPONSE_RECEIVED from `vsr call` as well.
    if timeout 90 "$BIN/vsr" call evaluate --sim 0 --terrain flat --duration 0.5 \
        --genes 0.87,0.77,0.18,0.10,0.41 --timeout 60 > "$WORK/vsr_call.out" 2>&1; then
      echo "PASS $name-vsr-call-evaluate"
    else
      echo "FAIL $name-vsr-call-evaluate: $(tail -n 3 "$WORK/vsr_call.out")"; rc=1
    fi
    touch "$WORK/terrain.go"
    wait "$terrain" || { echo "FAIL terrain peer"; rc=1; }
    cat "$WORK/terrain.out"
  fi
  sleep 1
  stop_node "$rec" || { echo "FAIL recorder $name exit code"; rc=1; }
  stop_node "$sim" || true
  echo "INFO $name: $(summary_of "rec_$name")"
  "$VSR_PYTHON" "$REC/expect_from_summary.py" "$WORK/rec_$name.out" "$WORK/expect_$name.json" "$version" "$distro" || rc=1
  # Cyclone's three calls are sequential: the server's REQUEST_RECEIVED (1) then RESPONSE_SENT (2)
  # each (Cyclone publishes no events). In the jazzy run `vsr call` adds a call with all four:
  # REQUEST_SENT (0) and RESPONSE_RECEIVED (3) from our client, 1 and 2 from the server.
  "$VSR_PYTHON" - "$WORK/expect_$name.json" "$name" <<'PY' || rc=1
import json, sys
p, name = sys.argv[1], sys.argv[2]
e = json.load(open(p))
ev = '/vsr/sim_0/evaluate/_service_event'
if name == 'jazzy':
    e['event_kind_counts'] = {ev: {'1': 4, '2': 4}}
    e['first'] = {'/vsr/terrain': {'terrain': 'spiky'}}
else:
    e['event_kinds'] = {ev: [1, 2, 1, 2, 1, 2]}
json.dump(e, open(p, 'w'))
PY
  "$VSR_PYTHON" - "$WORK/rec_$name.out" "$name" <<'PY' || rc=1
import json, sys
name = sys.argv[2]
s = [json.loads(l) for l in open(sys.argv[1]) if l.startswith('{')][-1]
t = s['topics']
ok = t.get('/vsr/robot_state', 0) >= 100 and t.get('/vsr/markers', 0) >= 100 and t.get('/clock', 0) >= 100
print(('PASS' if ok else 'FAIL') + f' {name}-topics: robot_state/markers/clock recorded', t)
ev = t.get('/vsr/sim_0/evaluate/_service_event', 0)
if name == 'jazzy':
    # 4 calls' REQUEST_RECEIVED + RESPONSE_SENT, plus 0-2 of vsr call's REQUEST_SENT/RESPONSE_RECEIVED
    ok_ev = 8 <= ev <= 10
    print(('PASS' if ok_ev else 'FAIL') + f' {name}-service-events: {ev} events: 8 server-side (REQUEST_RECEIVED + '
          'RESPONSE_SENT of 3 Cyclone calls and 1 vsr call; exact kinds checked by check_bag.py)')
    print(f'INFO {name}: vsr call client-side events recorded: {ev - 8} of 2')
else:
    ok_ev = ev == 6
    print(('PASS' if ok_ev else 'FAIL') + f' {name}-service-events: 3 calls -> {ev} events '
          '(REQUEST_RECEIVED + RESPONSE_SENT each)')
g = s['gaps_by_topic'].get('/vsr/robot_state', 0)
print(('PASS' if g == 0 else 'FAIL') + f' {name}-no-drops: robot_state gaps={g}')
ok_t = True
if name == 'jazzy':
    n = t.get('/vsr/terrain', 0)
    ok_t = n == 2
    print(('PASS' if ok_t else 'FAIL') + f' {name}-latched-terrain: /vsr/terrain recorded {n} times, want 2 '
          '(the latched report published before the recorder started, then a volatile one)')
sys.exit(0 if ok and ok_ev and g == 0 and ok_t else 1)
PY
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
