#!/usr/bin/env bash
# End-to-end test of `vsr launch` in a fresh network namespace (only lo; no packet leaves the host).
#
#   tests/launch/run_e2e.sh VSR_BIN LAUNCH_CMD...
#
# LAUNCH_CMD is the command that runs `vsr launch` (e.g. `VSR_BIN launch`). Steps: launch on a fresh
# store with a small bootstrap (its progress lines shown); wait for "serving"; get_gait for flat and
# spiky (from archives) and valley (no archive: transfer); SIGKILL the sim_2 child and check the
# launcher reports and restarts it; SIGINT (what Ctrl-C sends) the launcher and check every child
# stopped and the bag was closed; read the bag with rosbags, with the service events of the calls
# made (the test's three get_gait, the launcher's two bootstrap optimise). Then launch again on the
# same store with --duration, recording: it bootstraps nothing, --duration ends it, and its bag was
# closed cleanly (`vsr bag info` reads it, no recover needed) and reads in rosbags. Last, a launch
# SIGKILLed once it serves: its children stop by themselves.
# Prints PASS/FAIL lines; exit status 0 only if all passed.
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then
  export VSR_IN_NETNS=1
  exec unshare -n -- "$0" "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo 2>/dev/null || true

VSR="$1"; shift
LAUNCH=("$@")
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VSR_PYTHON="${VSR_PYTHON:-$HERE/../../.venv/bin/python}"
WORK="$(mktemp -d /tmp/vsr-launch-e2e.XXXXXX)"
export ROS_DOMAIN_ID=23
# What a user sees: the nodes' own log filter (RUST_LOG unset) unless VSR_TEST_RUST_LOG is given.
if [[ -n "${VSR_TEST_RUST_LOG:-}" ]]; then export RUST_LOG="$VSR_TEST_RUST_LOG"; else unset RUST_LOG; fi
FAILS=0 LPID=""
pass() { echo "PASS $*"; }
fail() { echo "FAIL $*"; FAILS=$((FAILS + 1)); }
cleanup() {
  if [[ -n "$LPID" ]] && kill -0 "$LPID" 2>/dev/null; then
    kill -TERM "$LPID" 2>/dev/null || true
    sleep 12
    kill -KILL "$LPID" 2>/dev/null || true
  fi
  [[ -n "$LPID" ]] && wait "$LPID" 2>/dev/null || true
  if [[ $FAILS -gt 0 || "${VSR_KEEP_WORK:-0}" == 1 ]]; then
    echo "---- launch log (last 60 lines; work dir $WORK) ----"; tail -n 60 "$WORK/launch.log" || true
  fi
  [[ "${VSR_KEEP_WORK:-0}" == 1 ]] || rm -rf "$WORK"
}
trap cleanup EXIT
[[ -x "$VSR_PYTHON" ]] || { echo "FAIL python for rosbags not found: $VSR_PYTHON (set VSR_PYTHON)"; exit 1; }

# wait_log PATTERN SECS : waits for a line in the launch log while the launcher runs.
wait_log() {
  local t=0
  while ! grep -q -- "$1" "$WORK/launch.log" 2>/dev/null; do
    if ! kill -0 "$LPID" 2>/dev/null; then return 1; fi
    sleep 0.5; t=$((t + 1))
    if [[ $t -ge $(($2 * 2)) ]]; then return 1; fi
  done
  return 0
}

cd "$WORK"
t0=$(date +%s)
"${LAUNCH[@]}" --duration 400 --bootstrap-budget 40 --bootstrap-batch 20 --episode 3 \
  --store "$WORK/store" --bags "$WORK/bags" --grace 10 >"$WORK/launch.log" 2>&1 &
LPID=$!
if wait_log "serving: the suite is up" 300; then
  pass "launch reached serving in $(($(date +%s) - t0)) s"
else
  fail "launch did not reach serving"; exit 1
fi
grep -q "bootstrapping: flat, spiky" "$WORK/launch.log" && pass "bootstrap of flat and spiky on a fresh store" \
  || fail "no bootstrap line for flat, spiky"
grep -q "bootstrap flat: done" "$WORK/launch.log" && grep -q "bootstrap spiky: done" "$WORK/launch.log" \
  && pass "both bootstrap runs finished" || fail "bootstrap runs did not both finish"
# Progress: not a terminal here, so plain lines ("bootstrap T: N/40 evaluations, best …").
progress=$(grep -cE "bootstrap (flat|spiky): [0-9]+/40 evaluations, best" "$WORK/launch.log" || true)
grep -qE "bootstrap flat: [0-9]+/40 evaluations, best" "$WORK/launch.log" \
  && grep -qE "bootstrap spiky: [0-9]+/40 evaluations, best" "$WORK/launch.log" \
  && pass "bootstrap progress shown ($progress progress lines)" || fail "no bootstrap progress lines"
grep -q "vsr call get-gait --terrain spiky" "$WORK/launch.log" \
  && grep -q 'ros2 service call /vsr/repertoire/get_gait vsr_msgs/srv/GetGait "{terrain: spiky}"' "$WORK/launch.log" \
  && pass "prints how to call it" || fail "call instructions missing"
n=$(ls "$WORK/store" | grep -c '\.json$' || true)
[[ "$n" == 2 ]] && pass "store has 2 archives" || fail "store has $n archives"

for spec in flat:archive spiky:archive valley:transfer; do
  terrain="${spec%%:*}" want="${spec##*:}"
  if out=$("$VSR" call get-gait --terrain "$terrain" --json --timeout 120 2>"$WORK/call-$terrain.err"); then
    src=$(printf '%s' "$out" | "$VSR_PYTHON" -c 'import json,sys; r=json.load(sys.stdin); print(r["source"] if r["ok"] and len(r["elite"]["gait"]["genes"])==5 else "bad")')
    [[ "$src" == "$want" ]] && pass "get_gait $terrain -> source $src" || fail "get_gait $terrain -> $src (want $want): $out"
  else
    fail "get_gait $terrain: no answer ($(tail -n 3 "$WORK/call-$terrain.err"))"
  fi
done

# A crashed child is reported and restarted.
pid=$(sed -n 's/.*\[launch\] started sim_2 (pid \([0-9]*\)).*/\1/p' "$WORK/launch.log" | tail -n 1)
if [[ -n "$pid" ]] && kill -KILL "$pid"; then
  if wait_log "sim_2 exited unexpectedly" 10 && wait_log "restarting in" 5; then
    pass "killed sim_2 (pid $pid): reported"
  else
    fail "killed sim_2 (pid $pid): not reported"
  fi
  t=0
  while [[ $(grep -c "started sim_2 (pid" "$WORK/launch.log") -lt 2 && $t -lt 20 ]]; do sleep 0.5; t=$((t + 1)); done
  [[ $(grep -c "started sim_2 (pid" "$WORK/launch.log") -ge 2 ]] && pass "sim_2 restarted" || fail "sim_2 not restarted"
else
  fail "no sim_2 pid in the log"
fi
sleep 2

# SIGINT (what Ctrl-C sends; SIGTERM is handled alike) stops every child and closes the bag.
PIDS=$(sed -n 's/.*\[launch\] started [a-z_0-9]* (pid \([0-9]*\)).*/\1/p' "$WORK/launch.log")
kill -INT "$LPID"
rc=0; wait "$LPID" || rc=$?
LPID=""
[[ $rc == 0 ]] && pass "launcher exited 0 on SIGINT" || fail "launcher exit status $rc on SIGINT"
alive=""
for p in $PIDS; do kill -0 "$p" 2>/dev/null && alive="$alive $p"; done
[[ -z "$alive" ]] && pass "no child left running" || fail "children still running:$alive"
grep -q "bag closed" "$WORK/launch.log" && pass "bag closed" || fail "no 'bag closed' line"
bag=$(ls -d "$WORK"/bags/*/ 2>/dev/null | head -n 1)
summary=$(sed -n 's/^\[recorder\] \({.*"messages".*}\)$/\1/p' "$WORK/launch.log" | head -n 1)
# The calls this run made, both sides of each: three get_gait from the test (`vsr call`, which
# waits for the recorder to match its event writer and to acknowledge its events) and the
# launcher's two bootstrap optimise calls.
EXPECT1='{"nonempty": ["/vsr/robot_state", "/clock", "/vsr/optimisation_progress"], "latched": true,
  "server_calls": {"/vsr/repertoire/get_gait": 3, "/vsr/optimiser/optimise": 2},
  "client_calls": {"/vsr/optimiser/optimise": 2, "/vsr/repertoire/get_gait": 3}}'
if [[ -n "$bag" && -n "$summary" ]]; then
  if "$VSR_PYTHON" "$HERE/check_bag.py" "$bag" "$summary" "$EXPECT1" >"$WORK/check.out" 2>&1; then
    pass "rosbags reads the bag ($(grep -c ^PASS "$WORK/check.out") checks)"
    grep -E "_service_event|calls|INFO /" "$WORK/check.out" || true
  else
    fail "bag check:"; cat "$WORK/check.out"
  fi
else
  fail "no bag ($bag) or no recorder summary"
fi

# Second launch on the same store: nothing to bootstrap; --duration ends it, and the bag it
# recorded was closed cleanly.
mv "$WORK/launch.log" "$WORK/launch1.log"
t0=$(date +%s)
"${LAUNCH[@]}" --duration 25 --bootstrap-budget 40 --episode 3 --store "$WORK/store" --bags "$WORK/bags2" \
  >"$WORK/launch.log" 2>&1 &
LPID=$!
rc=0; wait "$LPID" || rc=$?
LPID=""
el=$(($(date +%s) - t0))
[[ $rc == 0 && $el -lt 45 ]] && pass "--duration 25 ended the second launch (exit 0 after $el s)" \
  || fail "second launch: exit $rc after $el s"
grep -q "store has 2 archive(s); bootstrapping: nothing" "$WORK/launch.log" \
  && grep -q "serving" "$WORK/launch.log" && pass "restart on the same store: no bootstrap, serving" \
  || fail "second launch did not reuse the store"
bags2=$(ls -d "$WORK"/bags2/*/ 2>/dev/null || true)
bag2=$(printf '%s\n' "$bags2" | head -n 1)
summary2=$(sed -n 's/^\[recorder\] \({.*"messages".*}\)$/\1/p' "$WORK/launch.log" | head -n 1)
if [[ -n "$bag2" && $(printf '%s\n' "$bags2" | wc -l) == 1 && -f "$bag2/metadata.yaml" \
      && "$summary2" == *'"stop":"Terminate"'* ]] && "$VSR" bag info "$bag2" >"$WORK/info2.txt" 2>&1; then
  pass "--duration closed the bag: one bag, metadata.yaml written, bag info reads it without recover"
else
  fail "--duration bag not closed cleanly: bags [$bags2], summary [$summary2]: $(cat "$WORK/info2.txt" 2>/dev/null)"
fi
EXPECT2='{"nonempty": ["/vsr/robot_state", "/clock"], "latched": true}'
if [[ -n "$bag2" && -n "$summary2" ]] \
    && "$VSR_PYTHON" "$HERE/check_bag.py" "$bag2" "$summary2" "$EXPECT2" >"$WORK/check2.out" 2>&1; then
  pass "rosbags reads the --duration bag ($(grep -c ^PASS "$WORK/check2.out") checks)"
else
  fail "--duration bag check:"; cat "$WORK/check2.out" 2>/dev/null || true
fi
# Third launch, SIGKILLed once it serves: it cannot stop its children, which run in their own
# process groups; each notices its parent is gone (VSR_PARENT_PID) and stops by itself.
mv "$WORK/launch.log" "$WORK/launch2.log"
"${LAUNCH[@]}" --bootstrap-budget 0 --no-record --episode 3 --store "$WORK/store" \
  >"$WORK/launch.log" 2>&1 &
LPID=$!
if wait_log "serving: the suite is up" 120; then
  PIDS=$(sed -n 's/.*\[launch\] started [a-z_0-9]* (pid \([0-9]*\)).*/\1/p' "$WORK/launch.log")
  kill -KILL "$LPID"; wait "$LPID" 2>/dev/null || true
  LPID=""
  t=0 alive="$PIDS"
  while [[ -n "$alive" && $t -lt 30 ]]; do
    sleep 0.5; t=$((t + 1)); still=""
    for p in $alive; do
      # A child that stopped is a zombie until reaped; count only processes still running.
      st=$(ps -o stat= -p "$p" 2>/dev/null | tr -d ' ' || true)
      [[ -n "$st" && "$st" != Z* ]] && still="$still $p"
    done
    alive="$still"
  done
  [[ -z "$alive" && $(echo "$PIDS" | wc -w) -ge 4 ]] \
    && pass "SIGKILLed launcher: its $(echo "$PIDS" | wc -w) children stopped by themselves in $((t / 2)) s" \
    || fail "SIGKILLed launcher: children still running:$alive (of $(echo "$PIDS" | tr '\n' ' '))"
  for p in $alive; do kill -KILL "$p" 2>/dev/null || true; done
else
  fail "third launch did not reach serving"
fi

echo "$FAILS failed"
[[ $FAILS == 0 ]]
