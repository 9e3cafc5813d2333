#!/usr/bin/env bash
# Benchmarks of the suite over DDS in a private network namespace (not part of cargo test):
# a batch through one and two sim nodes, get_gait latency, on-demand transfer.
# Usage: run_bench.sh BIN_DIR   (release binaries recommended)
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then exec "$(dirname "$0")/in_netns.sh" "$0" "$@"; fi
source "$(dirname "$0")/common.sh"
BIN="$1"
EP="${VSR_EPISODE_S:-5.0}"
export VSR_EPISODE_S="$EP"
mkdir -p "$WORK/store"
start_node sim1 300 "$BIN/sim_node" --id 1 --ros-args -p live:=false -p episode_s:=$EP
start_node sim2 300 "$BIN/sim_node" --id 2 --ros-args -p live:=false -p episode_s:=$EP
start_node opt 300 "$BIN/optimiser_node" --ros-args -p episode_s:=$EP
start_node rep 300 "$BIN/repertoire_node" --ros-args -p store:="$WORK/store"
rc=0
timeout 280 "$VSR_PYTHON" "$HERE/peer_bench.py" || rc=$?
if [[ $rc != 0 ]]; then for n in sim1 sim2 opt rep; do show_log $n; done; fi
exit $rc
