#!/bin/sh
# Reading an ArduPilot DataFlash log against the same samples as CSV, per sample, in the same
# run (bench/bag_read_bench.cpp; items/s is IMU samples per second). The log is by default a
# simulated protocol of about 12 min at 1 kHz written by `plumb simulate -o x.bin` (IMU
# messages with TimeUS, I and T, the FMT/UNIT/MULT/FMTU preamble); a real log can be given
# instead. The log is read twice, once to count its messages and choose, once to read. The
# CSV is the same samples as `plumb apply` writes them through an identity calibration in
# m/s^2 and rad/s.
#
#   bench/dataflash_read.sh [build-dir] [work-dir] [log.bin]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-dataflash-bench}
mkdir -p "$WORK"
BIN=${3:-$WORK/bench_12min_1khz.bin}
[ -f "$BIN" ] || "$BUILD/plumb" simulate -q -o "$BIN" --units physical --rate 1000 --poses 100 \
  --hold 5 --move 2 --seed 1
CAL="$(dirname "$0")/identity_si.yaml"
CSV="$WORK/$(basename "$BIN" .bin).csv"
"$BUILD/plumb" apply -q "$CAL" "$BIN" -o "$CSV"
ls -l "$BIN" "$CSV"
PLUMB_BENCH_DATAFLASH=$BIN PLUMB_BENCH_DATAFLASH_CSV=$CSV "$BUILD/bench/plumb_bench" \
  --benchmark_filter='read_(whole|rows)/Dataflash'
