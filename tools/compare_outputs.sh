#!/usr/bin/env bash
# Runs `plumb calibrate` from two builds on the same recordings and options and compares
# stdout, stderr, the exit code and the written calibration file, byte for byte.
#   tools/compare_outputs.sh OLD_PLUMB NEW_PLUMB [DATA_DIR]
# DATA_DIR defaults to ../shared/data beside the repository. Prints one line per case
# ("same" or what differs, with a diff) and exits 1 when any case differs.
set -uo pipefail
old=$(realpath "$1")
new=$(realpath "$2")
repo=$(cd "$(dirname "$0")/.." && pwd)
data=$(realpath "${3:-$repo/../shared/data}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Each case: a name, then the arguments after `calibrate`. The written file goes to
# out.yaml in the run's directory (the argument @OUT).
mems="$repo/examples/mems_protocol.csv"
xsens="--accel $data/imu_tk/xsens_acc.mat --gyro $data/imu_tk/xsens_gyro.mat --gravity 9.81744 --output-units m/s^2"
sunsided="$data/mpu6050_hmc5883l_sunsided/full-sphere_mpu6050.csv"
tedaldi="$data/mpu6050_tedaldi_tomisuarez/example_data_calibration.csv"
ferraris="$data/imucal_ferraris/example_ferraris_session.csv --rate 102.4"
cases=(
  "mems|$mems -o @OUT"
  "mems-json|$mems --json -o @OUT"
  "mems-motions|$mems --motions --poses -o @OUT"
  "mems-matrix|$mems --gyro-model matrix -o @OUT"
  "mems-gsens|$mems --gyro-model g-sensitive -o @OUT"
  "mems-gsens-json|$mems --gyro-model g-sensitive --json -o @OUT"
  "mems-biasfit|$mems --gyro-bias fit -o @OUT"
  "mems-biasfit-json|$mems --gyro-bias fit --json -o @OUT"
  "mems-matrix-auto-bias|$mems --gyro-model matrix --gyro-bias auto -o @OUT"
  "mems-gyro-deg|$mems --gyro-output-units deg/s -o @OUT"
  "xsens|$xsens -o @OUT"
  "xsens-quiet|-q $xsens -o @OUT"
  "xsens-json|$xsens --json -o @OUT"
  "xsens-motions|$xsens --motions -o @OUT"
  "xsens-matrix|$xsens --gyro-model matrix -o @OUT"
  "xsens-matrix-json|$xsens --gyro-model matrix --json -o @OUT"
  "xsens-gsens|$xsens --gyro-model g-sensitive -o @OUT"
  "xsens-gsens-json|$xsens --gyro-model g-sensitive --json -o @OUT"
  "xsens-biasfit|$xsens --gyro-bias fit -o @OUT"
  "xsens-biasfit-json|$xsens --gyro-bias fit --json -o @OUT"
  "xsens-matrix-biasfit|$xsens --gyro-model matrix --gyro-bias fit -o @OUT"
  "xsens-gsens-auto-bias|$xsens --gyro-model g-sensitive --gyro-bias auto --json -o @OUT"
  "sunsided|$sunsided -o @OUT"
  "sunsided-json|$sunsided --json -o @OUT"
  "sunsided-gsens|$sunsided --gyro-model g-sensitive -o @OUT"
  "sunsided-temp|$sunsided --gyro-bias temperature --json -o @OUT"
  "tedaldi|$tedaldi -o @OUT"
  "tedaldi-json|$tedaldi --json -o @OUT"
  "ferraris|$ferraris -o @OUT"
  "px4|$data/px4_ulog/sample.ulg -o @OUT"
  "px4-tagged|$data/px4_ulog/sample_logging_tagged_and_default_params.ulg -o @OUT"
  "husky|$data/ros_bags/rl_husky_test1/test1.bag -o @OUT"
  "ardrone|$data/ros_bags/rl_ardrone_test3/test3.bag -o @OUT"
  "turtlebot|$data/ros_bags/fuse_turtlebot3_sim/turtlebot3.bag -o @OUT"
  "mcap|$data/ros_bags/rerun_ros2_sensor_msgs_mcap/rosbag2_2025_09_10-13_03_56_0.mcap -o @OUT"
)

# Runs binary $1 on case $2 in directory $3: stdout, stderr, rc, out.yaml there. The binary is
# called as ./plumb from its own copy's directory, so that argv[0] (which a calibration file or
# message may quote) is the same for both builds.
run_case() {
  local bin=$1 args=$2 dir=$3
  mkdir -p "$dir"
  cp "$bin" "$dir/plumb"
  # shellcheck disable=SC2086
  (cd "$dir" && ./plumb calibrate ${args//@OUT/out.yaml} >stdout 2>stderr; echo $? >rc)
  rm -f "$dir/plumb"
}

fail=0
for c in "${cases[@]}"; do
  name=${c%%|*}
  args=${c#*|}
  run_case "$old" "$args" "$work/$name/old"
  run_case "$new" "$args" "$work/$name/new"
  diffs=""
  for f in stdout stderr rc out.yaml; do
    if [ -e "$work/$name/old/$f" ] || [ -e "$work/$name/new/$f" ]; then
      cmp -s "$work/$name/old/$f" "$work/$name/new/$f" 2>/dev/null || diffs+=" $f"
    fi
  done
  if [ -z "$diffs" ]; then
    echo "same       $name (exit $(cat "$work/$name/old/rc"))"
  else
    echo "DIFFERENT  $name:$diffs"
    for f in $diffs; do
      diff "$work/$name/old/$f" "$work/$name/new/$f" | head -20 | sed 's/^/    /'
    done
    fail=1
  fi
done
exit $fail
