#pragma once
// How the tests read the public recordings in ../shared/data where a recording needs more
// than the defaults: one place for each recording's layout and detector settings.

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::test {

/// ck_explorer_acc_mag's logs have no timestamps: 50 Hz, as its SOURCE.md gives.
inline io::ReadOptions ck_explorer_read_options() {
  io::ReadOptions ro;
  ro.rate_hz = 50;
  return ro;
}

/// ck_explorer's acc_log.csv: a logger that kept only still segments (no still start, no
/// motion between them), so a 1 s still start and 0.5 s windows and poses.
inline calib::AccelCalibrationOptions ck_explorer_accel_options() {
  calib::AccelCalibrationOptions o;
  o.detector.min_still_start_s = 1.0;
  o.detector.window_s = 0.5;
  o.detector.min_pose_s = 0.5;
  return o;
}

}  // namespace plumb::test
