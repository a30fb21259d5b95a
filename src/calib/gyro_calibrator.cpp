// The gyroscope calibration's entry: the problem built from the log, then one fit or the model
// choice (plumb/calib/gyro_problem.hpp).

#include "plumb/calib/gyro_calibrator.hpp"

#include "plumb/calib/gyro_problem.hpp"
#include "plumb/core/error.hpp"

namespace plumb::calib {

bool GyroCalibrationOptions::IsValid(std::string* error) const {
  if (choose_model && !choice.IsValid(error)) return false;
  if (output_units == GyroUnits::kCounts) {
    if (error) *error = "gyro output units must be rad/s or deg/s";
    return false;
  }
  if (num_threads < 1) {
    if (error) *error = "gyro num_threads must be at least 1";
    return false;
  }
  if (!(outlier_factor > 1)) {
    if (error) *error = "outlier_factor must exceed 1";
    return false;
  }
  return true;
}

GyroCalibration calibrate_gyro(const io::ImuLog& log, const AccelCalibration& accel,
                               const GyroCalibrationOptions& options) {
  require_valid(options, "gyroscope options");
  // Every refusal names the log (the accelerometer's do already).
  try {
    if (options.choose_model && (options.choice.vary_g_sensitivity ||
                                 (options.choice.vary_bias && !options.bias_temperature)))
      return choose_gyro_model(GyroProblem(log, accel, options), options);
    return fit_gyro(GyroProblem(log, accel, options), GyroModelSpec::of(options), options);
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
}

}  // namespace plumb::calib
