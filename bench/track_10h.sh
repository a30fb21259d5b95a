#!/bin/sh
# Whole-process figures of `plumb track` on a simulated 10-hour, 200 Hz still recording
# (7.2 M rows): wall time, samples a second and peak memory (max RSS, /usr/bin/time -f %M),
# which must not grow with the log (the filter streams; the CSV goes out every 200th sample).
#
#   bench/track_10h.sh [build-dir] [work-dir]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-track-bench}
PLUMB="$BUILD/plumb"
. "$(dirname "$0")/still_log.sh"
REC=$(still_log "$PLUMB" "$WORK" 10)
CAL="$(dirname "$0")/identity_si.yaml"
ls -l "$REC"
for every in 200; do
  /usr/bin/time -f "%e s wall, %M kB max RSS" "$PLUMB" track "$REC" -c "$CAL" \
    -o "$WORK/track.csv" --every $every --update-calibration "$WORK/updated.yaml" -q \
    2> "$WORK/time.txt"
  cat "$WORK/time.txt"
done
# The same on a tenth of the log: the peak memory must be the same.
head -n 720001 "$REC" > "$WORK/still_1h.csv"
/usr/bin/time -f "1 h: %e s wall, %M kB max RSS" "$PLUMB" track "$WORK/still_1h.csv" -c "$CAL" \
  -o "$WORK/track_1h.csv" --every 200 -q 2> "$WORK/time_1h.txt"
cat "$WORK/time_1h.txt"
