#!/usr/bin/env bash
# Tests of launch-scripts/: install-ament.sh lays out ament packages that `ros2 run`'s lookup
# finds, suite.launch.xml names only installed executables, suite.sh brings the suite up with its
# recorder and takes every child down on SIGTERM (the bag closed and readable), workers.sh on a
# second "host" adds sim nodes the suite uses. Two hosts: suite.sh (and the test's `vsr call`) in
# one network namespace, workers.sh in another, joined by veth pairs to a bridge (netns.sh,
# 198.18.7.x only), all inside a fresh namespace of our own; no packet leaves the host.
#
#   tests/launch/run_scripts.sh BIN_DIR      (holds vsr, sim_node, optimiser_node, repertoire_node)
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then
  export VSR_IN_NETNS=1
  exec unshare -n -- "$0" "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
BIN="$(cd "$1" && pwd)"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
SCRIPTS="$HERE/../../launch-scripts"
VSR_PYTHON="${VSR_PYTHON:-$HERE/../../.venv/bin/python}"
# shellcheck source=netns.sh
source "$HERE/netns.sh"
WORK="$(mktemp -d /tmp/vsr-scripts.XXXXXX)"
export ROS_DOMAIN_ID=27 VSR_SCRIPTS_TEST_MARK="$$-$RANDOM"
unset RUST_LOG
FAILS=0 PIDS=()
pass() { echo "PASS $*"; }
fail() { echo "FAIL $*"; FAILS=$((FAILS + 1)); }
# PIDs of processes that carry this run's marker in their environment (our descendants).
# Bash builtins only, so the scan itself starts no marked process.
marked() {
  local f p kv
  for f in /proc/[0-9]*/environ; do
    p="${f#/proc/}"; p="${p%/environ}"
    [[ "$p" == "$$" || "$p" == "$BASHPID" ]] && continue
    while IFS= read -r -d '' kv; do
      if [[ "$kv" == "VSR_SCRIPTS_TEST_MARK=$VSR_SCRIPTS_TEST_MARK" ]]; then echo "$p"; break; fi
    done 2>/dev/null <"$f" || true
  done
  return 0
}
cleanup() {
  local p
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && kill -TERM "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && wait "$p" 2>/dev/null || true; done
  net_down
  if [[ $FAILS -gt 0 ]]; then for f in "$WORK"/*.log; do echo "---- $f"; tail -n 20 "$f"; done; fi
  rm -rf "$WORK"
}
trap cleanup EXIT

# 1. install-ament.sh
P="$WORK/prefix"
"$SCRIPTS/install-ament.sh" "$P" --bin "$BIN" >"$WORK/install.log" 2>&1 && pass "install-ament.sh ran" || fail "install-ament.sh failed"
ok=1
for f in lib/vsr_nodes/sim_node lib/vsr_nodes/optimiser_node lib/vsr_nodes/repertoire_node lib/vsr_nodes/vsr; do
  [[ -x "$P/$f" ]] || { ok=0; echo "INFO missing $f"; }
done
for f in share/vsr_nodes/package.xml share/vsr_nodes/launch/suite.launch.xml share/vsr_msgs/package.xml \
         share/vsr_msgs/msg/Gait.msg share/vsr_msgs/srv/GetGait.srv \
         share/ament_index/resource_index/packages/vsr_nodes share/ament_index/resource_index/packages/vsr_msgs; do
  [[ -f "$P/$f" ]] || { ok=0; echo "INFO missing $f"; }
done
[[ $ok == 1 ]] && pass "ament layout: lib/vsr_nodes/<exe>, share/<pkg>/package.xml, resource_index markers" || fail "ament layout incomplete"
# What `ros2 run vsr_nodes sim_node` does: the first AMENT_PREFIX_PATH entry with the package
# marker, then <prefix>/lib/<pkg>/<exe>; and the package name in package.xml must match.
found=$(AMENT_PREFIX_PATH="/nonexistent:$P" "$VSR_PYTHON" - <<'PY'
import os, pathlib, xml.etree.ElementTree as ET
for prefix in os.environ["AMENT_PREFIX_PATH"].split(":"):
    p = pathlib.Path(prefix)
    if (p / "share/ament_index/resource_index/packages/vsr_nodes").is_file():
        names = [ET.parse(p / f"share/{k}/package.xml").getroot().findtext("name") for k in ("vsr_nodes", "vsr_msgs")]
        launch = ET.parse(p / "share/vsr_nodes/launch/suite.launch.xml").getroot()
        exes = sorted({n.get("exec") for n in launch.iter("node")})
        missing = [e for e in exes if not os.access(p / "lib/vsr_nodes" / e, os.X_OK)]
        print(names, exes, "missing:", missing, os.access(p / "lib/vsr_nodes/sim_node", os.X_OK))
        break
PY
)
[[ "$found" == "['vsr_nodes', 'vsr_msgs'] "*"missing: [] True" ]] && pass "ros2-run lookup finds sim_node; launch file executables installed: $found" \
  || { [[ "$found" == *"'recorder'"*"missing: ['recorder']"* ]] && echo "INFO recorder not built in $BIN"; fail "ament lookup: $found"; }
. "$P/setup.sh"
[[ "$(command -v vsr)" == "$P/bin/vsr" && ":$AMENT_PREFIX_PATH:" == *":$P:"* ]] && pass "setup.sh puts PREFIX on PATH and AMENT_PREFIX_PATH" || fail "setup.sh"

# 2. suite.sh, recording, on host "a" (the test's calls are made there too)
net_up a b
ip netns exec "$NET_PREFIX-a" "$SCRIPTS/suite.sh" --bin "$BIN" --store "$WORK/store" --episode 3 --bags "$WORK/bags" >"$WORK/suite.log" 2>&1 &
SUITE=$!; PIDS+=("$SUITE")
if in_ns a "$BIN/vsr" call list-archives --timeout 60 >"$WORK/list.log" 2>&1; then pass "suite.sh: repertoire answers list_archives"; else fail "suite.sh: no list_archives answer: $(tail -n 2 "$WORK/list.log")"; fi
if in_ns a "$BIN/vsr" call optimise --terrain flat --budget 40 --batch 20 --seed 1 --json --timeout 120 >"$WORK/opt.log" 2>&1 \
   && grep -q '/vsr/sim_1/evaluate=' "$WORK/opt.log" && grep -q '/vsr/sim_2/evaluate=' "$WORK/opt.log"; then
  pass "suite.sh: an optimisation runs on both sim nodes and is stored"
else
  fail "suite.sh: optimise: $(tail -n 3 "$WORK/opt.log")"
fi
grep -q '^\[sim_1\] ' "$WORK/suite.log" && grep -q '^\[optimiser\] ' "$WORK/suite.log" && pass "suite.sh: logs prefixed by node name" || fail "suite.sh: no prefixed logs"

# 3. workers.sh on host "b" (same domain, another network namespace)
ip netns exec "$NET_PREFIX-b" "$SCRIPTS/workers.sh" 2 --first-id 50 --bin "$BIN" --episode 3 >"$WORK/workers.log" 2>&1 &
WORKERS=$!; PIDS+=("$WORKERS")
okw=1
for id in 50 51; do
  in_ns a "$BIN/vsr" call evaluate --sim "$id" --terrain flat --duration 3 --genes 0.87,0.77,0.18,0.10,0.41 --timeout 60 \
    >"$WORK/eval$id.log" 2>&1 || okw=0
done
[[ $okw == 1 ]] && pass "workers.sh 2 on host b: /vsr/sim_50 and /vsr/sim_51 evaluate for a client on host a" || fail "workers.sh: evaluate failed"
if in_ns a "$BIN/vsr" call optimise --terrain spiky --budget 80 --batch 20 --seed 1 --json --timeout 120 >"$WORK/opt2.log" 2>&1 \
   && grep -q '/vsr/sim_50/evaluate=' "$WORK/opt2.log"; then
  pass "the optimiser on host a uses the workers on host b: $(grep -o 'sim nodes: [^;]*' "$WORK/opt2.log" | head -n 1)"
else
  fail "workers not used: $(tail -n 3 "$WORK/opt2.log")"
fi

# 4. SIGTERM takes everything down.
for p in "$WORKERS" "$SUITE"; do kill -TERM "$p"; done
for p in "$WORKERS" "$SUITE"; do wait "$p" 2>/dev/null || true; done
PIDS=()
left=$(marked)
[[ -z "$left" ]] && pass "SIGTERM to suite.sh and workers.sh: no process left" || fail "left running: $left"
# suite.sh's recorder closed its bag on SIGTERM: readable without recover, with both hosts' calls.
bags=$(ls -d "$WORK"/bags/*/ 2>/dev/null || true)
bag=$(printf '%s\n' "$bags" | head -n 1)
rsum=$(sed -n 's/^\[recorder\] \({.*"messages".*}\)$/\1/p' "$WORK/suite.log" | tail -n 1)
if [[ -n "$bag" && $(printf '%s\n' "$bags" | wc -l) == 1 && "$rsum" == *'"stop":"Terminate"'* ]] \
    && "$BIN/vsr" bag info "$bag" >"$WORK/info.log" 2>&1; then
  pass "suite.sh recorded: one bag, closed on SIGTERM (summary printed), bag info reads it without recover"
else
  fail "suite.sh bag: [$bags], summary [$rsum]: $(tail -n 2 "$WORK/info.log" 2>/dev/null)"
fi
if grep -q "Topic: /vsr/optimisation_progress" "$WORK/info.log" && grep -q "Service: /vsr/optimiser/optimise " "$WORK/info.log" \
    && grep -q "Service: /vsr/sim_1/evaluate " "$WORK/info.log" && grep -q "Service: /vsr/sim_50/evaluate " "$WORK/info.log"; then
  pass "the bag has the optimisations' progress and the calls to sim nodes on both hosts"
else
  fail "bag contents: $(grep -E 'Topic:|Service:' "$WORK/info.log" | tr -s ' ' | head -n 20)"
fi
echo "$FAILS failed"
[[ $FAILS == 0 ]]
