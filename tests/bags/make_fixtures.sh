#!/usr/bin/env bash
# The bag fixtures of plumb_bag_tests, written by the real tools (never committed):
#   make_fixtures.sh OUT_DIR SOURCE_DIR
# MCAP, CDR and rosbag2 .db3 by make_fixtures.js (node, with tests/bags/node_modules from
# `npm ci --prefix tests/bags`); ROS 1 bags by make_ros1_fixtures.py (Debian's python3-rosbag
# under /usr/bin/python3: a pyenv python3 first on PATH cannot see dist-packages). Either
# missing: said, and its tests skip; under CI=true a missing tool fails the run, naming the
# package that brings it. Rewritten only when a script or the example changed.
set -euo pipefail
missing=0
skip() {
  echo "make_fixtures: skipped $1: $2"
  if [ "${CI:-}" = true ]; then
    echo "make_fixtures: CI=true: missing $3" >&2
    missing=1
  fi
}
out=$1 src=$2
here=$src/tests/bags
csv=$src/examples/mems_protocol.csv
mkdir -p "$out"
stamp() { sha256sum "$@" | sha256sum | cut -c1-16; }

js_stamp=$(stamp "$here/make_fixtures.js" "$here/package-lock.json" "$csv")
if [ "$(cat "$out/.js_stamp" 2>/dev/null)" = "$js_stamp" ]; then
  echo "make_fixtures: MCAP and rosbag2 fixtures up to date"
elif ! command -v node >/dev/null; then
  skip "the MCAP and rosbag2 fixtures" "no node (Node 18 or later)" "the Debian package nodejs (and npm)"
elif [ ! -d "$here/node_modules/@mcap/core" ]; then
  skip "the MCAP and rosbag2 fixtures" "run 'npm ci --prefix tests/bags' first" \
    "tests/bags/node_modules (npm ci --prefix tests/bags)"
else
  node "$here/make_fixtures.js" "$out" "$csv"
  echo "$js_stamp" > "$out/.js_stamp"
fi

py_stamp=$(stamp "$here/make_ros1_fixtures.py" "$csv")
if [ "$(cat "$out/.py_stamp" 2>/dev/null)" = "$py_stamp" ]; then
  echo "make_fixtures: ROS 1 fixtures up to date"
elif ! /usr/bin/python3 -c 'import rosbag, sensor_msgs.msg' 2>/dev/null; then
  skip "the ROS 1 fixtures" "/usr/bin/python3 lacks python3-rosbag and python3-sensor-msgs (Debian)" \
    "the Debian packages python3-rosbag and python3-sensor-msgs"
else
  /usr/bin/python3 "$here/make_ros1_fixtures.py" "$out" "$csv"
  echo "$py_stamp" > "$out/.py_stamp"
fi
exit $missing
