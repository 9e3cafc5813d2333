#!/usr/bin/env bash
# Runs a command inside a fresh network namespace that has only loopback (unshare -n), with
# multicast enabled on lo and a route for 224.0.0.0/4, so no DDS packet can leave the host.
set -euo pipefail
if [[ "${VSR_IN_NETNS:-}" != 1 ]]; then
  export VSR_IN_NETNS=1
  exec unshare -n -- "$0" "$@"
fi
ip link set lo up
ip link set lo multicast on
ip route add 224.0.0.0/4 dev lo 2>/dev/null || true
exec "$@"
