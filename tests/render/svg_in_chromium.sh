#!/usr/bin/env bash
# Screenshots of an animated SVG in headless Chromium, paused at given times (SMIL
# setCurrentTime through svg_view.html). Fails (exit 3) when Chromium is missing.
#
#   tests/render/svg_in_chromium.sh FILE.svg OUT_DIR WIDTH HEIGHT T1 [T2 …]
#
# writes OUT_DIR/shot_<T>.png for every time T (seconds). CI needs Debian's Chromium:
#   apt-get update && apt-get install -y chromium
set -euo pipefail
if [ $# -lt 5 ]; then
  echo "usage: $0 FILE.svg OUT_DIR WIDTH HEIGHT T1 [T2 ...]" >&2
  exit 2
fi
svg=$(realpath "$1"); out=$2; width=$3; height=$4; shift 4
chromium=${CHROMIUM:-chromium}
if ! command -v "$chromium" >/dev/null 2>&1; then
  echo "error: '$chromium' not found; install it with: apt-get update && apt-get install -y chromium" >&2
  exit 3
fi
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
for t in "$@"; do
  profile=$(mktemp -d)
  shot="$out/shot_$t.png"
  rm -f "$shot"
  # --virtual-time-budget lets the page load and run its script before the screenshot
  timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$profile" --allow-file-access-from-files --hide-scrollbars \
    --window-size="$width,$height" --virtual-time-budget=5000 \
    --screenshot="$shot" "file://$here/svg_view.html?svg=file://$svg&t=$t" \
    >"$out/chromium_$t.log" 2>&1 || { cat "$out/chromium_$t.log" >&2; rm -rf "$profile"; exit 1; }
  rm -rf "$profile"
  if [ ! -s "$shot" ]; then
    echo "error: chromium wrote no screenshot $shot" >&2
    cat "$out/chromium_$t.log" >&2
    exit 1
  fi
  echo "$shot"
done
