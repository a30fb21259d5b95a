#!/bin/sh
# Reading a PX4 ULog against the same samples as CSV, per sample, in the same run
# (bench/bag_read_bench.cpp; items/s is IMU samples per second). The ULog is by default a
# bench-profile log of 15 min at 1 kHz (bench/make_ulog.py: the raw sensor_accel/sensor_gyro
# pair, with sensor_combined and a status topic beside it); a real flight can be given
# instead (../shared/data/px4_ulog/sample.ulg: 17 070 sensor_combined samples among 64 600
# messages of 43 topics, every one of which the ULog case pays for). The ULog is read twice,
# once to count its topics and choose, once to read. The CSV is the same samples as
# `plumb apply` writes them through an identity calibration in m/s^2 and rad/s.
#
#   bench/ulog_read.sh [build-dir] [work-dir] [ulog]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-ulog-bench}
HERE=$(dirname "$0")
mkdir -p "$WORK"
ULOG=${3:-$WORK/bench_15min_1khz.ulg}
[ -f "$ULOG" ] || python3 "$HERE/make_ulog.py" "$ULOG" 0.25 1000
CAL="$HERE/identity_si.yaml"
CSV="$WORK/$(basename "$ULOG" .ulg).csv"
"$BUILD/plumb" apply -q "$CAL" "$ULOG" -o "$CSV"
ls -l "$ULOG" "$CSV"
PLUMB_BENCH_ULOG=$ULOG PLUMB_BENCH_ULOG_CSV=$CSV "$BUILD/bench/plumb_bench" \
  --benchmark_filter='read_(whole|rows)/Ulog'
