#!/bin/sh
# End-to-end benchmark of `plumb noise` on a simulated 3-hour, 200 Hz, 6-axis still recording
# (2.16 M rows, about 200 MB of CSV; issue #20's case): the median wall time of five runs, and
# each run's CPU time (user + sys) and peak memory from /usr/bin/time.
#
#   bench/noise_3h.sh [build-dir] [work-dir] [runs]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-noise-bench}
RUNS=${3:-5}
PLUMB="$BUILD/plumb"
. "$(dirname "$0")/still_log.sh"
REC=$(still_log "$PLUMB" "$WORK" 3)
ls -l "$REC"
: > "$WORK/times.txt"
i=0
while [ "$i" -lt "$RUNS" ]; do
  /usr/bin/time -f "%e %U %S %M" -a -o "$WORK/times.txt" "$PLUMB" noise "$REC" -o "$WORK/imu.yaml" -q
  i=$((i + 1))
done
sort -n "$WORK/times.txt" | awk -v mb="$(stat -c %s "$REC")" '
  { wall[NR] = $1; cpu[NR] = $2 + $3; rss[NR] = $4 }
  END {
    m = int((NR + 1) / 2)
    printf "noise 3 h: %.0f MB, median wall %.2f s (%.0f MB/s), its CPU %.2f s (user+sys), peak RSS %.1f MB; runs:", mb / 1e6, wall[m], mb / 1e6 / wall[m], cpu[m], rss[m] / 1024
    for (i = 1; i <= NR; i++) printf " %.2f", wall[i]
    printf "\n"
  }'
