#pragma once
/// @file
/// A thermal calibration as the autopilots' parameters, each in its own convention (see
/// docs/thermal.md for the sources):
///
/// - PX4 (`TC_A0_*`, `TC_G0_*`): offset(T) = Σ_k X_k·(T' − TREF)^k with T' = T clamped to
///   [TMIN, TMAX], subtracted from the sensor's reading before CAL_ACC/CAL_GYRO's offset and
///   scale; X0 included; m/s^2 and rad/s; applied to the sensor whose device id is TC_*_ID.
/// - ArduPilot (`INS_TCAL1_*`): correction(T) = Σ_{k=1..3} c_k·1e-6·(T' − Tmid)^k, Tmid =
///   (TMIN + TMAX)/2, no constant term; the reading less correction(T) plus correction at the
///   temperature its offsets were calibrated at (INS_ACC1_CALTEMP, INS_GYR1_CALTEMP).

#include <cstdint>
#include <string>
#include <vector>

#include "plumb/calib/thermal_fit.hpp"
#include "plumb/formats/autopilot_params.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::formats {

struct ThermalExportOptions {
  int instance = 0;  ///< the sensor's index: PX4's TC_A<i>/TC_G<i> (0..3), ArduPilot's TCAL<i+1>
  /// PX4 applies TC_A<i>_* to the accelerometer whose device id equals TC_A<i>_ID (so too the
  /// gyroscope's); 0: unknown, and PX4's export is refused for a fitted sensor.
  std::uint32_t accel_device_id = 0, gyro_device_id = 0;
};

/// TC_A_ENABLE, TC_A<i>_ID, _TMIN, _TMAX, _TREF, _X0_0 .. _X3_2, and the same for TC_G, for
/// each fitted sensor. Throws InputError for a fitted sensor without a device id or an
/// instance out of range.
std::vector<AutopilotParam> px4_thermal_params(const calib::ThermalCalibration& cal,
                                               const ThermalExportOptions& options);

/// INS_TCAL<i+1>_ENABLE, _TMIN, _TMAX, _ACC1_X .. _ACC3_Z, _GYR1_X .. _GYR3_Z (a sensor not
/// fitted: zeros, no correction). Throws DataError when ArduPilot would not apply it
/// (Tmid <= 0 degC) or TMIN/TMAX fall outside the parameters' range (-70 .. 80 degC).
std::vector<AutopilotParam> ardupilot_thermal_params(const calib::ThermalCalibration& cal,
                                                     const ThermalExportOptions& options);

/// The device ids a ULog names for the accelerometer and gyroscope `log` was read from
/// (`sensor_accel:i`, `sensor_gyro:i`); zeros for other logs.
ThermalExportOptions thermal_ids_of(const std::string& path, const io::ImuLog& log);

}  // namespace plumb::formats
