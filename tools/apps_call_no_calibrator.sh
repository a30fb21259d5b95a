#!/usr/bin/env bash
# The command-line tool holds no algorithm: no file in apps/ calls a sensor calibrator or a fit
# directly; they go through calib::calibrate (the pipeline every front end uses).
#   apps_call_no_calibrator.sh SOURCE_DIR   (CTest: lint.AppsCallNoCalibrator)
set -euo pipefail
hits=$(grep -nE '\b(calibrate_accel|calibrate_gyro|calibrate_mag|accel_with_known_model|fit_accel|fit_mag|align_mag_to_accel|choose_accel_model)\s*\(' "$1"/apps/plumb/*.cpp "$1"/apps/plumb/*.hpp || true)
if [[ -n "$hits" ]]; then
  echo "apps/ calls a calibrator directly (use calib::calibrate):"
  echo "$hits"
  exit 1
fi
echo "apps/: no calibrator called directly"
