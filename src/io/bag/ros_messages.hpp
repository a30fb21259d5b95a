#pragma once
// Decoding sensor_msgs/Imu, MagneticField and Temperature from their two wire formats (ROS 2
// CDR with its encapsulation header, ROS 1 serialization), and checking a message definition
// carried in a file against the fields the decoder reads (internal).

#include <cstdint>
#include <string>
#include <string_view>

#include "io/bag/bag_stream.hpp"

namespace plumb::io::bag {

/// The message types plumb reads.
enum class MsgType { kImu, kMag, kTemp, kOther };

/// "sensor_msgs/msg/Imu" and "sensor_msgs/Imu" alike -> "sensor_msgs/Imu".
std::string normalized_type(std::string_view type);
MsgType msg_type(std::string_view type);
/// The ROS 1 spelling of a type plumb reads ("sensor_msgs/Imu").
std::string_view type_name(MsgType t);

/// One decoded message: the header stamp and the values of its type.
struct Decoded {
  std::int64_t stamp_ns = 0;  ///< header stamp [ns since the writer's epoch]
  double a[3] = {0, 0, 0};    ///< Imu linear_acceleration [m/s^2] or MagneticField [T]
  double w[3] = {0, 0, 0};    ///< Imu angular_velocity [rad/s]
  double temp = 0;            ///< Temperature [degC]
  /// Where `a` and `w` start in the message bytes (encapsulation header included), and the
  /// byte order, so a writer can put corrected values in their place.
  std::size_t a_offset = 0, w_offset = 0;
  bool big_endian = false;
};

/// Decodes `data`; false with `error` saying what is wrong (too short, an unknown CDR kind).
bool decode(Encoding e, MsgType t, std::string_view data, Decoded& out, std::string& error);

/// Empty when `definition` (a .msg text with `MSG:` sections, as MCAP schemas, ROS 1
/// connection headers and rosbag2's message_definitions carry it) declares the fields in the
/// order and of the types the decoder reads, or is empty; else what differs.
std::string check_definition(MsgType t, Encoding e, const std::string& definition);

}  // namespace plumb::io::bag
