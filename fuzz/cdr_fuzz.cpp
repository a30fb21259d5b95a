// libFuzzer target: the message decoders (ROS 2 CDR with its encapsulation header and
// alignment, ROS 1 serialization) and the message-definition check. The first byte picks the
// type (bits 0-1: Imu, MagneticField, Temperature) and the encoding (bit 2: ROS 1); the rest
// is one message, and also read as a definition text.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "io/bag/ros_messages.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plumb::io::bag;
  if (size < 1) return 0;
  const MsgType types[] = {MsgType::kImu, MsgType::kMag, MsgType::kTemp, MsgType::kImu};
  const MsgType t = types[data[0] & 3];
  const Encoding e = (data[0] & 4) != 0 ? Encoding::kRos1 : Encoding::kCdr;
  const std::string_view body(reinterpret_cast<const char*>(data) + 1, size - 1);
  Decoded d;
  std::string error;
  const bool ok = decode(e, t, body, d, error);
  if (ok == !error.empty()) __builtin_trap();  // an error message exactly when refused
  (void)check_definition(t, e, std::string(body));
  return 0;
}
