#!/usr/bin/env bash
# plumb calibrate (accelerometer + gyroscope) on imu_tk's XSens recording (51 175 samples,
# 38 poses, ../shared/data/imu_tk): whole process, median of 7 runs, wall clock and CPU time
# (user + sys; on a shared machine the CPU figure is the steadier one).
#   bench/calibrate_xsens.sh [build-dir] [data-dir]
set -euo pipefail
build=${1:-build}
data=${2:-$(dirname "$0")/../../shared/data}/imu_tk
plumb="$build/plumb"
[ -f "$data/xsens_acc.mat" ] || { echo "no $data/xsens_acc.mat: skipped"; exit 0; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for _ in 1 2 3 4 5 6 7; do
  /usr/bin/time -f "%e %U %S" -a -o "$work/times.txt" "$plumb" calibrate -q \
    --accel "$data/xsens_acc.mat" --gyro "$data/xsens_gyro.mat" --gravity 9.81744 \
    --output-units m/s^2 >/dev/null
done
wall=$(cut -d' ' -f1 "$work/times.txt" | sort -n | sed -n 4p)
cpu=$(awk '{ printf "%.2f\n", $2 + $3 }' "$work/times.txt" | sort -n | sed -n 4p)
echo "calibrate XSens (accel + gyro), median of 7: wall ${wall} s, CPU ${cpu} s"
# The peer: imu_tk's test_imu_calib on the same recording, plots off, whole process, median
# of 7 on the same kind of machine (issue #20): 0.666 s.
awk -v w="$wall" 'BEGIN { printf "ratio to imu_tk (0.666 s): %.3f (%.1fx faster)\n", w / 0.666, 0.666 / w }'
