#!/bin/sh
# End-to-end benchmark of `plumb noise` on a simulated 3-hour, 200 Hz, 6-axis still recording
# (2.16 M rows, about 200 MB of CSV), and of its numpy peer (bench/noise_numpy.py: the same
# Allan deviation from numpy's loadtxt and cumulative sums) on the same file, run interleaved
# (plumb, numpy, plumb, ...), each timed as a whole process by /usr/bin/time (the peer's
# interpreter start and imports included): the median wall time, its CPU time (user + sys)
# and peak memory of each.
#
#   bench/noise_3h.sh [build-dir] [work-dir] [runs] [numpy: yes|no]
set -eu
BUILD=${1:-build}
WORK=${2:-/tmp/plumb-noise-bench}
RUNS=${3:-5}
PEER=${4:-yes}
PLUMB="$BUILD/plumb"
HERE=$(dirname "$0")
. "$HERE/still_log.sh"
. "$HERE/machine.sh"
REC=$(still_log "$PLUMB" "$WORK" 3)
ls -l "$REC"
# Debian's python3-numpy is under /usr/bin/python3 (a pyenv python3 first on PATH may lack it).
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
"$PY" -c 'import numpy' 2>/dev/null || PEER=no
: > "$WORK/times.txt"
: > "$WORK/numpy.txt"
i=0
while [ "$i" -lt "$RUNS" ]; do
  /usr/bin/time -f "%e %U %S %M" -a -o "$WORK/times.txt" "$PLUMB" noise "$REC" -o "$WORK/imu.yaml" -q
  if [ "$PEER" = yes ]; then
    /usr/bin/time -f "%e %U %S %M" -a -o "$WORK/numpy.txt" "$PY" "$HERE/noise_numpy.py" "$REC" >/dev/null
  fi
  i=$((i + 1))
done
report() {
  sort -n "$2" | awk -v mb="$(stat -c %s "$REC")" -v who="$1" '
    { wall[NR] = $1; cpu[NR] = $2 + $3; rss[NR] = $4 }
    END {
      m = int((NR + 1) / 2)
      printf "%s 3 h: %.0f MB, median wall %.2f s (%.0f MB/s), its CPU %.2f s (user+sys), peak RSS %.1f MB; runs:", who, mb / 1e6, wall[m], mb / 1e6 / wall[m], cpu[m], rss[m] / 1024
      for (i = 1; i <= NR; i++) printf " %.2f", wall[i]
      printf "\n"
    }'
}
machine_line "$PLUMB"
report "plumb noise" "$WORK/times.txt"
if [ "$PEER" = yes ]; then
  report "numpy peer (whole process)" "$WORK/numpy.txt"
  p=$(sort -n "$WORK/times.txt" | awk '{ w[NR] = $1 } END { print w[int((NR + 1) / 2)] }')
  n=$(sort -n "$WORK/numpy.txt" | awk '{ w[NR] = $1 } END { print w[int((NR + 1) / 2)] }')
  awk -v p="$p" -v n="$n" 'BEGIN { printf "plumb takes %.3f of the numpy peer'"'"'s wall time (%.1fx faster)\n", p / n, n / p }'
fi
