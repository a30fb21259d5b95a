#!/bin/sh
# End-to-end benchmark of `plumb noise` on a simulated 10-hour, 200 Hz, 6-axis still
# recording (7.2 M rows): parse, deviations, fit, Kalibr file, CSV and plot. Reports the wall
# time and the peak memory (max RSS) from /usr/bin/time -v.
#
#   bench/noise_10h.sh [build-dir] [work-dir]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-noise-bench}
PLUMB="$BUILD/plumb"
. "$(dirname "$0")/still_log.sh"
REC=$(still_log "$PLUMB" "$WORK" 10)
ls -l "$REC"
/usr/bin/time -v "$PLUMB" noise "$REC" -o "$WORK/imu.yaml" --csv "$WORK/adev.csv" \
  --plot "$WORK/adev.svg" -q 2> "$WORK/time.txt"
grep -E "Elapsed \(wall clock\)|Maximum resident set size" "$WORK/time.txt"
