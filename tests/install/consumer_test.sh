#!/usr/bin/env bash
# The installed package, consumed as a user would: `cmake --install` into a fresh prefix, the
# example program (examples/cpp) configured with find_package(plumb) against that prefix,
# built, and run on the bundled example; its calibration must equal `plumb calibrate`'s.
#   consumer_test.sh BUILD_DIR SOURCE_DIR PLUMB_CLI
set -euo pipefail
build=$1 src=$2 cli=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
test -f "$work/prefix/include/plumb/plumb.hpp"
test -n "$(find "$work/prefix" -name plumbConfig.cmake)"
cmake -S "$src/examples/cpp" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/build" -j2 >/dev/null
"$work/build/calibrate_log" "$src/examples/mems_protocol.csv" "$work/lib.yaml" >"$work/lib.out"
"$cli" calibrate "$src/examples/mems_protocol.csv" -o "$work/cli.yaml" >"$work/cli.out" 2>/dev/null
if ! cmp -s "$work/lib.yaml" "$work/cli.yaml"; then
  echo "the library's calibration differs from plumb calibrate's:" >&2
  diff "$work/lib.yaml" "$work/cli.yaml" >&2
  exit 1
fi
# The summary the program prints is the CLI's, line for line (the CLI adds its header line).
tail -n +2 "$work/cli.out" | diff - <(grep -v '^first sample calibrated' "$work/lib.out") >&2
grep -Eq '^first sample calibrated: .* g, \|a\| = (0\.99|1\.00)' "$work/lib.out"
echo "consumer: built against $work/prefix; calibration identical to plumb calibrate's"
