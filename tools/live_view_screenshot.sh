#!/usr/bin/env bash
# The README's screenshot of the live page (docs/img/live_view.png): `plumb view` of the
# simulated protocol (`plumb simulate --seed 5`), its end, by headless Chromium.
#   live_view_screenshot.sh PLUMB OUT.png
set -euo pipefail
plumb=$1 out=$2
dir=$(mktemp -d)
trap 'kill "$pid" 2>/dev/null || true; rm -rf "$dir"' EXIT
"$plumb" simulate -q -o "$dir/sim.csv" --seed 5
"$plumb" view -q "$dir/sim.csv" >"$dir/out" 2>&1 &
pid=$!
for _ in $(seq 100); do grep -q 'view: http' "$dir/out" && break; sleep 0.1; done
url=$(grep -o 'http://[^ ]*' "$dir/out" | head -1)
chromium --headless --no-sandbox --disable-gpu --user-data-dir="$dir/profile" --hide-scrollbars \
  --proxy-server=127.0.0.1:9 --virtual-time-budget=5000 --window-size=760,1040 \
  --screenshot="$out" "${url}?once" >/dev/null 2>&1
ls -l "$out"
