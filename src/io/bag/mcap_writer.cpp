// `plumb apply` with an MCAP out: the bag's messages copied to a new MCAP (top-level
// records, no chunks or summary: every MCAP reader takes that, and a crash leaves a file
// that still reads), the Imu topic's accelerometer and gyroscope replaced by their corrected
// values in place in each message's bytes.

#include <fmt/format.h>

#include <cstring>
#include <map>

#include "io/bag/bag_sample.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/atomic_file.hpp"

namespace plumb::io::bag {
namespace {

class McapOut {
 public:
  McapOut(const std::string& path, const std::string& input) : file_(path, {input}) {
    buf_.append("\x89MCAP0\r\n", 8);
  }
  void record(std::uint8_t op, const std::string& content) {
    put<std::uint8_t>(op);
    put<std::uint64_t>(content.size());
    buf_ += content;
    if (buf_.size() > (1u << 20)) {
      file_.write(buf_);
      buf_.clear();
    }
  }
  void finish() {
    std::string data_end;
    append<std::uint32_t>(data_end, 0);  // data section CRC: not computed
    record(0x0F, data_end);
    std::string footer;
    append<std::uint64_t>(footer, 0);  // no summary
    append<std::uint64_t>(footer, 0);
    append<std::uint32_t>(footer, 0);
    record(0x02, footer);
    buf_.append("\x89MCAP0\r\n", 8);
    file_.write(buf_);
    file_.commit();
  }
  template <typename T>
  static void append(std::string& s, T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      s += static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF);
  }
  static void append_str(std::string& s, std::string_view v) {
    append<std::uint32_t>(s, static_cast<std::uint32_t>(v.size()));
    s += v;
  }

 private:
  template <typename T>
  void put(T v) {
    append<T>(buf_, v);
  }
  AtomicFile file_;
  std::string buf_;
};

void put_f64(std::string& bytes, std::size_t at, double v, bool big_endian) {
  std::uint64_t u;
  std::memcpy(&u, &v, 8);
  for (std::size_t i = 0; i < 8; ++i)
    bytes[at + (big_endian ? 7 - i : i)] = static_cast<char>((u >> (8 * i)) & 0xFF);
}

// The Imu message's accelerometer and gyroscope replaced in `bytes` by their corrected values.
void correct_imu(const McapCorrection& fix, const Decoded& d, Row& row, std::string& bytes) {
  row.value.fill(std::numeric_limits<double>::quiet_NaN());
  row.value[static_cast<int>(Role::kTime)] = static_cast<double>(d.stamp_ns) / 1e9;
  for (int k = 0; k < 3; ++k) {
    row.value[static_cast<int>(Role::kAx) + k] = d.a[k];
    row.value[static_cast<int>(Role::kGx) + k] = d.w[k];
  }
  fix.imu(row);
  for (int k = 0; k < 3; ++k) {
    put_f64(bytes, d.a_offset + 8 * k,
            row.value[static_cast<int>(Role::kAx) + k] * fix.accel_to_mps2, d.big_endian);
    put_f64(bytes, d.w_offset + 8 * k,
            row.value[static_cast<int>(Role::kGx) + k] * fix.gyro_to_rads, d.big_endian);
  }
}

void correct_mag(const McapCorrection& fix, const Decoded& d, std::string& bytes) {
  const Eigen::Vector3d m = fix.mag(Eigen::Vector3d(d.a[0], d.a[1], d.a[2]) * fix.mag_scale);
  for (int k = 0; k < 3; ++k)
    put_f64(bytes, d.a_offset + 8 * k, m[k] / fix.mag_scale, d.big_endian);
}

// The schema and channel records of connection `c`, written as channel `id`.
void declare(McapOut& mcap, const Connection& c, std::uint16_t id) {
  std::string schema, ch;
  McapOut::append<std::uint16_t>(schema, id);
  McapOut::append_str(schema, c.type);
  McapOut::append_str(schema, c.encoding == Encoding::kRos1 ? "ros1msg" : "ros2msg");
  McapOut::append_str(schema, c.definition);
  mcap.record(0x03, schema);
  McapOut::append<std::uint16_t>(ch, id);
  McapOut::append<std::uint16_t>(ch, id);
  McapOut::append_str(ch, c.topic);
  McapOut::append_str(ch, c.encoding_name);
  McapOut::append<std::uint32_t>(ch, 0);  // no metadata
  mcap.record(0x04, ch);
}

}  // namespace

McapWriteStats write_corrected_mcap(const std::string& in, const std::string& out,
                                    const ReadOptions& options, const McapCorrection& fix) {
  auto stream = open_stream(in);
  const Selection sel = select_topics(stream->catalog(), options, in);
  if (sel.imu.empty()) throw InputError(fmt::format("{}: no sensor_msgs/Imu topic to correct", in));
  McapOut mcap(out, in);
  {
    std::string header;
    const bool ros1 = kind_of(in) == Kind::kRos1;
    McapOut::append_str(header, ros1 ? "ros1" : "ros2");
    McapOut::append_str(header, "plumb apply");
    mcap.record(0x01, header);
  }
  std::map<std::size_t, std::uint16_t> channel;  // connection -> channel id (0: not written)
  McapWriteStats stats;
  Message m;
  Row row;
  std::string bytes, rec;
  while (stream->next(m)) {
    const Connection& c = stream->connections()[m.connection];
    auto [it, added] = channel.try_emplace(m.connection, 0);
    if (added && c.encoding != Encoding::kOther && channel.size() < 65535) {
      it->second = static_cast<std::uint16_t>(channel.size());
      declare(mcap, c, it->second);
    }
    if (it->second == 0) {
      ++stats.skipped;
      continue;
    }
    bytes.assign(m.data);
    const MsgType type = msg_type(c.type);
    const bool imu = c.topic == sel.imu && type == MsgType::kImu;
    const bool mag = fix.mag && !sel.mag.empty() && c.topic == sel.mag && type == MsgType::kMag;
    if (imu || mag) {
      Decoded d;
      std::string error;
      if (!decode(c.encoding, type, m.data, d, error))
        throw InputError(
            fmt::format("{}: message {} on '{}': {}", in, m.index + 1, c.topic, error));
      if (imu) correct_imu(fix, d, row, bytes);
      if (mag) correct_mag(fix, d, bytes);
      ++(imu ? stats.corrected : stats.mag_corrected);
    }
    rec.clear();
    McapOut::append<std::uint16_t>(rec, it->second);
    McapOut::append<std::uint32_t>(rec, static_cast<std::uint32_t>(m.index));
    McapOut::append<std::uint64_t>(rec, static_cast<std::uint64_t>(m.receive_ns));
    McapOut::append<std::uint64_t>(rec, static_cast<std::uint64_t>(m.receive_ns));
    rec += bytes;
    mcap.record(0x05, rec);
    ++stats.messages;
  }
  if (!stream->damage().empty())
    throw InputError(stream->damage() + "; no corrected file written from a damaged input");
  mcap.finish();
  return stats;
}

}  // namespace plumb::io::bag
