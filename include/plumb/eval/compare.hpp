#pragma once
/// @file
/// Two calibrations judged on one log: their parameters side by side and their residuals on
/// the same still poses (RMSE of |a| − g over the pose means) and the same motions (RMS
/// gravity-prediction error), each calibration's gyroscope carrying the gravity directions
/// of its own accelerometer.

#include <optional>
#include <vector>

#include "plumb/detect/poses.hpp"
#include "plumb/detect/still_pose.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::eval {

struct CompareOptions {
  /// How the log's poses are found (both calibrations are scored on the same poses).
  detect::PoseDetectionOptions detection;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const { return detection.IsValid(error); }
};

struct SensorScore {
  double accel_rmse = 0.0;             ///< RMSE of |a| − g over the pose means [A's output units]
  std::optional<double> gyro_rms_deg;  ///< RMS gravity-prediction error [deg]
};

struct Comparison {
  std::size_t poses = 0, motions = 0;
  SensorScore a, b;
  std::vector<std::string> notes;
};

/// Scores both calibrations on `log`. Throws InputError when they cannot both apply to it
/// (different input units, no accelerometer), DataError when the log has no still poses.
Comparison compare_calibrations(const models::ImuCalibration& a, const models::ImuCalibration& b,
                                const io::ImuLog& log, const CompareOptions& options = {});

}  // namespace plumb::eval
