#!/usr/bin/env bash
# plumb calibrate (accelerometer + gyroscope) on imu_tk's XSens recording (51 175 samples,
# 38 poses, ../shared/data/imu_tk): whole process, median of 15 runs, wall clock and CPU time
# (user + sys; on a shared machine the CPU figure is the steadier one), to the millisecond.
#   bench/calibrate_xsens.sh [build-dir] [data-dir]
set -euo pipefail
build=${1:-build}
data=${2:-$(dirname "$0")/../../shared/data}/imu_tk
plumb="$build/plumb"
[ -f "$data/xsens_acc.mat" ] || { echo "no $data/xsens_acc.mat: skipped"; exit 0; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# bash's `time` gives milliseconds (GNU time's %e only hundredths): wall, user, sys.
TIMEFORMAT='%3R %3U %3S'
for _ in $(seq 15); do
  { time "$plumb" calibrate -q --accel "$data/xsens_acc.mat" --gyro "$data/xsens_gyro.mat" \
      --gravity 9.81744 --output-units m/s^2 >/dev/null 2>&1; } 2>>"$work/times.txt"
done
wall=$(cut -d' ' -f1 "$work/times.txt" | sort -n | sed -n 8p)
cpu=$(awk '{ printf "%.3f\n", $2 + $3 }' "$work/times.txt" | sort -n | sed -n 8p)
echo "calibrate XSens (accel + gyro), median of 15: wall ${wall} s, CPU ${cpu} s"
# The peer: imu_tk's test_imu_calib on the same recording, plots off, whole process, median
# of 7 on the same kind of machine (issue #20): 0.666 s.
awk -v w="$wall" 'BEGIN { printf "ratio to imu_tk (0.666 s): %.3f (%.1fx faster)\n", w / 0.666, 0.666 / w }'
