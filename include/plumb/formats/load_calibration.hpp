#pragma once
/// @file
/// A calibration from a file of either kind plumb reads: its own YAML
/// (io/calibration_file.hpp), or imu_tk's `.calib` files: `ACC.calib` for the accelerometer,
/// `ACC.calib,GYRO.calib` for both (formats/imu_tk.hpp).

#include <string>

#include "plumb/core/units.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::formats {

/// imu_tk's files carry no units: the units their numbers are in.
struct LoadOptions {
  AccelUnits imu_tk_accel_input = AccelUnits::kCounts;
  AccelUnits imu_tk_accel_output = AccelUnits::kMetersPerSecond2;
  GyroUnits imu_tk_gyro_input = GyroUnits::kCounts;
  GyroUnits imu_tk_gyro_output = GyroUnits::kRadPerSecond;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// Reads the calibration `spec` names: a plumb YAML file, or `ACC.calib[,GYRO.calib]`
/// (any name containing `.calib`). Throws InputError naming the file on a malformed one.
models::ImuCalibration load_calibration(const std::string& spec, const LoadOptions& options = {});

}  // namespace plumb::formats
