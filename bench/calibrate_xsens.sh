#!/usr/bin/env bash
# plumb calibrate (accelerometer + gyroscope) on imu_tk's XSens recording (51 175 samples,
# 38 poses, ../shared/data/imu_tk) and, with an imu_tk source folder, imu_tk's own
# test_imu_calib on the same files, run interleaved (plumb, imu_tk, plumb, ...) so both see
# the same machine; whole process each, median of 15, wall clock and CPU time (user + sys),
# to the millisecond.
#   bench/calibrate_xsens.sh [build-dir] [data-dir] [imu_tk-source-dir]
# imu_tk is built from the folder named, by its README's steps (cmake with its examples on,
# make), in /tmp/plumb-imu_tk-build; its test program runs with no gnuplot on its PATH, so
# its plots are off. Its own dependencies (Boost, Qt or PCL by version) are the folder's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
data=${2:-$here/../../shared/data}/imu_tk
imu_tk_src=${3:-}
plumb="$build/plumb"
. "$here/machine.sh"
[ -f "$data/xsens_acc.mat" ] || { echo "no $data/xsens_acc.mat: skipped"; exit 0; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

imu_tk=
if [ -n "$imu_tk_src" ]; then
  ib=/tmp/plumb-imu_tk-build
  if [ ! -f "$ib/CMakeCache.txt" ]; then
    cmake -S "$imu_tk_src" -B "$ib" -DCMAKE_BUILD_TYPE=Release -DBUILD_IMU_TK_EXAMPLES=ON >/dev/null
    cmake --build "$ib" -j2 >/dev/null
  fi
  # Some versions write their programs into the source folder's bin/.
  imu_tk=$(find "$ib" "$imu_tk_src/bin" -name test_imu_calib -type f -perm -u+x 2>/dev/null | head -n 1)
  [ -n "$imu_tk" ] || { echo "imu_tk built, but no test_imu_calib in $ib" >&2; exit 1; }
fi

# bash's `time` gives milliseconds (GNU time's %e only hundredths): wall, user, sys.
TIMEFORMAT='%3R %3U %3S'
for _ in $(seq 15); do
  { time "$plumb" calibrate -q --accel "$data/xsens_acc.mat" --gyro "$data/xsens_gyro.mat" \
      --gravity 9.81744 --output-units m/s^2 >/dev/null 2>&1; } 2>>"$work/plumb.txt"
  if [ -n "$imu_tk" ]; then
    { time (cd "$work" && PATH=/usr/bin/nonexistent "$imu_tk" "$data/xsens_acc.mat" \
        "$data/xsens_gyro.mat" </dev/null >/dev/null 2>&1); } 2>>"$work/imu_tk.txt"
  fi
done
median() { cut -d' ' -f1 "$1" | sort -n | sed -n 8p; }
median_cpu() { awk '{ printf "%.3f\n", $2 + $3 }' "$1" | sort -n | sed -n 8p; }
machine_line "$plumb"
echo "plumb calibrate XSens (accel + gyro), median of 15: wall $(median "$work/plumb.txt") s, CPU $(median_cpu "$work/plumb.txt") s"
if [ -n "$imu_tk" ]; then
  echo "imu_tk test_imu_calib, the same files, interleaved, median of 15: wall $(median "$work/imu_tk.txt") s, CPU $(median_cpu "$work/imu_tk.txt") s"
  awk -v p="$(median "$work/plumb.txt")" -v i="$(median "$work/imu_tk.txt")" \
      -v pc="$(median_cpu "$work/plumb.txt")" -v ic="$(median_cpu "$work/imu_tk.txt")" \
      'BEGIN { printf "plumb is %.1fx faster than imu_tk (wall), %.1fx (CPU)\n", i / p, ic / pc }'
else
  echo "(no imu_tk source folder given: no side-by-side figure)"
fi
