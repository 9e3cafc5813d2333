#!/usr/bin/env bash
# Benchmark: evaluations per second of one optimisation (MAP-Elites) evaluated in-process, and
# spread over 1, 2 and 4 sim nodes over DDS on this machine, as ratios to in-process.
# Runs in a fresh network namespace (only lo).
#
#   tests/launch/run_bench.sh VSR_BIN [BUDGET [EPISODE_S [BATCH]]]   (defaults 1000, 10, 50)
#
# The time is the optimiser's own ("job …: N evaluations in X s"), so it excludes the client.
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then
  export VSR_IN_NETNS=1
  exec unshare -n -- "$0" "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
VSR="$1" BUDGET="${2:-1000}" EPISODE="${3:-10}" BATCH="${4:-50}"
WORK="$(mktemp -d /tmp/vsr-bench.XXXXXX)"
export VSR_RUN_SECS=600
unset RUST_LOG
PIDS=()
cleanup() {
  local p
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && kill -TERM "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]:-}"; do [[ -n "$p" ]] && wait "$p" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT
DOMAIN=40
# run LABEL IN_PROCESS NSIMS : one optimisation on a fresh domain; prints evaluations/s.
run() {
  local label="$1" inproc="$2" n="$3" pids=() p i
  DOMAIN=$((DOMAIN + 1))
  export ROS_DOMAIN_ID=$DOMAIN
  "$VSR" node repertoire --ros-args -p "store:=$WORK/store-$label" >/dev/null 2>&1 &
  pids+=($!)
  "$VSR" node optimiser --ros-args -p "episode_s:=$EPISODE" -p "in_process:=$inproc" \
    >"$WORK/opt-$label.log" 2>&1 &
  pids+=($!)
  for ((i = 1; i <= n; i++)); do
    "$VSR" node sim --id "$i" --ros-args -p "episode_s:=$EPISODE" -p live:=false -p publish_clock:=false \
      >/dev/null 2>&1 &
    pids+=($!)
  done
  PIDS+=("${pids[@]}")
  sleep 3
  "$VSR" call optimise --algorithm map-elites --terrain flat --budget "$BUDGET" --batch "$BATCH" \
    --seed 3 --timeout 600 >/dev/null
  local secs
  secs=$(sed -n 's/.*job .*: \([0-9]*\) evaluations in \([0-9.]*\) s.*/\2/p' "$WORK/opt-$label.log" | tail -n 1)
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  echo "$secs"
}
echo "budget $BUDGET evaluations, episode ${EPISODE} s, batch $BATCH, $(nproc) cores"
base_s=$(run inproc true 0)
base=$(echo "$BUDGET / $base_s" | bc -l)
printf '%-12s %8s s %9.1f eval/s  ratio 1.00\n' in-process "$base_s" "$base"
for n in 1 2 4; do
  s=$(run "sims$n" false "$n")
  r=$(echo "$BUDGET / $s" | bc -l)
  printf '%-12s %8s s %9.1f eval/s  ratio %.2f\n' "$n sim node(s)" "$s" "$r" "$(echo "$r / $base" | bc -l)"
done
