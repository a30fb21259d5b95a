#pragma once
/// @file
/// ROS recordings read as IMU logs: ROS 1 bags (format 2.0; uncompressed, bz2 or lz4
/// chunks), ROS 2 bag folders (metadata.yaml with .db3 sqlite3 or .mcap storage, or the
/// storage files alone) and MCAP files (ROS 2 `cdr` or ROS 1 `ros1` messages; zstd, lz4 or
/// uncompressed chunks; with or without a summary). The sensor_msgs/Imu topic gives the
/// accelerometer and the gyroscope, sensor_msgs/MagneticField the magnetometer and
/// sensor_msgs/Temperature the temperature, in REP 103's units (m/s^2, rad/s; tesla, read as
/// microtesla). A file cut short or damaged is read up to the damage, with a warning saying
/// where it stopped. read_log() and open_rows() hand bags here; see docs/bags.md.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/row_source.hpp"

namespace plumb::io {

/// True when `path` is a bag plumb reads (by its first bytes, or a rosbag2 folder).
bool is_bag(const std::string& path);

/// One topic of a bag, as `plumb inspect` lists it.
struct BagTopic {
  std::string name;
  std::string type;      ///< as the file spells it ("sensor_msgs/msg/Imu")
  std::string encoding;  ///< "cdr", "ros1", ...
  std::uint64_t messages = 0;
  double first_s = 0.0;  ///< first receive time [s since the recorder's epoch]
  double last_s = 0.0;   ///< last receive time [s]
  double rate_hz = 0.0;  ///< (messages - 1) / (last_s - first_s); 0 with < 2 messages
};

/// What a bag holds.
struct BagContents {
  std::string format;            ///< "ROS 1 bag (bz2 chunks)", "MCAP (zstd chunks)", ...
  std::vector<BagTopic> topics;  ///< every declared topic, also those without messages
  std::string damage;            ///< where reading stopped early; empty if read to its end

  /// True when a sensor_msgs/Imu or MagneticField topic holds messages (read_bag has
  /// something to read).
  [[nodiscard]] bool has_sensor_data() const;
};

/// Reads the whole bag and counts each topic's messages.
BagContents list_bag_topics(const std::string& path);

/// Reads a bag's IMU (and magnetometer and temperature) topics as an ImuLog: times in
/// seconds from the first IMU sample (the origin is in `decisions`). Throws InputError
/// naming the file and topic when a topic is missing, holds another type, or a message
/// does not decode.
ImuLog read_bag(const std::string& path, const ReadOptions& options = {});

/// The bag's IMU samples one row at a time (t, ax..az, gx..gz), in bounded memory.
std::unique_ptr<RowSource> open_bag_rows(const std::string& path, const ReadOptions& options);

}  // namespace plumb::io
