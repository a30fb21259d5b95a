// The bag readers on files written by the real tools (tests/bags/make_fixtures.sh: python3-
// rosbag for ROS 1, @mcap/core and the ROS serialisation libraries for MCAP and CDR, sql.js
// with rosbag2's tables for .db3): the bundled example written as sensor_msgs/Imu in every
// format reads back as the CSV's own numbers and calibrates to the CSV's calibration;
// damaged files read up to the damage; topics, units and clocks as docs/bags.md says.

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "io/bag/bag_sample.hpp"
#include "io/bag/bag_stream.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/bag.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/row_source.hpp"
#include "plumb/models/imu_calibration.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

namespace fs = std::filesystem;

std::string fixture(const std::string& name) {
  return std::string(PLUMB_BAG_FIXTURES) + "/" + name;
}

#define PLUMB_REQUIRE_FIXTURE(var, name)                                                           \
  const std::string var = fixture(name);                                                           \
  if (!fs::exists(var))                                                                            \
  PLUMB_SKIP_UNLESS_CI("skipped: " + var +                                                         \
                       " not generated (make_fixtures.sh needs node with tests/bags/node_modules " \
                       "and /usr/bin/python3 with python3-rosbag; see its output)")

const ImuLog& csv_log() {
  static const ImuLog log = read_log(std::string(PLUMB_SOURCE_DIR) + "/examples/mems_protocol.csv");
  return log;
}

// The first `n` samples of `bag` are the CSV's, bit for bit.
void expect_same_samples(const ImuLog& bag, std::size_t n) {
  const ImuLog& csv = csv_log();
  ASSERT_LE(n, csv.size());
  ASSERT_GE(bag.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_EQ(bag.t_s[i], csv.t_s[i]) << "sample " << i;
    ASSERT_EQ(bag.accel_raw[i], csv.accel_raw[i]) << "sample " << i;
    ASSERT_EQ(bag.gyro_raw[i], csv.gyro_raw[i]) << "sample " << i;
  }
}

bool has_line(const std::vector<std::string>& lines, const std::string& what) {
  for (const auto& l : lines)
    if (l.find(what) != std::string::npos) return true;
  return false;
}

class EveryFormat : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryFormat, ReadsTheCsvsSamplesExactly) {
  PLUMB_REQUIRE_FIXTURE(path, GetParam());
  const ImuLog log = read_log(path);
  EXPECT_EQ(log.size(), csv_log().size());
  expect_same_samples(log, csv_log().size());
  EXPECT_FALSE(log.accel_units.has_value()) << "raw counts: left for the calibrator to detect";
  EXPECT_TRUE(has_line(log.decisions, "raw counts"))
      << fmt::format("{}", fmt::join(log.decisions, "\n"));
  EXPECT_TRUE(log.warnings.empty()) << log.warnings.front();
}

TEST_P(EveryFormat, StreamsTheCsvsRows) {
  PLUMB_REQUIRE_FIXTURE(path, GetParam());
  const auto rows = open_rows(path, {});
  Row row;
  std::size_t n = 0;
  const ImuLog& csv = csv_log();
  while (rows->next(row)) {
    ASSERT_LT(n, csv.size());
    ASSERT_EQ(row.value[static_cast<int>(Role::kTime)], csv.t_s[n]);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(row.value[static_cast<int>(Role::kAx) + k], csv.accel_raw[n][k]);
      ASSERT_EQ(row.value[static_cast<int>(Role::kGx) + k], csv.gyro_raw[n][k]);
    }
    ++n;
  }
  EXPECT_EQ(n, csv.size());
  EXPECT_EQ(rows->skipped_rows(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Bags, EveryFormat,
                         ::testing::Values("example_none.bag", "example_bz2.bag", "example_lz4.bag",
                                           "unsorted.bag", "example_cdr_zstd.mcap",
                                           "example_cdr_lz4.mcap", "example_cdr_none.mcap",
                                           "example_ros1_zstd.mcap", "example_ros1_lz4.mcap",
                                           "example_cdr_zstd_nosummary.mcap",
                                           "example_cdr_unchunked.mcap", "rosbag2_schema1",
                                           "rosbag2_schema2", "rosbag2_schema3", "rosbag2_schema4",
                                           "rosbag2_mcap", "rosbag2_crashed", "bare.db3"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// Every number of two calibration files' YAML agrees to 1e-12 relative; text (the source
// file's name) is not compared.
void expect_same_numbers(const YAML::Node& a, const YAML::Node& b, const std::string& where) {
  ASSERT_EQ(a.Type(), b.Type()) << where;
  if (a.IsMap()) {
    for (const auto& kv : a) {
      const std::string key = kv.first.as<std::string>();
      ASSERT_TRUE(b[key]) << where << "." << key << " missing";
      expect_same_numbers(kv.second, b[key], where + "." + key);
    }
  } else if (a.IsSequence()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (std::size_t i = 0; i < a.size(); ++i)
      expect_same_numbers(a[i], b[i], fmt::format("{}[{}]", where, i));
  } else if (a.IsScalar()) {
    double x = 0, y = 0;
    if (YAML::convert<double>::decode(a, x) && YAML::convert<double>::decode(b, y))
      EXPECT_LE(std::abs(x - y), 1e-12 * std::max(std::abs(x), std::abs(y))) << where;
  }
}

class Calibrates : public ::testing::TestWithParam<const char*> {};

TEST_P(Calibrates, ToTheCsvsCalibration) {
  PLUMB_REQUIRE_FIXTURE(path, GetParam());
  static const YAML::Node expected = YAML::Load(to_yaml(calib::calibrate(csv_log()).calibration));
  const YAML::Node got = YAML::Load(to_yaml(calib::calibrate(read_log(path)).calibration));
  expect_same_numbers(expected, got, "calibration");
}

INSTANTIATE_TEST_SUITE_P(Bags, Calibrates,
                         ::testing::Values("example_bz2.bag", "example_cdr_zstd.mcap",
                                           "rosbag2_schema4"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// CRC-32 one bit at a time, as the polynomial defines it: the reference the folded code is
// checked against.
std::uint32_t crc32_bitwise(std::string_view d) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const char ch : d) {
    c ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// The chunk CRC (carry-less folding where the CPU has it) on every length up to 300 bytes
// at every alignment, and on a megabyte: the lane folds, the 16-byte folds and the tail.
TEST(BagCrc, MatchesTheBitwiseCrcOnEveryLengthAndAlignment) {
  std::string bytes(1 << 20, '\0');
  std::uint64_t state = 88172645463325252ULL;
  for (char& b : bytes) {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    b = static_cast<char>(state >> 56);
  }
  const std::string_view all(bytes);
  EXPECT_EQ(bag::crc32(std::string_view("123456789")), 0xCBF43926u);  // the check value
  for (std::size_t at = 0; at < 16; ++at)
    for (std::size_t n = 0; n <= 300; ++n)
      ASSERT_EQ(bag::crc32(all.substr(at, n)), crc32_bitwise(all.substr(at, n)))
          << n << " bytes at " << at;
  EXPECT_EQ(bag::crc32(all.substr(3)), crc32_bitwise(all.substr(3)));
}

// A chunk's stated size is checked against the zstd frame's own, and where the frame states
// none the output grows with what it holds: a damaged length allocates nothing (a fuzzer's
// 64 KiB chunk claiming 2 GiB once took 12 s to zero-fill under ASan).
TEST(BagCodecs, ZstdNeverTrustsAStatedSize) {
  const std::string zeros(1 << 20, '\0');  // compresses about a thousandfold
  std::string framed(ZSTD_compressBound(zeros.size()), '\0');
  framed.resize(ZSTD_compress(framed.data(), framed.size(), zeros.data(), zeros.size(), 3));
  std::string out;
  EXPECT_TRUE(bag::zstd_decompress(framed, zeros.size(), out));
  EXPECT_EQ(out, zeros);
  EXPECT_FALSE(bag::zstd_decompress(framed, std::size_t{1} << 30, out));  // not the frame's
  ZSTD_CCtx* c = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, 0);  // as a streaming writer leaves it
  std::string bare(ZSTD_compressBound(zeros.size()), '\0');
  bare.resize(ZSTD_compress2(c, bare.data(), bare.size(), zeros.data(), zeros.size()));
  ZSTD_freeCCtx(c);
  EXPECT_TRUE(bag::zstd_decompress(bare, zeros.size(), out));
  EXPECT_EQ(out, zeros);
  EXPECT_FALSE(bag::zstd_decompress(bare, std::size_t{1} << 30, out));  // holds less
  EXPECT_FALSE(bag::zstd_decompress(bare, zeros.size() - 1, out));      // holds more
  EXPECT_FALSE(bag::zstd_decompress(bare.substr(0, bare.size() / 2), zeros.size(), out));  // cut
}

// read_bag reserves its columns from the MCAP summary's message counts (Statistics record);
// a file without a summary gives none, and the columns grow as read.
TEST(BagTopics, McapSummaryCountsTheMessagesPerTopic) {
  PLUMB_REQUIRE_FIXTURE(path, "sim.mcap");
  const bag::SampleReader sim(path, {});
  EXPECT_EQ(sim.expected_messages("/imu/data"), 6000u);
  EXPECT_EQ(sim.expected_messages("/imu/mag"), 600u);
  EXPECT_EQ(sim.expected_messages("/cpu/temperature"), 60u);
  EXPECT_EQ(sim.expected_messages("/no/such/topic"), 0u);
  const bag::SampleReader bare(fixture("example_cdr_zstd_nosummary.mcap"), {});
  EXPECT_EQ(bare.expected_messages("/imu/data_raw"), 0u);
  const bag::SampleReader example(fixture("example_cdr_zstd.mcap"), {});
  EXPECT_EQ(example.expected_messages("/imu/data_raw"), csv_log().size());
}

TEST(DamagedBags, TruncatedMcapReadsUpToTheCut) {
  PLUMB_REQUIRE_FIXTURE(path, "truncated.mcap");
  const ImuLog log = read_log(path);
  EXPECT_GT(log.size(), 5000u);
  EXPECT_LT(log.size(), csv_log().size());
  expect_same_samples(log, log.size());
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("cut short"), std::string::npos) << log.warnings[0];
  EXPECT_NE(log.warnings[0].find(fmt::format("{} messages", log.size())), std::string::npos)
      << log.warnings[0];
}

TEST(DamagedBags, CorruptChunkReadsEverythingBeforeIt) {
  PLUMB_REQUIRE_FIXTURE(path, "corrupt_chunk.bag");
  const ImuLog log = read_log(path);
  EXPECT_GT(log.size(), 1000u);
  EXPECT_LT(log.size(), csv_log().size());
  expect_same_samples(log, log.size());
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("the chunk at byte"), std::string::npos) << log.warnings[0];
  EXPECT_NE(log.warnings[0].find("damaged"), std::string::npos) << log.warnings[0];
}

TEST(BagTopics, ListsTopicsCountsAndRates) {
  PLUMB_REQUIRE_FIXTURE(path, "sim.mcap");
  const BagContents c = list_bag_topics(path);
  ASSERT_EQ(c.topics.size(), 4u);
  EXPECT_EQ(c.format, "MCAP (zstd chunks)");
  EXPECT_EQ(c.topics[0].name, "/imu/data");
  EXPECT_EQ(c.topics[0].type, "sensor_msgs/msg/Imu");
  EXPECT_EQ(c.topics[0].messages, 6000u);
  EXPECT_NEAR(c.topics[0].rate_hz, 100.0, 1e-9);
  EXPECT_NEAR(c.topics[0].last_s - c.topics[0].first_s, 59.99, 1e-6);
  EXPECT_EQ(c.topics[1].messages, 600u);
  EXPECT_EQ(c.topics[2].messages, 60u);
  EXPECT_TRUE(c.has_sensor_data());
}

TEST(BagTopics, PhysicalUnitsMagnetometerAndTemperature) {
  PLUMB_REQUIRE_FIXTURE(path, "sim.mcap");
  ReadOptions o;
  o.temp_topic = "/imu/temperature";
  const ImuLog log = read_log(path, o);
  ASSERT_EQ(log.size(), 6000u);
  EXPECT_EQ(log.accel_units, AccelUnits::kMetersPerSecond2);
  EXPECT_EQ(log.gyro_units, GyroUnits::kRadPerSecond);
  EXPECT_EQ(log.mag_units, MagUnits::kMicroTesla);
  ASSERT_EQ(log.mag_raw.size(), 600u);
  EXPECT_NEAR(log.mag_raw[0].x(), 20.0, 1e-9);  // 2e-5 T
  EXPECT_NEAR(log.mag_raw[0].z(), -40.0, 1e-9);
  EXPECT_NEAR(log.mag_t_s[1] - log.mag_t_s[0], 0.1, 1e-12);
  ASSERT_EQ(log.temp_c.size(), log.size());
  // The temperature ramps 0.1 degC/s: linear interpolation between its 1 Hz samples is exact.
  for (std::size_t i = 0; i < 5900; i += 37)
    EXPECT_NEAR(log.temp_c[i], 25 + 0.1 * log.t_s[i], 1e-9);
  EXPECT_NEAR(log.t_s[1], 0.01, 1e-15);  // header stamps (receive times are 2 ms later)
  EXPECT_TRUE(log.warnings.empty());
}

TEST(BagTopics, SeveralTemperatureTopicsAreLeftOutWithANote) {
  PLUMB_REQUIRE_FIXTURE(path, "sim.mcap");
  const ImuLog log = read_log(path);
  EXPECT_TRUE(log.temp_c.empty());
  EXPECT_TRUE(has_line(log.decisions, "/imu/temperature, /cpu/temperature left out"));
}

TEST(BagTopics, AnotherTypeOnTheTopicIsRefusedNamingIt) {
  PLUMB_REQUIRE_FIXTURE(path, "sim.mcap");
  ReadOptions o;
  o.topic = "/imu/mag";
  try {
    read_log(path, o);
    FAIL() << "read a MagneticField topic as Imu";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("holds sensor_msgs/msg/MagneticField, not sensor_msgs/Imu"),
        std::string::npos)
        << e.what();
  }
  o.topic = "/nope";
  try {
    read_log(path, o);
    FAIL() << "read a topic that is not there";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no topic '/nope'; its topics: /imu/data"),
              std::string::npos)
        << e.what();
  }
}

TEST(BagTopics, ZeroHeaderStampsFallBackToTheReceiveTime) {
  PLUMB_REQUIRE_FIXTURE(path, "sim_zero_stamps.mcap");
  const ImuLog log = read_log(path);
  ASSERT_EQ(log.size(), 6000u);
  EXPECT_NEAR(log.t_s.back(), 59.99, 1e-9);
  EXPECT_TRUE(has_line(log.decisions, "header stamps are all zero: timed by the receive time"));
  ReadOptions o;
  o.bag_time = BagTime::kReceive;
  const ImuLog recv = read_log(fixture("sim.mcap"), o);
  EXPECT_EQ(recv.t_s, log.t_s);
}

// `plumb apply` with a bag in writes the CSV the CSV gives, value for value.
TEST(BagCli, ApplyWritesTheCsvsCorrectedValues) {
  PLUMB_REQUIRE_FIXTURE(path, "example_cdr_zstd.mcap");
  plumb::test::TempDir dir;
  const std::string csv = std::string(PLUMB_SOURCE_DIR) + "/examples/mems_protocol.csv";
  write_calibration(calib::calibrate(csv_log()).calibration, dir.path("cal.yaml"));
  auto r = plumb::test::run_cli(
      fmt::format("apply -q '{}' '{}' -o '{}'", dir.path("cal.yaml"), path, dir.path("bag.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = plumb::test::run_cli(
      fmt::format("apply -q '{}' '{}' -o '{}'", dir.path("cal.yaml"), csv, dir.path("csv.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Time is written as the shortest text of the double (0.01), the CSV's as it was (0.010000000).
  const ImuLog a = read_log(dir.path("bag.csv")), b = read_log(dir.path("csv.csv"));
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_EQ(a.accel_raw, b.accel_raw);
  EXPECT_EQ(a.gyro_raw, b.gyro_raw);
}

// `plumb apply -o out.mcap` from a ROS 1 bag and from an MCAP: the official @mcap/core reader
// and deserialisers read the result back, with the corrected values (in m/s^2 and rad/s) of
// the CSV apply writes, on the original topic and stamps.
TEST(BagCli, ApplyWritesAnMcapThatMcapCoreReads) {
  PLUMB_REQUIRE_FIXTURE(bag, "example_bz2.bag");
  const std::string js = std::string(PLUMB_SOURCE_DIR) + "/tests/bags/read_mcap.js";
  if (std::system("node --version >/dev/null 2>&1") != 0 ||
      !fs::exists(std::string(PLUMB_SOURCE_DIR) + "/tests/bags/node_modules/@mcap/core"))
    PLUMB_SKIP_UNLESS_CI(
        "skipped: needs node and tests/bags/node_modules (npm ci --prefix tests/bags)");
  plumb::test::TempDir dir;
  const std::string csv = std::string(PLUMB_SOURCE_DIR) + "/examples/mems_protocol.csv";
  write_calibration(calib::calibrate(csv_log()).calibration, dir.path("cal.yaml"));
  auto r = plumb::test::run_cli(
      fmt::format("apply -q '{}' '{}' -o '{}'", dir.path("cal.yaml"), csv, dir.path("csv.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ImuLog expected = read_log(dir.path("csv.csv"));  // in g and rad/s
  for (const std::string in : {bag, fixture("example_cdr_zstd.mcap")}) {
    const std::string out = dir.path("out.mcap"), txt = dir.path("out.txt");
    fs::remove(out);
    r = plumb::test::run_cli(
        fmt::format("apply -q '{}' '{}' -o '{}'", dir.path("cal.yaml"), in, out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(std::system(fmt::format("node '{}' '{}' > '{}'", js, out, txt).c_str()), 0);
    std::ifstream lines(txt);
    std::string topic;
    std::int64_t sec = 0, nsec = 0, log_time = 0;
    double v[6];
    std::size_t i = 0;
    while (lines >> topic >> sec >> nsec >> log_time >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >>
           v[5]) {
      ASSERT_LT(i, expected.size());
      EXPECT_EQ(topic, "/imu/data_raw");
      const std::int64_t t_ns = std::llround(csv_log().t_s[i] * 1e9);
      EXPECT_EQ(sec * 1000000000 + nsec, 1700000000LL * 1000000000 + t_ns) << i;
      EXPECT_EQ(log_time, 1700000000LL * 1000000000 + t_ns + 1000000) << i;
      for (int k = 0; k < 3; ++k) {
        const double a = expected.accel_raw[i][k] * 9.80665, w = expected.gyro_raw[i][k];
        ASSERT_NEAR(v[k], a, 2e-8 * std::max(1.0, std::abs(a))) << in << " sample " << i;
        ASSERT_NEAR(v[3 + k], w, 2e-8 * std::max(1e-3, std::abs(w))) << in << " sample " << i;
      }
      ++i;
    }
    EXPECT_EQ(i, expected.size()) << in;
  }
}

// `plumb apply -o out.mcap` with a magnetometer block: the MagneticField messages are written
// corrected, the values `plumb apply` writes for the same samples as CSV (in uT; the MCAP in
// tesla), and the Imu's gyroscope corrected beside them.
TEST(BagCli, ApplyWritesTheMagnetometerCorrectedInAnMcap) {
  PLUMB_REQUIRE_FIXTURE(path, "sim.mcap");
  plumb::test::TempDir dir;
  models::ImuCalibration cal;
  models::GyroBlock gyro;
  gyro.model.bias = Eigen::Vector3d(0.01, -0.02, 0.005);  // rad/s
  cal.gyroscope = gyro;
  models::MagBlock mag;
  mag.model.input_units = MagUnits::kMicroTesla;
  mag.model.offset = Eigen::Vector3d(3.0, -5.0, 7.0);  // uT: hard iron far above 9 digits
  mag.model.matrix << 1.1, 0.02, -0.01, 0.02, 0.95, 0.03, -0.01, 0.03, 1.05;
  mag.model.field_norm = 45.0;
  cal.magnetometer = mag;
  write_calibration(cal, dir.path("cal.yaml"));
  const ImuLog raw = read_log(path);
  ASSERT_EQ(raw.mag_raw.size(), 600u);
  {  // the same magnetometer samples as CSV, in uT at full precision
    std::ofstream csv(dir.path("mag.csv"));
    csv << "t,mx,my,mz\n";
    for (std::size_t i = 0; i < raw.mag_raw.size(); ++i)
      csv << fmt::format("{},{},{},{}\n", raw.mag_t_s[i], raw.mag_raw[i].x(), raw.mag_raw[i].y(),
                         raw.mag_raw[i].z());
  }
  auto r = plumb::test::run_cli(fmt::format("apply -q '{}' '{}' -o '{}'", dir.path("cal.yaml"),
                                            dir.path("mag.csv"), dir.path("mag_out.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = plumb::test::run_cli(
      fmt::format("apply '{}' '{}' -o '{}'", dir.path("cal.yaml"), path, dir.path("out.mcap")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("600 MagneticField messages corrected"), std::string::npos) << r.err;
  std::ifstream in(dir.path("mag_out.csv"));
  std::string line;
  std::getline(in, line);  // header
  const ImuLog out = read_log(dir.path("out.mcap"));
  ASSERT_EQ(out.mag_raw.size(), raw.mag_raw.size());
  EXPECT_EQ(out.mag_t_s, raw.mag_t_s);
  for (std::size_t i = 0; i < out.mag_raw.size(); ++i) {
    ASSERT_TRUE(std::getline(in, line)) << "row " << i;
    double t = 0;
    Eigen::Vector3d m;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &t, &m[0], &m[1], &m[2]), 4) << line;
    // The CSV holds 9 significant digits: 5e-8 uT at 45 uT, a tenth of this bound.
    for (int k = 0; k < 3; ++k) ASSERT_NEAR(out.mag_raw[i][k], m[k], 5e-7) << "sample " << i;
    ASSERT_GT((out.mag_raw[i] - raw.mag_raw[i]).norm(), 1.0) << "left uncorrected: " << i;
  }
  ASSERT_EQ(out.gyro_raw.size(), raw.gyro_raw.size());
  for (std::size_t i = 0; i < out.size(); i += 97)
    ASSERT_NEAR((out.gyro_raw[i] - (raw.gyro_raw[i] - gyro.model.bias)).norm(), 0.0, 1e-15) << i;
}

TEST(BagCli, TopicFlagAndItsErrors) {
  PLUMB_REQUIRE_FIXTURE(path, "sim.mcap");
  auto r = plumb::test::run_cli(fmt::format("inspect '{}' --topic /imu/temperature", path));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("holds sensor_msgs/msg/Temperature, not sensor_msgs/Imu"), std::string::npos)
      << r.err;
  r = plumb::test::run_cli(
      fmt::format("inspect '{}' --temp-topic /imu/temperature --time receive", path));
  EXPECT_EQ(r.exit_code, 3) << "the simulation moves from its start: no still start";
  EXPECT_NE(r.out.find("times from the receive time"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sensors: accelerometer gyroscope magnetometer temperature"),
            std::string::npos)
      << r.out;
}

TEST(BagTopics, ReadingCreatesNothingBesideTheInput) {
  PLUMB_REQUIRE_FIXTURE(path, "rosbag2_schema4");
  auto listing = [&] {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path)) names.push_back(e.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  };
  const auto before = listing();
  const auto rows = open_rows(path, {});
  Row row;
  ASSERT_TRUE(rows->next(row));
  EXPECT_EQ(listing(), before) << "while the database is open";
}

}  // namespace
}  // namespace plumb::io
