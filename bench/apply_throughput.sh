#!/usr/bin/env bash
# plumb apply on a generated ~1 GB log: throughput (MB/s, rows/s) and peak memory.
#   bench/apply_throughput.sh [build-dir] [hours]   (default build, 24 h at 200 Hz ≈ 1 GB)
set -euo pipefail
build=${1:-build}
hours=${2:-24}
plumb="$build/plumb"
work=${TMPDIR:-/tmp}/plumb_apply_bench
mkdir -p "$work"
log="$work/still_${hours}h.csv"
if [ ! -f "$log" ]; then
  echo "generating $log ..."
  "$plumb" simulate-still -q -o "$log" --hours "$hours" --rate 200 --acc-lsb-per-g 16384 --gyro-lsb-per-dps 131
fi
"$plumb" simulate -q -o "$work/protocol.csv" --truth "$work/calib.yaml" --units counts
bytes=$(stat -c %s "$log")
rm -f "$work/out.csv"
/usr/bin/time -f "%e %M" -o "$work/time.txt" "$plumb" apply -q "$work/calib.yaml" "$log" -o "$work/out.csv"
read -r secs kb < "$work/time.txt"
rows=$(($(wc -l < "$log") - 1))
awk -v b="$bytes" -v s="$secs" -v kb="$kb" -v r="$rows" 'BEGIN {
  printf "apply: %.0f MB in %.2f s: %.0f MB/s, %.2f M rows/s, peak RSS %.1f MB\n",
         b / 1e6, s, b / 1e6 / s, r / 1e6 / s, kb / 1024 }'
rm -f "$work/out.csv"
