#include "plumb/formats/load_calibration.hpp"

#include <optional>

#include "plumb/core/error.hpp"
#include "plumb/formats/imu_tk.hpp"
#include "plumb/io/calibration_file.hpp"

namespace plumb::formats {

bool LoadOptions::IsValid(std::string* error) const {
  if (imu_tk_accel_output == AccelUnits::kCounts || imu_tk_gyro_output == GyroUnits::kCounts) {
    if (error) *error = "imu_tk output units must be physical (g or m/s^2, rad/s or deg/s)";
    return false;
  }
  return true;
}

models::ImuCalibration load_calibration(const std::string& spec, const LoadOptions& options) {
  require_valid(options, "calibration loading options");
  if (spec.find(".calib") == std::string::npos) return io::read_calibration(spec);
  const auto comma = spec.find(',');
  const auto acc = read_imu_tk_calib(spec.substr(0, comma));
  std::optional<ImuTkTriad> gyr;
  if (comma != std::string::npos) gyr = read_imu_tk_calib(spec.substr(comma + 1));
  return from_imu_tk(acc, gyr ? &*gyr : nullptr, options.imu_tk_accel_input,
                     options.imu_tk_accel_output, options.imu_tk_gyro_input,
                     options.imu_tk_gyro_output);
}

}  // namespace plumb::formats
