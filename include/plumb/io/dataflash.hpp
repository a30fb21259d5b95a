#pragma once
/// @file
/// ArduPilot DataFlash logs (`.BIN`, by their first bytes) read as IMU logs. The accelerometer
/// and gyroscope come from `IMU` (each instance: the `I` field of newer logs, IMU2/IMU3 in
/// older ones; with its temperature `T`) or from the high-rate `ACC` and `GYR` messages (ACC1..3
/// and GYR1..3 in older logs; paired by sample time); the magnetometer from `MAG` (MAG2, MAG3).
/// ArduPilot logs all of them after its calibration (offsets, scales, board rotation applied):
/// AutopilotStage::kCorrected. Which message is read is chosen from the counts (ACC/GYR when
/// at least as dense as IMU) unless ReadOptions::topic and mag_topic name one (`IMU:1`,
/// `ACC:0`, `MAG:0`); the choice is in ImuLog::imu_source and mag_source. Times come from
/// SampleUS, TimeUS or the older TimeMS. A file cut short is read up to the damage, with a
/// warning saying where it stopped. See docs/drone_logs.md.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/row_source.hpp"

namespace plumb::io {

/// True when `path` is a regular file starting with a DataFlash FMT message (0xA3 0x95 0x80).
bool is_dataflash(const std::string& path);

/// One message type (and instance, for the sensor messages) of a DataFlash log, as
/// `plumb inspect` lists it.
struct DataflashTopic {
  std::string name;       ///< "IMU", "ACC", "GYR", "MAG" (older numbered names folded in), "PARM"
  int instance = 0;       ///< the `I` field, or the number of an older name (IMU2: 1)
  std::string logged_as;  ///< the message name in the file ("IMU2", "ACC1")
  std::uint64_t messages = 0;
  double first_s = 0.0;  ///< first time [s since the autopilot booted]
  double last_s = 0.0;   ///< last time [s]
  double rate_hz = 0.0;  ///< (messages - 1) / (last_s - first_s); 0 with < 2 messages
  /// Range of the temperature field (`T`, older `Temp`) [degC]; NaN when it has none.
  double temp_min_c = 0.0, temp_max_c = 0.0;
  /// kCorrected for the sensor messages; kNotAutopilot for the others.
  AutopilotStage stage = AutopilotStage::kNotAutopilot;
  std::string units;  ///< the sensor fields' units as FMTU states them; empty: none stated
};

/// What a DataFlash log holds.
struct DataflashContents {
  std::string format;    ///< "ArduPilot DataFlash, times in TimeUS"
  std::string firmware;  ///< the first MSG or VER text naming the firmware; empty: none
  std::vector<DataflashTopic> topics;  ///< every message type with messages, in file order
  std::size_t parameters = 0;          ///< distinct PARM names
  std::uint64_t unit_messages = 0;     ///< FMTU messages (units stated)
  std::string skipped;                 ///< garbage and unknown types skipped; empty: none
  std::string damage;                  ///< where reading stopped early; empty if read to its end

  /// True when an accelerometer, gyroscope or magnetometer message is present.
  [[nodiscard]] bool has_sensor_data() const;
};

/// Reads the whole file and counts each message type's messages.
DataflashContents list_dataflash(const std::string& path);

/// The parameters the log records (PARM), name → value, as they stood when logging began
/// (the first value each has; a change logged later is not applied).
std::map<std::string, double> dataflash_parameters(const std::string& path);

/// Reads the chosen IMU (and magnetometer) messages as an ImuLog: times in seconds from the
/// first IMU sample, m/s^2, rad/s, gauss (the logged milligauss divided by 1000), degC.
/// Throws InputError naming the file when a named message is missing or the file holds no
/// sensor messages.
ImuLog read_dataflash(const std::string& path, const ReadOptions& options = {});

/// The IMU samples one row at a time (t, ax..az, gx..gz[, temp]), in bounded memory.
std::unique_ptr<RowSource> open_dataflash_rows(const std::string& path, const ReadOptions& options);

}  // namespace plumb::io
