#!/usr/bin/env bash
# Multi-host distributed evaluation: three sim nodes, each in its own network namespace ("host"),
# and the optimiser + repertoire in a fourth, joined by veth pairs to a bridge (tests/launch/netns.sh;
# private addresses 198.18.7.x; every namespace deleted at the end, also on failure).
#
#   tests/launch/run_multihost.sh VSR_BIN [BUDGET [EPISODE_S]]   (defaults 800, 10)
#
# 1. an optimisation (MAP-Elites, seed 7) that uses all three sim nodes;
# 2. the same seed again, SIGKILL one sim node mid-run: the run completes, work re-sent;
# 3. the same seed, SIGTERM another sim node mid-run (it leaves the graph);
# 4. the same seed on one sim node (a separate DDS domain);
# the four stored archives must be identical. Prints PASS/FAIL lines; exit 0 only if all passed.
set -euo pipefail
VSR="$1"; BUDGET="${2:-800}" EPISODE="${3:-10}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
VSR_PYTHON="${VSR_PYTHON:-$HERE/../../.venv/bin/python}"
# shellcheck source=netns.sh
source "$HERE/netns.sh"
WORK="$(mktemp -d /tmp/vsr-multihost.XXXXXX)"
export VSR_RUN_SECS=300
if [[ -n "${VSR_TEST_RUST_LOG:-}" ]]; then export RUST_LOG="$VSR_TEST_RUST_LOG"; else unset RUST_LOG; fi
FAILS=0 PIDS=()
pass() { echo "PASS $*"; }
fail() { echo "FAIL $*"; FAILS=$((FAILS + 1)); }
cleanup() {
  local p
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && kill -TERM "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && wait "$p" 2>/dev/null || true; done
  net_down
  if [[ $FAILS -gt 0 || "${VSR_KEEP_WORK:-0}" == 1 ]]; then
    for f in "$WORK"/*.err; do echo "---- $f (last 15 lines)"; tail -n 15 "$f"; done
  fi
  [[ "${VSR_KEEP_WORK:-0}" == 1 ]] || rm -rf "$WORK"
}
trap cleanup EXIT
[[ -x "$VSR_PYTHON" ]] || { echo "FAIL python not found: $VSR_PYTHON"; exit 1; }

net_up opt s1 s2 s3
pass "network: $(ip netns list | grep -c "^$NET_PREFIX-") namespaces, bridge + veth, 198.18.7.10-13"

# start NS LOG DOMAIN ARGS... : a vsr node in a namespace, in the background; sets LAST.
start() {
  local ns="$1" log="$2" dom="$3"; shift 3
  # A simple command, so $! is the node itself (ip netns exec execs it, no fork).
  ROS_DOMAIN_ID="$dom" ip netns exec "$NET_PREFIX-$ns" "$VSR" "$@" >"$WORK/$log.out" 2>"$WORK/$log.err" &
  LAST=$!; PIDS+=("$LAST")
}
COMMON=(-p "episode_s:=$EPISODE")
start opt optimiser 31 node optimiser --ros-args "${COMMON[@]}" -p eval_timeout_s:=3 -p eval_timeout_per_gait_s:=1
start opt repertoire 31 node repertoire --ros-args -p "store:=$WORK/store" -p eval_timeout_s:=5
declare -A SIM
for i in 1 2 3; do
  start "s$i" "sim_$i" 31 node sim --id "$i" --ros-args "${COMMON[@]}" -p live:=false -p publish_clock:=false
  SIM[$i]=$LAST
done
sleep 0.5
for i in 1 2 3; do
  grep -q "node" "/proc/${SIM[$i]}/cmdline" 2>/dev/null || { fail "pid ${SIM[$i]} is not sim_$i"; exit 1; }
done
# one-node reference on its own domain
start opt optimiser_ref 32 node optimiser --ros-args "${COMMON[@]}" -p eval_timeout_s:=3 -p eval_timeout_per_gait_s:=1
start opt repertoire_ref 32 node repertoire --ros-args -p "store:=$WORK/store_ref"
start s3 sim_ref 32 node sim --id 9 --ros-args "${COMMON[@]}" -p live:=false -p publish_clock:=false

# optimise DOMAIN OUT : MAP-Elites on flat, seed 7, the budget; JSON response in OUT.
optimise() {
  ROS_DOMAIN_ID="$1" in_ns opt "$VSR" call optimise --algorithm map-elites --terrain flat \
    --budget "$BUDGET" --batch 20 --seed 7 --json --timeout 600 >"$2" 2>"$2.err"
}
field() { "$VSR_PYTHON" -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
# Wait until the optimiser sees the three sim nodes (it logs when they join, on first use); a
# short discovery pause is enough for the graph across the bridge.
sleep 4

t0=$(date +%s.%N)
if optimise 31 "$WORK/run3.json"; then
  t3=$(echo "$(date +%s.%N) - $t0" | bc)
  msg=$(field "$WORK/run3.json" message)
  pass "3 nodes: optimisation done in ${t3} s: $msg"
  used=0
  for i in 1 2 3; do [[ "$msg" =~ /vsr/sim_$i/evaluate=[1-9] ]] && used=$((used + 1)); done
  [[ $used == 3 ]] && pass "all three sim nodes (three namespaces) evaluated" || fail "only $used sim nodes used: $msg"
else
  fail "3 nodes: optimisation failed: $(cat "$WORK/run3.json" "$WORK/run3.json.err")"; exit 1
fi

# Same seed; SIGKILL sim_2 after a third of the time the first run took.
optimise 31 "$WORK/kill.json" &
CALL=$!
sleep "$(echo "$t3 / 3" | bc -l)"
kill -KILL "${SIM[2]}"
killed_at=$(date +%s.%N)
if wait "$CALL"; then
  msg=$(field "$WORK/kill.json" message)
  pass "sim_2 killed mid-run: the run completed: $msg"
  [[ "$msg" =~ re-sent\ chunks:\ ([0-9]+) && ${BASH_REMATCH[1]} -ge 1 ]] \
    && pass "the killed node's work was re-sent (${BASH_REMATCH[1]} chunk(s))" \
    || fail "no chunk re-sent after the kill: $msg"
  [[ "$msg" == *"done: $BUDGET evaluations"* ]] && pass "exactly $BUDGET evaluations counted" || fail "evaluations: $msg"
else
  fail "run with a killed node failed: $(cat "$WORK/kill.json" "$WORK/kill.json.err")"
fi

# Same seed; SIGTERM sim_3 mid-run (it leaves the graph cleanly: its chunk, if unanswered, is
# taken back when the graph shows it gone).
optimise 31 "$WORK/term.json" &
CALL=$!
sleep "$(echo "$t3 / 3" | bc -l)"
kill -TERM "${SIM[3]}"
if wait "$CALL"; then
  pass "sim_3 stopped (SIGTERM) mid-run: the run completed: $(field "$WORK/term.json" message)"
else
  fail "run with a stopped node failed: $(cat "$WORK/term.json" "$WORK/term.json.err")"
fi

if optimise 32 "$WORK/ref.json"; then
  pass "1 node (reference, domain 32): $(field "$WORK/ref.json" message)"
else
  fail "reference run failed: $(cat "$WORK/ref.json" "$WORK/ref.json.err")"
fi

# The archives as stored by the repertoires must be equal.
cmp_out=$("$VSR_PYTHON" - "$WORK" <<'PY'
import json, pathlib, sys
w = pathlib.Path(sys.argv[1])
def archive(resp, store):
    rid = json.load(open(w / resp))["job_id"]
    return json.load(open(w / store / f"{rid}.json"))["archive"]
ref = archive("ref.json", "store_ref")
a3 = archive("run3.json", "store")
ak = archive("kill.json", "store")
at = archive("term.json", "store")
print("elites", len(ref["elites"]), "best", max(e["fitness"] for e in ref["elites"]))
print("three_nodes_equal", a3 == ref)
print("killed_equal", ak == ref)
print("stopped_equal", at == ref)
PY
) || true
echo "INFO $cmp_out" | tr '\n' ' '; echo
[[ "$cmp_out" == *"three_nodes_equal True"* ]] && pass "archive with 3 nodes == archive with 1 node" || fail "3-node archive differs from the 1-node archive"
[[ "$cmp_out" == *"killed_equal True"* ]] && pass "archive with a node killed == archive with 1 node" || fail "killed-run archive differs from the 1-node archive"
[[ "$cmp_out" == *"stopped_equal True"* ]] && pass "archive with a node stopped == archive with 1 node" || fail "stopped-run archive differs from the 1-node archive"
echo "$FAILS failed"
[[ $FAILS == 0 ]]
