# Sourced: a private test network of named network namespaces joined by veth pairs to a bridge
# that lives in its own namespace (nothing is added to the host's namespace). Addresses come from
# 198.18.0.0/15 (RFC 2544 benchmarking range), 198.18.7.0/24 only. Multicast is on for every link
# with a route for 224.0.0.0/4, so RustDDS discovery works across the "hosts".
#   net_up NAME...   : namespaces "$NET_PREFIX-NAME", addresses 198.18.7.10, .11, ...
#   in_ns NAME CMD...: runs CMD in that namespace
#   net_down         : deletes every namespace made (the veths and bridge go with them)
NET_PREFIX="vsrt$$"
NET_MADE=()
net_up() {
  local br="$NET_PREFIX-br" i=10 n ns
  ip netns add "$br"; NET_MADE+=("$br")
  ip -n "$br" link set lo up
  ip -n "$br" link add br0 type bridge mcast_snooping 0
  ip -n "$br" link set br0 up
  for n in "$@"; do
    ns="$NET_PREFIX-$n"
    ip netns add "$ns"; NET_MADE+=("$ns")
    ip -n "$br" link add "p$i" type veth peer name eth0 netns "$ns"
    ip -n "$br" link set "p$i" master br0 up
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "198.18.7.$i/24" dev eth0
    ip -n "$ns" link set eth0 multicast on up
    ip -n "$ns" route add 224.0.0.0/4 dev eth0
    i=$((i + 1))
  done
}
in_ns() {
  local n="$1"; shift
  ip netns exec "$NET_PREFIX-$n" "$@"
}
net_down() {
  local ns
  for ns in "${NET_MADE[@]:-}"; do
    [[ -n "$ns" ]] && ip netns delete "$ns" 2>/dev/null || true
  done
  NET_MADE=()
}
