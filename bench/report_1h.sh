#!/bin/sh
# End-to-end cost of --report on one-hour logs: `plumb calibrate` on a simulated one-hour
# protocol recording (100 Hz, 600 poses) and `plumb noise` on a one-hour, 200 Hz still
# recording, each timed without and with --report (wall time from /usr/bin/time).
#
#   bench/report_1h.sh [build-dir] [work-dir]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-report-bench}
PLUMB="$BUILD/plumb"
mkdir -p "$WORK"
REC="$WORK/protocol_1h.csv"
STILL="$WORK/still_1h.csv"
[ -f "$REC" ] || "$PLUMB" simulate -q -o "$REC" --poses 600 --rate 100 --seed 1
[ -f "$STILL" ] || "$PLUMB" simulate-still -q -o "$STILL" --hours 1 --rate 200 --seed 1
ls -l "$REC" "$STILL"
wall() { /usr/bin/time -f "%e s wall, %M kB max RSS" "$@" > /dev/null; }
echo "calibrate, no report:";   wall "$PLUMB" calibrate -q "$REC"
echo "calibrate, --report:";    wall "$PLUMB" calibrate -q "$REC" --report "$WORK/calibrate.html"
echo "noise, no report:";       wall "$PLUMB" noise -q "$STILL"
echo "noise, --report:";        wall "$PLUMB" noise -q "$STILL" --report "$WORK/noise.html"
ls -l "$WORK/calibrate.html" "$WORK/noise.html"
