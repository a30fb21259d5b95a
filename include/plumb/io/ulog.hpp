#pragma once
/// @file
/// PX4 ULog files (`.ulg`, by their first bytes) read as IMU logs. The accelerometer and
/// gyroscope come from `sensor_accel` and `sensor_gyro` (one instance, paired by sample time;
/// before PX4's calibration), `sensor_combined` (after it) or `vehicle_imu` (after it, as
/// integrated deltas); the magnetometer from `sensor_mag` (before) or `vehicle_magnetometer`
/// (after); the temperature from the raw messages' field. Which message is read is chosen
/// from the counts (the raw one when it is at least as dense) unless ReadOptions::topic and
/// mag_topic name one (`sensor_accel:1`, `sensor_combined`, `vehicle_imu:2`); the choice and
/// its stage are in ImuLog::imu_source and mag_source. A file cut short is read up to the
/// damage, with a warning saying where it stopped. See docs/drone_logs.md.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/row_source.hpp"

namespace plumb::io {

/// True when `path` starts with ULog's magic bytes.
bool is_ulog(const std::string& path);

/// One subscription (a topic and its instance) of a ULog, as `plumb inspect` lists it.
struct UlogTopic {
  std::string name;
  int instance = 0;             ///< the subscription's multi_id
  std::uint32_t device_id = 0;  ///< of the first message, where the topic has one; 0: none
  std::uint64_t messages = 0;
  double first_s = 0.0;  ///< first timestamp [s since the autopilot booted]
  double last_s = 0.0;   ///< last timestamp [s]
  double rate_hz = 0.0;  ///< (messages - 1) / (last_s - first_s); 0 with < 2 messages
  /// Range of the `temperature` field [degC]; NaN when the topic has none (or only NaN).
  double temp_min_c = 0.0, temp_max_c = 0.0;
  /// The sensor topics' stage against PX4's calibration; kNotAutopilot for other topics.
  AutopilotStage stage = AutopilotStage::kNotAutopilot;
};

/// What a ULog holds.
struct UlogContents {
  std::string format;                       ///< "ULog version 1", with appended data when there is
  std::map<std::string, std::string> info;  ///< information messages (sys_name, ver_sw, ...)
  std::vector<UlogTopic> topics;            ///< every subscription, in the order they came
  std::size_t parameters = 0, default_parameters = 0;
  std::uint64_t logged_strings = 0, tagged_strings = 0;
  std::uint64_t dropouts = 0, dropout_ms = 0;
  std::uint64_t cut_at_append = 0;  ///< messages dropped where data was appended
  std::string damage;               ///< where reading stopped early; empty if read to its end

  /// True when an accelerometer, gyroscope or magnetometer topic holds messages.
  [[nodiscard]] bool has_sensor_data() const;
};

/// Reads the whole file and counts each subscription's messages.
UlogContents list_ulog(const std::string& path);

/// The parameters a ULog records, name → value (int32 ones as their integer), as they stood
/// when logging began (the definitions section; a change logged later is not applied).
std::map<std::string, double> ulog_parameters(const std::string& path);

/// Reads the chosen IMU (and magnetometer) messages as an ImuLog: times in seconds from the
/// first IMU sample (sample times where the message has them), the units PX4 logs (m/s^2,
/// rad/s, gauss, degC). Throws InputError naming the file when a named topic is missing or
/// the file holds no sensor messages.
ImuLog read_ulog(const std::string& path, const ReadOptions& options = {});

/// The IMU samples one row at a time (t, ax..az, gx..gz[, temp]), in bounded memory.
std::unique_ptr<RowSource> open_ulog_rows(const std::string& path, const ReadOptions& options);

}  // namespace plumb::io
