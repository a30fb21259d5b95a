#!/usr/bin/env bash
# Seed corpora for the fuzz targets, generated (never committed): a simulated recording and
# its calibration from `plumb simulate` / `plumb calibrate` / `plumb export`, the bad-input
# corpus tests/data/bad, and the first lines of each public recording when ../shared/data is
# there. Each log seed carries the target's leading control byte(s) (see the *_fuzz.cpp).
#
#   make_seeds.sh OUT_DIR PLUMB_CLI SOURCE_DIR [SHARED_DATA]
set -euo pipefail
out=$1 plumb=$2 src=$3 shared=${4:-}
rm -rf "$out/seeds"
mkdir -p "$out"/seeds/{log_reader,line_parser,calibration_file,imu_tk_calib} "$out"/corpus/{log_reader,line_parser,calibration_file,imu_tk_calib}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# A log seed: up to 40 lines of $1, under the name $2, with every control prefix given.
log_seed() {
  local file=$1 name=$2
  head -n 40 "$file" > "$work/head"
  for c in '\x00' '\x01' '\x02' '\x08' '\x10'; do
    { printf "$c"; cat "$work/head"; } > "$out/seeds/log_reader/${name}_$(printf '%s' "$c" | tr -d '\\')"
  done
  { printf '\x10\x06'; cat "$work/head"; } > "$out/seeds/line_parser/$name"
}

"$plumb" simulate -q -o "$work/sim.csv" --truth "$work/truth.yaml" --seed 3 --poses 12 --rate 50
"$plumb" simulate -q -o "$work/sim_phys.csv" --seed 4 --poses 9 --units physical --rate 100
log_seed "$work/sim.csv" simulated_counts
log_seed "$work/sim_phys.csv" simulated_physical
cp "$work/truth.yaml" "$out/seeds/calibration_file/simulated_truth.yaml"
"$plumb" calibrate -q "$work/sim.csv" -o "$work/calib.yaml" >/dev/null 2>&1 &&
  cp "$work/calib.yaml" "$out/seeds/calibration_file/simulated_fit.yaml"
cp "$src/examples/mems_protocol_truth.yaml" "$out/seeds/calibration_file/"
cat > "$out/seeds/calibration_file/magnetometer.yaml" <<'YAML'
format: plumb-calibration/1
magnetometer:
  input_units: counts
  offset: [6000, -400, 3500]
  matrix: [[0.0014, 0, 0], [0, 0.0009, 0], [0, 0, 0.0006]]
  field_norm: 1
  aligned_to_accelerometer: false
  fit: {samples: 6000, rejected: 2, rmse_before: 4.1, rmse_after: 0.2, coverage: 0.9}
YAML
"$plumb" export -q "$work/truth.yaml" --format imu_tk -o "$work/truth"
cp "$work"/truth_*.calib "$out/seeds/imu_tk_calib/"

for f in "$src"/tests/data/bad/*; do
  [ -f "$f" ] && log_seed "$f" "bad_$(basename "$f")"
done
if [ -n "$shared" ] && [ -d "$shared" ]; then
  for f in "$shared"/*/*.csv "$shared"/*/*.mat "$shared"/*/*.txt; do
    [ -f "$f" ] || continue
    log_seed "$f" "$(basename "$(dirname "$f")")_$(basename "$f")"
  done
fi
echo "seeds: $(find "$out/seeds" -type f | wc -l) files in $out/seeds"
