// The ULog reader on files written here byte by byte from the format's specification, each
// value known: nested formats, arrays, trailing padding left out of data messages,
// multi-instance subscriptions, information (also multi-part), parameters and their
// defaults, logged and tagged strings, dropouts, appended data with a message cut at the
// append point, unknown message types, incompatible flags, and files cut short.

#include "plumb/io/ulog_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "plumb/core/error.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/ulog.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

// Builds a ULog file's bytes.
class Builder {
 public:
  explicit Builder(bool flag_bits = true) {
    bytes_ = std::string("ULog\x01\x12\x35\x01", 8);
    put<std::uint64_t>(1234);
    if (flag_bits) {
      flags_at_ = bytes_.size();
      msg('B', std::string(40, '\0'));
    }
  }
  template <typename T>
  static std::string raw(T v) {
    std::string s(sizeof v, '\0');
    std::memcpy(s.data(), &v, sizeof v);
    return s;
  }
  template <typename T>
  void put(T v) {
    bytes_ += raw(v);
  }
  void msg(char type, const std::string& body) {
    put<std::uint16_t>(static_cast<std::uint16_t>(body.size()));
    bytes_ += type;
    bytes_ += body;
  }
  void format(const std::string& text) { msg('F', text); }
  void info(const std::string& key, const std::string& value) {
    msg('I', std::string(1, static_cast<char>(key.size())) + key + value);
  }
  void info_multi(bool continued, const std::string& key, const std::string& value) {
    msg('M', std::string(1, continued ? 1 : 0) + std::string(1, static_cast<char>(key.size())) +
                 key + value);
  }
  void param(const std::string& key, const std::string& value, int defaults = -1) {
    std::string body = std::string(1, static_cast<char>(key.size())) + key + value;
    if (defaults >= 0) body = std::string(1, static_cast<char>(defaults)) + body;
    msg(defaults >= 0 ? 'Q' : 'P', body);
  }
  void subscribe(std::uint8_t multi, std::uint16_t id, const std::string& name) {
    msg('A', std::string(1, static_cast<char>(multi)) + raw(id) + name);
  }
  void data(std::uint16_t id, const std::string& payload) { msg('D', raw(id) + payload); }
  // Marks data appended from the current end (the first free offset).
  void append_here() {
    bytes_[flags_at_ + 3 + 8] = 1;
    std::uint64_t off = bytes_.size();
    for (int i = 0; i < 3; ++i) {
      const std::size_t at = flags_at_ + 3 + 16 + 8 * i;
      std::uint64_t cur;
      std::memcpy(&cur, bytes_.data() + at, 8);
      if (cur == 0) {
        std::memcpy(bytes_.data() + at, &off, 8);
        return;
      }
    }
  }
  std::string bytes_;
  std::size_t flags_at_ = 0;
};

// sensor_accel as PX4 defines it (with padding at the end), and a nested type.
void define(Builder& b) {
  b.format("vec3:float[3] v;");
  b.format(
      "sensor_accel:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;"
      "float y;float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;"
      "uint8_t[5] _padding0;");
  b.format("thing:uint64_t timestamp;vec3[2] pair;int16_t k;");
  b.format(
      "sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;"
      "float y;float z;float temperature;uint32_t error_count;");
}

std::string accel(std::uint64_t t, float x, float y, float z, float temp, bool padding = true) {
  std::string s = Builder::raw(t + 7) + Builder::raw(t) + Builder::raw<std::uint32_t>(42) +
                  Builder::raw(x) + Builder::raw(y) + Builder::raw(z) + Builder::raw(temp) +
                  Builder::raw<std::uint32_t>(0) + std::string(3, '\0');
  if (padding) s += std::string(5, '\0');
  return s;
}
std::string gyro(std::uint64_t t, float x, float y, float z, float temp) {
  return Builder::raw(t + 9) + Builder::raw(t) + Builder::raw<std::uint32_t>(42) + Builder::raw(x) +
         Builder::raw(y) + Builder::raw(z) + Builder::raw(temp) + Builder::raw<std::uint32_t>(0);
}

TEST(UlogReader, ReadsDefinitionsParametersAndDataAsWritten) {
  Builder b;
  b.info("char[7] sys_name", "PX4test");
  b.info("uint32_t ver_sw_release", Builder::raw<std::uint32_t>(17498624));
  b.info_multi(false, "char[5] boot", "hello");
  b.info_multi(true, "char[6] boot", " world");
  define(b);
  b.param("float CAL_ACC0_XOFF", Builder::raw(0.125f));
  b.param("int32_t SENS_BOARD_ROT", Builder::raw<std::int32_t>(4));
  b.param("float CAL_ACC0_XOFF", Builder::raw(0.0f), 1);
  b.subscribe(0, 3, "sensor_accel");
  b.subscribe(1, 4, "sensor_accel");
  b.subscribe(0, 5, "thing");
  b.data(3, accel(1000, 1.5f, -2.25f, 9.75f, 31.5f));
  b.data(4, accel(1001, 0.5f, 0.25f, -9.5f, 28.0f, false));  // trailing padding left out
  b.msg('L', std::string(1, '6') + Builder::raw<std::uint64_t>(1100) + "hello");
  b.msg('C', std::string(1, '6') + Builder::raw<std::uint16_t>(7) +
                 Builder::raw<std::uint64_t>(1100) + "tagged");
  b.msg('O', Builder::raw<std::uint16_t>(25));
  b.msg('S', std::string("\x2f\x73\x13\x20\x25\x0c\xbb\x12", 8));
  b.msg('Z', "a message type from the future");
  b.data(5, Builder::raw<std::uint64_t>(1200) + Builder::raw(1.f) + Builder::raw(2.f) +
                Builder::raw(3.f) + Builder::raw(4.f) + Builder::raw(5.f) + Builder::raw(6.f) +
                Builder::raw<std::int16_t>(-3));
  b.param("float CAL_ACC0_XOFF", Builder::raw(0.5f));  // changed in flight
  test::TempDir tmp;
  const std::string path = tmp.write("a.ulg", b.bytes_);
  ASSERT_TRUE(is_ulog(path));
  UlogReader r(path);
  EXPECT_EQ(r.version(), 1);
  EXPECT_EQ(r.start_us(), 1234u);
  EXPECT_EQ(r.info().at("sys_name"), "PX4test");
  EXPECT_EQ(r.info().at("ver_sw_release"), "17498624");
  EXPECT_EQ(r.info().at("boot"), "hello world");
  EXPECT_EQ(r.parameters().at("CAL_ACC0_XOFF").value, 0.125);
  EXPECT_EQ(r.parameters().at("SENS_BOARD_ROT").value, 4);
  EXPECT_FALSE(r.parameters().at("SENS_BOARD_ROT").is_float);
  EXPECT_EQ(r.default_parameters().at("CAL_ACC0_XOFF").value, 0.0);
  const UlogFormat& sa = *r.formats().at("sensor_accel");
  EXPECT_EQ(sa.bytes, 48u);
  const UlogFormat& thing = *r.formats().at("thing");
  EXPECT_EQ(thing.bytes, 8u + 24u + 2u);
  ASSERT_NE(thing.find("pair.v"), nullptr);

  UlogData d;
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.subscription->name, "sensor_accel");
  EXPECT_EQ(d.subscription->multi_id, 0);
  EXPECT_EQ(d.timestamp_us(), 1007u);
  EXPECT_EQ(d.integer(*sa.find("timestamp_sample")), 1000u);
  EXPECT_EQ(d.number(*sa.find("x")), 1.5);
  EXPECT_EQ(d.number(*sa.find("temperature")), 31.5);
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.subscription->multi_id, 1);
  EXPECT_EQ(d.number(*sa.find("z")), -9.5);
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.subscription->name, "thing");
  const UlogField& pair = *thing.find("pair");
  EXPECT_EQ(pair.array, 2);
  EXPECT_EQ(pair.element_bytes, 12u);
  EXPECT_EQ(d.number(*thing.find("k")), -3);
  EXPECT_FALSE(r.next(d));
  EXPECT_TRUE(r.damage().empty()) << r.damage();
  EXPECT_EQ(r.logged_strings(), 1u);
  EXPECT_EQ(r.tagged_strings(), 1u);
  EXPECT_EQ(r.dropouts(), 1u);
  EXPECT_EQ(r.dropout_ms(), 25u);
  EXPECT_EQ(r.unknown_messages(), 1u);
  EXPECT_EQ(r.parameters().at("CAL_ACC0_XOFF").value, 0.5);
}

TEST(UlogReader, ReadsAppendedDataAndDropsTheMessageCutByTheAppendPoint) {
  Builder b;
  define(b);
  b.subscribe(0, 3, "sensor_accel");
  b.data(3, accel(1000, 1, 2, 3, 30));
  // A message cut at the append point: its header says 48 + 2 bytes, 10 were written.
  b.put<std::uint16_t>(50);
  b.bytes_ += 'D';
  b.bytes_ += std::string(10, '\x55');
  b.append_here();
  b.data(3, accel(2000, 4, 5, 6, 31));
  test::TempDir tmp;
  UlogReader r(tmp.write("a.ulg", b.bytes_));
  UlogData d;
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.integer(*d.subscription->format->find("timestamp_sample")), 1000u);
  ASSERT_TRUE(r.next(d));
  EXPECT_EQ(d.integer(*d.subscription->format->find("timestamp_sample")), 2000u);
  EXPECT_EQ(d.number(*d.subscription->format->find("x")), 4.0);
  EXPECT_FALSE(r.next(d));
  EXPECT_TRUE(r.damage().empty()) << r.damage();
  EXPECT_EQ(r.cut_at_append(), 1u);
}

TEST(UlogReader, RefusesIncompatibleFlagsAndOtherFiles) {
  Builder b;
  b.bytes_[b.flags_at_ + 3 + 8] = 2;  // an incompatible bit other than 'data appended'
  define(b);
  test::TempDir tmp;
  EXPECT_THROW(UlogReader(tmp.write("a.ulg", b.bytes_)), InputError);
  const std::string text = tmp.write("t.ulg", "t,ax,ay,az\n0,1,2,3\n");
  EXPECT_FALSE(is_ulog(text));
  EXPECT_THROW(UlogReader{text}, InputError);
  Builder bad;
  bad.format("x:uint64_t timestamp;nosuchtype y;");
  EXPECT_THROW(UlogReader(tmp.write("b.ulg", bad.bytes_)), InputError);
}

// Accelerometer and gyroscope of two instances, paired by sample time, the unpaired sample
// counted; a file cut in the middle of a message read up to it with one line.
TEST(UlogReader, ReadLogPairsRawInstancesAndStopsAtACut) {
  Builder b;
  define(b);
  b.subscribe(0, 3, "sensor_accel");
  b.subscribe(0, 4, "sensor_gyro");
  b.subscribe(1, 5, "sensor_accel");
  const int n = 50;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t t = 10000 + 1000 * static_cast<std::uint64_t>(i);
    b.data(3, accel(t, 0.1f * i, 0, 9.8f, 30 + 0.01f * i));
    if (i != 20) b.data(4, gyro(t, 0, 0.01f * i, 0, 30));  // sample 20's gyro is lost
    b.data(5, accel(t + 3, 1, 1, 1, 20));
  }
  test::TempDir tmp;
  const std::string path = tmp.write("a.ulg", b.bytes_);
  ReadOptions o;
  const ImuLog log = read_log(path, o);  // the densest raw pair: instance 0
  EXPECT_EQ(log.imu_source.message, "sensor_accel:0 + sensor_gyro:0");
  EXPECT_EQ(log.imu_source.device_id, 42u);
  EXPECT_EQ(log.imu_source.stage, AutopilotStage::kRaw);
  ASSERT_EQ(log.size(), static_cast<std::size_t>(n - 1));
  for (std::size_t k = 0; k < log.size(); ++k) {
    const int i = k < 20 ? static_cast<int>(k) : static_cast<int>(k) + 1;
    EXPECT_DOUBLE_EQ(log.t_s[k], 1e-3 * i);
    EXPECT_EQ(log.accel_raw[k][0], static_cast<double>(0.1f * i));
    EXPECT_EQ(log.gyro_raw[k][1], static_cast<double>(0.01f * i));
    EXPECT_EQ(log.temp_c[k], static_cast<double>(30 + 0.01f * i));
  }
  o.topic = "sensor_accel:1";  // no sensor_gyro:1: the accelerometer alone
  const ImuLog one = read_log(path, o);
  EXPECT_EQ(one.size(), static_cast<std::size_t>(n));
  EXPECT_FALSE(one.has_gyro());
  o.topic = "sensor_accel:7";
  EXPECT_THROW(read_log(path, o), InputError);

  const std::size_t cut_at = b.bytes_.size() - 53 - 20;  // into the last gyroscope message
  const std::string cut = tmp.write("cut.ulg", b.bytes_.substr(0, cut_at));
  const ImuLog part = read_log(cut);
  EXPECT_EQ(part.size(), static_cast<std::size_t>(n - 2));
  std::size_t lines = 0;
  for (const auto& w : part.warnings)
    if (w.find("cut short") != std::string::npos) {
      ++lines;
      EXPECT_NE(w.find(std::to_string(cut_at)), std::string::npos) << w;
    }
  EXPECT_EQ(lines, 1u);
}

}  // namespace
}  // namespace plumb::io
