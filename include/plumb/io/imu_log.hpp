#pragma once
/// @file
/// An IMU recording in memory: timestamps and raw readings of each sensor present, in the
/// units they were logged in. Produced by read_log() from one file with all columns, or by
/// read_split_logs() from one file per sensor (imu_tk's `t x y z` files).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "plumb/core/units.hpp"
#include "plumb/io/log_reader.hpp"

namespace plumb::io {

/// Where an autopilot's readings stand against the autopilot's own calibration: raw (as the
/// driver published them, before the autopilot's offsets, scales and thermal correction) or
/// corrected (after them). kNotAutopilot for every log that is not an autopilot's.
enum class AutopilotStage { kNotAutopilot, kRaw, kCorrected };
std::string_view to_string(AutopilotStage s);

/// The message of an autopilot log a sensor's readings were read from.
struct AutopilotSource {
  std::string message;  ///< "sensor_combined", "sensor_accel:1 + sensor_gyro:1", "IMU[0]"
  AutopilotStage stage = AutopilotStage::kNotAutopilot;
  std::uint32_t device_id = 0;  ///< the sensor's device id where the log names one; 0: none
};

/// One recording. Accelerometer, gyroscope and temperature share the time base `t_s`; the
/// magnetometer has its own (`mag_t_s`), since it often runs at another rate or comes from
/// another file. A sensor that is absent has empty vectors.
struct ImuLog {
  std::string source;                      ///< file name(s), for messages
  std::vector<double> t_s;                 ///< sample times [s], strictly increasing
  bool timestamps_synthesised = false;     ///< true when t_s was made from a rate
  double rate_hz = 0.0;                    ///< mean sampling rate of t_s [Hz]
  std::vector<Eigen::Vector3d> accel_raw;  ///< accelerometer readings [accel_units]
  std::vector<Eigen::Vector3d> gyro_raw;   ///< gyroscope readings [gyro_units]
  std::vector<double> temp_c;              ///< temperature [degC], empty if absent
  std::vector<double> mag_t_s;             ///< magnetometer sample times [s]
  std::vector<Eigen::Vector3d> mag_raw;    ///< magnetometer readings [mag_units]
  std::optional<AccelUnits> accel_units;   ///< as given or hinted by a column name; unset: detect
  std::optional<GyroUnits> gyro_units;
  std::optional<MagUnits> mag_units;
  AutopilotSource imu_source;          ///< autopilot logs: accelerometer and gyroscope message
  AutopilotSource mag_source;          ///< autopilot logs: magnetometer message
  std::vector<std::string> decisions;  ///< what the reader decided, for the user
  std::vector<std::string> warnings;   ///< what the user should know (skipped rows, gaps)

  [[nodiscard]] std::size_t size() const { return t_s.size(); }
  [[nodiscard]] bool has_accel() const { return !accel_raw.empty(); }
  [[nodiscard]] bool has_gyro() const { return !gyro_raw.empty(); }
  [[nodiscard]] bool has_mag() const { return !mag_raw.empty(); }
  [[nodiscard]] bool has_temp() const { return !temp_c.empty(); }
  [[nodiscard]] double duration_s() const { return t_s.empty() ? 0.0 : t_s.back() - t_s.front(); }
};

/// Reads a whole log with every sensor's columns. Throws InputError on malformed input.
ImuLog read_log(const std::string& path, const ReadOptions& options = {});

/// Which sensor a per-sensor file holds.
enum class SensorFile { kAccel, kGyro, kMag };
/// A reader of a per-sensor file, its columns (`t x y z`, `x y z`, or a header such as
/// `t,x,y,z`) read as that sensor's roles; as `options` name them when they do.
std::unique_ptr<LogReader> open_sensor_file(const std::string& path, const ReadOptions& options,
                                            SensorFile sensor);

/// Files of a recording kept one per sensor; any may be empty (not given).
struct SplitPaths {
  std::string accel, gyro, mag;
};
/// Reads one file per sensor (`t x y z`, or with a header). Accelerometer and gyroscope must
/// share their timestamps row by row (as imu_tk's files do); the magnetometer keeps its own.
ImuLog read_split_logs(const SplitPaths& paths, const ReadOptions& options = {});

}  // namespace plumb::io
