#!/usr/bin/env bash
# Before/after in the same run: builds `vsr` at another revision (default 2f2d32f, the scalar engine)
# and at the working tree, then alternates `vsr bench` between them so both see the same machine
# load, and prints per-terrain medians and ratios; with --callgrind also the instruction counts of
# the same 8 evaluations on flat and spiky ground (repeatable on a noisy machine; valgrind has no
# AVX-512, so the new engine runs its AVX2 path there).
#
#   sim-core/benches/against.sh [REV] [--rounds N] [--evaluations N] [--callgrind]
set -euo pipefail
cd "$(dirname "$0")/../.."
rev=2f2d32f
rounds=3
evals=40
callgrind=0
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --evaluations) evals="$2"; shift 2 ;;
    --callgrind) callgrind=1; shift ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) rev="$1"; shift ;;
  esac
done
work="${TMPDIR:-/tmp}/vsr-against-$(git rev-parse --short "$rev")"
if [ ! -d "$work" ]; then
  git worktree add --detach "$work" "$rev" >/dev/null
fi
echo "building $rev and the working tree (release)" >&2
CARGO_TARGET_DIR="$work/target" cargo build --release --quiet --bin vsr --manifest-path "$work/Cargo.toml"
cargo build --release --quiet --bin vsr
old="$work/target/release/vsr"
new="$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/vsr"
out=$(mktemp)
for r in $(seq "$rounds"); do
  echo "round $r/$rounds" >&2
  "$old" bench --json --evaluations "$evals" | sed 's/^/old /' >>"$out"
  "$new" bench --json --evaluations "$evals" | sed 's/^/pack /' >>"$out"
  "$new" bench --json --alone --evaluations "$evals" | sed 's/^/alone /' >>"$out"
done
python3 - "$out" "$rev" <<'EOF'
import json, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    who, js = line.split(" ", 1)
    d = json.loads(js)
    rows.setdefault((d["terrain"], who), []).append(d)
terrains = list(dict.fromkeys(t for t, _ in rows))
print(f"ms per 25-s evaluation, one core, median of the rounds ({sys.argv[2]} = before)")
print(f"{'terrain':>14} {'before':>8} {'pack':>8} {'alone':>8} {'before/pack':>12} {'evals/s':>8}  same outcomes")
for t in terrains:
    med = {w: statistics.median(d["ms_per_eval"] for d in rows[(t, w)]) for w in ("old", "pack", "alone")}
    fit = {w: rows[(t, w)][0]["mean_fitness"] for w in ("old", "pack", "alone")}
    same = fit["old"] == fit["pack"] == fit["alone"]
    print(f"{t:>14} {med['old']:8.2f} {med['pack']:8.2f} {med['alone']:8.2f} {med['old']/med['pack']:12.2f} {1e3/med['pack']:8.0f}  {same}")
EOF
rm -f "$out"
if [ "$callgrind" = 1 ]; then
  for t in flat spiky; do
    for who in old new; do
      bin=$old; [ "$who" = new ] && bin=$new
      n=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" bench --evaluations 8 --terrains "$t" 2>&1 \
        | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
      echo "callgrind $t $who: $((n / 8)) instructions per evaluation"
    done
  done
fi
