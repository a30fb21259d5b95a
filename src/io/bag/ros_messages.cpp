#include "io/bag/ros_messages.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <vector>

namespace plumb::io::bag {
namespace {

// A reader of the message body: little- or big-endian, with CDR's alignment (relative to the
// first byte after the encapsulation header) or none (ROS 1).
class Wire {
 public:
  Wire(std::string_view d, bool big_endian, bool aligned)
      : d_(d), big_(big_endian), aligned_(aligned) {}
  void align(std::size_t n) {
    if (aligned_) pos_ = (pos_ + n - 1) / n * n;
  }
  // Fixed-width reads by memcpy and one byte swap when the message's order is not the
  // host's: the decoder runs once per message of an hour-long bag.
  template <typename U>
  U get() {
    align(sizeof(U));
    if (pos_ + sizeof(U) > d_.size()) {
      ok_ = false;
      return 0;
    }
    U u;
    std::memcpy(&u, d_.data() + pos_, sizeof(U));
    if (big_ != (std::endian::native == std::endian::big)) {
      if constexpr (sizeof(U) == 8) u = __builtin_bswap64(u);
      if constexpr (sizeof(U) == 4) u = __builtin_bswap32(u);
    }
    pos_ += sizeof(U);
    return u;
  }
  std::uint32_t u32() { return get<std::uint32_t>(); }
  double f64() {
    const std::uint64_t u = get<std::uint64_t>();
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  /// Passes over `n` doubles (orientation, covariances) without decoding them.
  void skip_f64(std::size_t n) {
    align(8);
    skip(8 * n);
  }
  void skip(std::uint64_t n) {
    if (n > d_.size() - std::min(pos_, d_.size())) {
      ok_ = false;
      pos_ = d_.size();
      return;
    }
    pos_ += n;
  }
  [[nodiscard]] bool ok() const { return ok_; }
  /// Where the next 8-aligned double starts.
  std::size_t next_f64() {
    align(8);
    return pos_;
  }

 private:
  std::string_view d_;
  std::size_t pos_ = 0;
  bool big_, aligned_;
  bool ok_ = true;
};

void vec3(Wire& w, double* v) {
  for (int k = 0; k < 3; ++k) v[k] = w.f64();
}

// std_msgs/Header: ROS 1 has `uint32 seq` and u32 secs; ROS 2 an int32 sec. Strings: ROS 1's
// length counts the bytes, CDR's the bytes and a NUL.
std::int64_t header(Wire& w, bool ros1) {
  if (ros1) w.u32();
  const std::uint32_t sec_bits = w.u32();
  const std::int64_t sec = ros1 ? static_cast<std::int64_t>(sec_bits)
                                : static_cast<std::int64_t>(static_cast<std::int32_t>(sec_bits));
  const auto nsec = static_cast<std::int64_t>(w.u32());
  w.skip(w.u32());  // frame_id
  return sec * 1000000000 + nsec;
}

}  // namespace

std::string normalized_type(std::string_view type) {
  std::string t(type);
  if (const auto p = t.find("/msg/"); p != std::string::npos) t.erase(p, 4);
  return t;
}

MsgType msg_type(std::string_view type) {
  const std::string t = normalized_type(type);
  if (t == "sensor_msgs/Imu") return MsgType::kImu;
  if (t == "sensor_msgs/MagneticField") return MsgType::kMag;
  if (t == "sensor_msgs/Temperature") return MsgType::kTemp;
  return MsgType::kOther;
}

std::string_view type_name(MsgType t) {
  switch (t) {
    case MsgType::kImu:
      return "sensor_msgs/Imu";
    case MsgType::kMag:
      return "sensor_msgs/MagneticField";
    case MsgType::kTemp:
      return "sensor_msgs/Temperature";
    case MsgType::kOther:
      break;
  }
  return "?";
}

bool decode(Encoding e, MsgType t, std::string_view data, Decoded& out, std::string& error) {
  bool big = false;
  const bool ros1 = e == Encoding::kRos1;
  if (e == Encoding::kCdr) {
    if (data.size() < 4) {
      error = fmt::format("{} bytes, shorter than a CDR header", data.size());
      return false;
    }
    const int kind = static_cast<unsigned char>(data[1]);
    if (data[0] != 0 || (kind != 0 && kind != 1)) {
      error = fmt::format("CDR representation 0x{:02x}{:02x}, not plain CDR (0x0000/0x0001)",
                          static_cast<unsigned char>(data[0]), kind);
      return false;
    }
    big = kind == 0;
    data.remove_prefix(4);
  } else if (e != Encoding::kRos1) {
    error = "an encoding other than cdr or ros1";
    return false;
  }
  Wire w(data, big, !ros1);
  const std::size_t origin = ros1 ? 0 : 4;
  out.big_endian = big;
  out.stamp_ns = header(w, ros1);
  if (t == MsgType::kImu) {
    w.skip_f64(4 + 9);  // orientation and its covariance
    out.w_offset = origin + w.next_f64();
    vec3(w, out.w);
    w.skip_f64(9);
    out.a_offset = origin + w.next_f64();
    vec3(w, out.a);
  } else if (t == MsgType::kMag) {
    out.a_offset = origin + w.next_f64();
    vec3(w, out.a);
  } else if (t == MsgType::kTemp) {
    out.temp = w.f64();
  }
  if (!w.ok()) {
    error = fmt::format("{} bytes, too short for a {}", data.size() + (ros1 ? 0 : 4), type_name(t));
    return false;
  }
  return true;
}

namespace {

// The fields of each section of a .msg text: "" for the top level, "pkg/Type" for each `MSG:`
// section; each field "type name", the type without its package (Header, Vector3, float64[9]).
using Sections = std::map<std::string, std::vector<std::string>>;

std::string short_type(std::string t) {
  if (const auto p = t.find("/msg/"); p != std::string::npos) t.erase(p, 4);
  if (const auto s = t.rfind('/'); s != std::string::npos) t = t.substr(s + 1);
  return t;
}

Sections sections_of(const std::string& text) {
  Sections s;
  std::string current;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (const auto h = line.find('#'); h != std::string::npos) line.erase(h);
    std::istringstream words(line);
    std::string type, name;
    if (!(words >> type)) continue;
    if (type.starts_with("====")) continue;
    if (type == "MSG:") {
      words >> current;
      current = short_type(current);
      continue;
    }
    if (!(words >> name) || name.find('=') != std::string::npos) continue;  // a constant
    std::string rest;
    if (words >> rest && rest.starts_with("=")) continue;  // "int8 A = 1"
    s[current].push_back(short_type(type) + " " + name);
  }
  return s;
}

std::string compare(const Sections& s, const std::string& section,
                    const std::vector<std::string>& expected, const std::string& what) {
  const auto it = s.find(section);
  if (it == s.end()) return {};  // a section the writer left out: nothing to check
  const auto& got = it->second;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (i >= got.size()) return fmt::format("{} ends before '{}'", what, expected[i]);
    if (got[i] != expected[i])
      return fmt::format("{} has '{}' where plumb reads '{}'", what, got[i], expected[i]);
  }
  return {};
}

}  // namespace

std::string check_definition(MsgType t, Encoding e, const std::string& definition) {
  if (definition.empty() || t == MsgType::kOther) return {};
  const Sections s = sections_of(definition);
  std::vector<std::string> top;
  if (t == MsgType::kImu)
    top = {"Header header",
           "Quaternion orientation",
           "float64[9] orientation_covariance",
           "Vector3 angular_velocity",
           "float64[9] angular_velocity_covariance",
           "Vector3 linear_acceleration",
           "float64[9] linear_acceleration_covariance"};
  else if (t == MsgType::kMag)
    top = {"Header header", "Vector3 magnetic_field", "float64[9] magnetic_field_covariance"};
  else
    top = {"Header header", "float64 temperature", "float64 variance"};
  const std::string name(type_name(t));
  const std::vector<std::pair<std::string, std::vector<std::string>>> checks = {
      {"", top},
      {"Vector3", {"float64 x", "float64 y", "float64 z"}},
      {"Quaternion", {"float64 x", "float64 y", "float64 z", "float64 w"}},
      {"Header", e == Encoding::kRos1
                     ? std::vector<std::string>{"uint32 seq", "time stamp", "string frame_id"}
                     : std::vector<std::string>{"Time stamp", "string frame_id"}},
      {"Time", {"int32 sec", "uint32 nanosec"}},
  };
  for (const auto& [section, fields] : checks) {
    const std::string what = section.empty() ? "its definition of " + name
                                             : fmt::format("the {} in its definition", section);
    if (std::string d = compare(s, section, fields, what); !d.empty()) return d;
  }
  return {};
}

}  // namespace plumb::io::bag
