#!/usr/bin/env bash
# Peak memory of `plumb noise` against the length of the log: a 1 h, a 10 h and a
# 20 h, 400 Hz, 6-axis still log (simulate-still: 1.44, 14.4 and 28.8 million rows). With a
# second binary (an older plumb, whose Allan deviation was in memory), its figures on the 1 h
# log beside the streamed ones.
#   bench/noise_memory.sh [build-dir] [work-dir] [reference-plumb]   (~3 GB of disk)
set -euo pipefail
build=${1:-build}
work=${2:-${TMPDIR:-/tmp}/plumb-noise-memory}
ref=${3:-}
plumb="$build/plumb"
mkdir -p "$work"
measure() {  # name binary log yaml
  /usr/bin/time -f "%e %M" -o "$work/time.txt" "$2" noise -q "$3" -o "$4"
  read -r secs kb < "$work/time.txt"
  awk -v n="$1" -v rows="$(($(wc -l < "$3") - 1))" -v b="$(stat -c %s "$3")" -v s="$secs" \
    -v kb="$kb" 'BEGIN { printf "%-22s %5.1f M rows, %5.0f MB: %6.1f s, peak RSS %6.1f MB\n",
                         n, rows / 1e6, b / 1e6, s, kb / 1024 }'
}
for hours in 1 10 20; do
  log="$work/still_${hours}h_400hz.csv"
  [ -f "$log" ] || "$plumb" simulate-still -q -o "$log" --hours "$hours" --rate 400 --seed 7
  measure "noise ${hours} h" "$plumb" "$log" "$work/imu_${hours}h.yaml"
done
keys='_noise_density|_random_walk'
if [ -n "$ref" ]; then
  measure "reference noise 1 h" "$ref" "$work/still_1h_400hz.csv" "$work/imu_1h_ref.yaml"
  echo "Kalibr figures on the 1 h log: reference (in memory) | streamed"
  paste <(grep -E "$keys" "$work/imu_1h_ref.yaml") \
        <(grep -E "$keys" "$work/imu_1h.yaml" | sed 's/^[^:]*://')
fi
echo "Kalibr figures: 1 h | 10 h | 20 h (one simulated sensor)"
paste <(grep -E "$keys" "$work/imu_1h.yaml") \
      <(grep -E "$keys" "$work/imu_10h.yaml" | sed 's/^[^:]*://') \
      <(grep -E "$keys" "$work/imu_20h.yaml" | sed 's/^[^:]*://')
