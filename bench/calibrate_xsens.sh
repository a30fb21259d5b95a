#!/usr/bin/env bash
# plumb calibrate (accelerometer + gyroscope) on imu_tk's XSens recording (51 175 samples,
# 38 poses, ../shared/data/imu_tk) and, with an imu_tk source folder, imu_tk's own
# test_imu_calib on the same files, run interleaved (plumb, imu_tk, plumb, ...) so both see
# the same machine; whole process each, median of 15, wall clock and CPU time (user + sys),
# to the millisecond.
#   bench/calibrate_xsens.sh [build-dir] [data-dir] [imu_tk-source-dir]
# imu_tk is built from the folder named, in /tmp/plumb-imu_tk-build: by its README's steps
# (cmake, make) when its dependencies are there; otherwise (its CMake requires Qt 4 for a 3-D
# viewer that test_imu_calib never opens, and Debian 12 has no Qt 4) the script compiles
# test_imu_calib from the folder's calibration, filters and io_utils sources and the plotting
# half of visualization.cpp, at -O3 as its Release build does, against Debian's Ceres and Boost
# headers (libboost-dev). In that build three setters of calibration.h that fall off their end
# without returning (undefined behaviour that makes g++ 12 builds crash at -O2 and above) are
# declared void; nothing else is changed. test_imu_calib pipes its plots to `gnuplot` and waits
# for Enter after each: it runs with a `gnuplot` that discards its input on its PATH and Enter
# on its standard input, so its plots are off.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
data=${2:-$here/../../shared/data}/imu_tk
imu_tk_src=${3:-}
plumb="$build/plumb"
. "$here/machine.sh"
[ -f "$data/xsens_acc.mat" ] || { echo "no $data/xsens_acc.mat: skipped"; exit 0; }
data=$(cd "$data" && pwd)  # imu_tk runs in a folder of its own
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

imu_tk=
if [ -n "$imu_tk_src" ]; then
  ib=/tmp/plumb-imu_tk-build
  imu_tk=$(find "$ib" "$imu_tk_src/bin" -name test_imu_calib -type f -perm -u+x 2>/dev/null | head -n 1 || true)
  if [ -z "$imu_tk" ]; then
    mkdir -p "$ib"
    if cmake -S "$imu_tk_src" -B "$ib" -DCMAKE_BUILD_TYPE=Release -DBUILD_IMU_TK_EXAMPLES=ON \
        >"$ib/cmake.log" 2>&1 && cmake --build "$ib" -j2 >>"$ib/cmake.log" 2>&1; then
      # Some versions write their programs into the source folder's bin/.
      imu_tk=$(find "$ib" "$imu_tk_src/bin" -name test_imu_calib -type f -perm -u+x 2>/dev/null | head -n 1 || true)
    else
      echo "imu_tk's own build failed ($ib/cmake.log); building test_imu_calib without its 3-D viewer" >&2
      mkdir -p "$ib/direct/include"
      cp -r "$imu_tk_src/include/imu_tk" "$ib/direct/include/"
      sed -i -E 's/^(  )(_T|int|bool) ((set|enable)[A-Za-z]+\(.*\{ [a-z_]+ = [a-z]+; \};)$/\1void \3/' \
        "$ib/direct/include/imu_tk/calibration.h"
      { sed '/^class Vis3D::VisualizerImpl/,$d' "$imu_tk_src/src/visualization.cpp" |
          grep -v -e '#include <Q' -e 'opengl_3d_scene.h'
        sed -n '/^template void Plot::/,/;/p' "$imu_tk_src/src/visualization.cpp"
      } >"$ib/direct/plots.cpp"
      g++ -O3 -DNDEBUG -std=c++17 -I "$ib/direct/include" -I /usr/include/eigen3 \
        "$imu_tk_src/src/calibration.cpp" "$imu_tk_src/src/filters.cpp" "$imu_tk_src/src/io_utils.cpp" \
        "$ib/direct/plots.cpp" "$imu_tk_src/apps/test_imu_calib.cpp" -o "$ib/test_imu_calib" \
        -lceres -lglog -lgflags -lpthread
      imu_tk=$ib/test_imu_calib
    fi
  fi
  [ -n "$imu_tk" ] || { echo "imu_tk built, but no test_imu_calib in $ib" >&2; exit 1; }
  mkdir -p "$work/sink"
  printf '#!/bin/sh\nexec cat >/dev/null\n' >"$work/sink/gnuplot"
  chmod +x "$work/sink/gnuplot"
  yes '' | head -n 1000 >"$work/enter" || true
fi

# bash's `time` gives milliseconds (GNU time's %e only hundredths): wall, user, sys.
TIMEFORMAT='%3R %3U %3S'
for _ in $(seq 15); do
  { time "$plumb" calibrate -q --accel "$data/xsens_acc.mat" --gyro "$data/xsens_gyro.mat" \
      --gravity 9.81744 --output-units m/s^2 >/dev/null 2>&1; } 2>>"$work/plumb.txt"
  if [ -n "$imu_tk" ]; then
    { time (cd "$work" && PATH="$work/sink:$PATH" "$imu_tk" "$data/xsens_acc.mat" \
        "$data/xsens_gyro.mat" <"$work/enter" >/dev/null 2>&1); } 2>>"$work/imu_tk.txt"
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
