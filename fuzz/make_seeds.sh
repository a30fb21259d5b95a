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
mkdir -p "$out"/seeds/{log_reader,line_parser,calibration_file,imu_tk_calib,mcap,cdr,rosbag2,ulog,dataflash} "$out"/corpus/{log_reader,line_parser,calibration_file,imu_tk_calib,mcap,cdr,rosbag2,ulog,dataflash}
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
# Bags: the public ones under 64 KiB (MCAP and ROS 1 for mcap, .db3 for rosbag2) with their
# halves (a file cut short), and hand-built CDR / ROS 1 messages of each type for cdr.
if [ -n "$shared" ] && [ -d "$shared/ros_bags" ]; then
  for f in "$shared"/ros_bags/*/*.mcap "$shared"/ros_bags/*/*.bag "$shared"/ros_bags/*/*.db3; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -le 65536 ] || continue
    name=$(basename "$(dirname "$f")")_$(basename "$f")
    case "$f" in
      *.db3) cp "$f" "$out/seeds/rosbag2/$name" ;;
      *)
        { printf '\x00'; cat "$f"; } > "$out/seeds/mcap/$name"
        { printf '\x01'; head -c $(( $(stat -c %s "$f") / 2 )) "$f"; } > "$out/seeds/mcap/${name}_cut"
        ;;
    esac
  done
fi
# ULog: the first 64 KiB (the fuzz inputs' limit) of the public ULogs, and their first 20 KiB.
if [ -n "$shared" ] && [ -d "$shared/px4_ulog" ]; then
  for f in "$shared"/px4_ulog/*.ulg; do
    name=$(basename "$f" .ulg)
    { printf '\x00'; head -c 65535 "$f"; } > "$out/seeds/ulog/$name"
    { printf '\x01'; head -c 20000 "$f"; } > "$out/seeds/ulog/${name}_cut"
  done
fi
# DataFlash: a short simulated log written by plumb's writer (FMT, UNIT/MULT/FMTU, IMU), its
# first 64 KiB with every control byte, and its first 4 KiB (cut inside the samples).
"$plumb" simulate -q -o "$work/sim.bin" --seed 5 --poses 6 --units physical --rate 50 \
  --still-start 5 --hold 2
for c in '\x00' '\x01' '\x02' '\x04'; do
  { printf "$c"; head -c 65535 "$work/sim.bin"; } > "$out/seeds/dataflash/simulated_$(printf '%s' "$c" | tr -d '\\')"
done
{ printf '\x00'; head -c 4096 "$work/sim.bin"; } > "$out/seeds/dataflash/simulated_cut"
zeros() { head -c "$1" /dev/zero; }
# CDR: encapsulation 00 01 00 00, stamp, frame_id "" (length 1, NUL), padding to 8, then the body.
{ printf '\x00\x00\x01\x00\x00'; zeros 8; printf '\x01\x00\x00\x00\x00'; zeros 3; zeros 296; } > "$out/seeds/cdr/imu_cdr"
{ printf '\x01\x00\x01\x00\x00'; zeros 8; printf '\x01\x00\x00\x00\x00'; zeros 3; zeros 96; } > "$out/seeds/cdr/mag_cdr"
{ printf '\x02\x00\x01\x00\x00'; zeros 8; printf '\x01\x00\x00\x00\x00'; zeros 3; zeros 16; } > "$out/seeds/cdr/temp_cdr"
# ROS 1: seq, stamp, frame_id "" (length 0), then the body.
{ printf '\x04'; zeros 16; zeros 296; } > "$out/seeds/cdr/imu_ros1"
{ printf '\x05'; zeros 16; zeros 96; } > "$out/seeds/cdr/mag_ros1"
printf '\x01std_msgs/Header header\ngeometry_msgs/Vector3 magnetic_field\nfloat64[9] magnetic_field_covariance\n================================================================================\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n' > "$out/seeds/cdr/mag_definition"

echo "seeds: $(find "$out/seeds" -type f | wc -l) files in $out/seeds"
