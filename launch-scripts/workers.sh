#!/usr/bin/env bash
# Starts N evaluation-only sim nodes on this host, for an optimiser on another host of the same
# DDS domain (same ROS_DOMAIN_ID, multicast between the hosts, or RustDDS unicast peers).
#
#   launch-scripts/workers.sh N [--first-id K] [--bin DIR] [--episode S]
#
# Ids K..K+N-1 (default K = 100 + the last byte of this host's first IPv4 address × 8, so that
# two worker hosts do not collide with each other or with `vsr launch`'s sim_1, sim_2). The
# optimiser finds them on the graph (/vsr/sim_<id>/evaluate) and spreads batches over them.
# Ctrl-C/SIGTERM stops them (SIGTERM, then SIGKILL after 10 s).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
N="${1:-}"
[[ "$N" =~ ^[0-9]+$ && "$N" -ge 1 ]] || { echo "usage: workers.sh N [--first-id K] [--bin DIR] [--episode S]" >&2; exit 2; }
shift
BIN="${VSR_BIN_DIR:-$HERE/../target/release}"
EPISODE=25
FIRST=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --first-id) FIRST="$2"; shift 2 ;;
    --bin) BIN="$2"; shift 2 ;;
    --episode) EPISODE="$2"; shift 2 ;;
    *) echo "workers.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
if [[ -z "$FIRST" ]]; then
  last=$(hostname -I 2>/dev/null | awk '{print $1}' | awk -F. '{print $4}')
  FIRST=$((100 + ${last:-0} * 8))
fi
[[ -x "$BIN/sim_node" ]] || { echo "workers.sh: $BIN/sim_node not found" >&2; exit 1; }
PIDS=()
stop() {
  trap - INT TERM EXIT
  local p
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for _ in $(seq 100); do
    local alive=0
    for p in "${PIDS[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [[ $alive == 0 ]] && break
    sleep 0.1
  done
  for p in "${PIDS[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  wait || true
}
trap stop INT TERM EXIT
# Each sim node is a background job itself ($! is its PID); its output goes through a prefixing
# sed that ignores INT/TERM and ends when the node does.
for ((i = FIRST; i < FIRST + N; i++)); do
  "$BIN/sim_node" --id "$i" --ros-args -p "episode_s:=$EPISODE" -p live:=false -p publish_clock:=false \
    > >(trap '' INT TERM; exec sed -u "s/^/[sim_$i] /") 2>&1 &
  PIDS+=("$!")
done
echo "[workers] $N sim node(s): /vsr/sim_$FIRST .. /vsr/sim_$((FIRST + N - 1)) on domain ${ROS_DOMAIN_ID:-0}"
wait
