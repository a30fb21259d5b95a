#!/bin/sh
# Reading an MCAP (zstd, ROS 2 CDR sensor_msgs/Imu) of 1 hour at 400 Hz against the same
# samples as CSV, per sample (bench/bag_read_bench.cpp; items/s is samples per second).
# The CSV is `plumb simulate-still`'s, the MCAP the same rows written by @mcap/core
# (tests/bags/make_fixtures.js --mcap; needs `npm ci --prefix tests/bags`).
#
#   bench/bag_read.sh [build-dir] [work-dir]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-bag-bench}
HERE=$(dirname "$0")
mkdir -p "$WORK"
CSV="$WORK/still_1h_400hz.csv"
MCAP="$WORK/still_1h_400hz.mcap"
[ -f "$CSV" ] || "$BUILD/plumb" simulate-still -q -o "$CSV" --hours 1 --rate 400 --seed 1
[ -f "$MCAP" ] || node "$HERE/../tests/bags/make_fixtures.js" --mcap "$CSV" "$MCAP"
ls -l "$CSV" "$MCAP"
PLUMB_BENCH_CSV=$CSV PLUMB_BENCH_MCAP=$MCAP "$BUILD/bench/plumb_bench" \
  --benchmark_filter='read_(whole|rows)'
