// The five real ULog files of ../shared/data/px4_ulog against an independent reader,
// @foxglove/ulog (tests/ulog/dump_ulog.js): every message of every sensor topic, every field,
// the same count, in the same order, the same value (floats compared as float32, exactly;
// integers exactly). Then the IMU as read_log hands it on, a file cut at 60 %, and the
// subcommands on a real flight. Skipped, saying why, when the files or node are absent.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "plumb/io/imu_log.hpp"
#include "plumb/io/row_source.hpp"
#include "plumb/io/ulog.hpp"
#include "plumb/io/ulog_reader.hpp"
#include "support/test_support.hpp"
#include "ulog/foxglove_dump.hpp"

namespace plumb::io {
namespace {

const char* const kFiles[] = {"sample.ulg", "sample_appended_multiple.ulg", "sample_log_small.ulg",
                              "sample_logging_tagged_and_default_params.ulg",
                              "sample_px4_events.ulg"};

bool is_sensor_topic(const std::string& name) {
  return name == "sensor_accel" || name == "sensor_gyro" || name == "sensor_mag" ||
         name == "sensor_combined" || name == "vehicle_imu";
}

// True when plumb's value of one field element is the text the independent reader printed:
// floats as float32 exactly (9 significant digits round-trip), the rest exactly.
bool same_value(const UlogData& d, const UlogField& f, int i, const std::string& text) {
  switch (f.type) {
    case UlogType::kFloat: {
      const float mine = static_cast<float>(d.number(f, i));
      const float theirs = std::strtof(text.c_str(), nullptr);
      return (std::isnan(mine) && std::isnan(theirs)) || mine == theirs;
    }
    case UlogType::kDouble: {
      const double mine = d.number(f, i), theirs = std::strtod(text.c_str(), nullptr);
      return (std::isnan(mine) && std::isnan(theirs)) || mine == theirs;
    }
    case UlogType::kInt64:
      return static_cast<std::int64_t>(d.integer(f, i)) == std::stoll(text);
    case UlogType::kUInt64:
      return d.integer(f, i) == std::stoull(text);
    case UlogType::kChar:
      return true;  // text fields are not compared
    default:
      return d.number(f, i) == std::strtod(text.c_str(), nullptr);
  }
}

// Every element of every numeric field of one message, as dump_ulog.js names them.
std::vector<std::pair<std::string, std::pair<const UlogField*, int>>> elements(
    const UlogFormat& fmt) {
  std::vector<std::pair<std::string, std::pair<const UlogField*, int>>> out;
  for (const auto& f : fmt.fields) {
    if (f.is_padding() || f.type == UlogType::kNested || f.type == UlogType::kChar) continue;
    if (f.array == 0)
      out.push_back({f.name, {&f, 0}});
    else
      for (int i = 0; i < f.array; ++i)
        out.push_back({f.name + "[" + std::to_string(i) + "]", {&f, i}});
  }
  return out;
}

class SharedUlog : public ::testing::TestWithParam<const char*> {};

TEST_P(SharedUlog, EverySensorSampleIsWhatFoxgloveUlogDecodes) {
  PLUMB_REQUIRE_DATA(path, std::string("px4_ulog/") + GetParam());
  std::string why;
  const std::vector<Dumped> theirs = dump_with_foxglove(path, why);
  if (!why.empty()) PLUMB_SKIP_UNLESS_CI("skipped: " + why);
  // Theirs by topic and instance, in order (it orders across topics by time, each topic's own
  // order kept).
  std::map<std::string, std::vector<const Dumped*>> by_key;
  for (const auto& d : theirs) by_key[d.key].push_back(&d);
  std::map<std::string, std::size_t> seen;
  UlogReader reader(path);
  // @foxglove/ulog reads up to the first append point; the appended sections of these files
  // hold information messages only (checked below), so no sensor message lies beyond.
  const std::uint64_t end =
      reader.appended_offsets().empty() ? UINT64_MAX : reader.appended_offsets().front();
  UlogData d;
  std::size_t compared = 0, after_end = 0;
  while (reader.next(d)) {
    const UlogSubscription& s = *d.subscription;
    if (!is_sensor_topic(s.name)) continue;
    if (d.file_offset >= end) {
      ++after_end;
      continue;
    }
    const std::string key = s.name + " " + std::to_string(s.multi_id);
    const std::size_t k = seen[key]++;
    const auto& list = by_key[key];
    ASSERT_LT(k, list.size()) << key << ": plumb reads more messages than @foxglove/ulog";
    const Dumped& other = *list[k];
    const auto mine = elements(*s.format);
    ASSERT_EQ(mine.size(), other.fields.size()) << key << " message " << k;
    for (std::size_t i = 0; i < mine.size(); ++i) {
      ASSERT_EQ(mine[i].first, other.fields[i].first) << key << " message " << k;
      ASSERT_TRUE(
          same_value(d, *mine[i].second.first, mine[i].second.second, other.fields[i].second))
          << key << " message " << k << " " << mine[i].first << ": plumb "
          << d.number(*mine[i].second.first, mine[i].second.second) << ", @foxglove/ulog "
          << other.fields[i].second;
      ++compared;
    }
  }
  EXPECT_TRUE(reader.damage().empty()) << reader.damage();
  EXPECT_EQ(after_end, 0u);
  for (const auto& [key, list] : by_key) EXPECT_EQ(seen[key], list.size()) << key;
  EXPECT_GT(compared, 1000u);
  std::printf("%s: %zu messages, %zu values equal\n", GetParam(), theirs.size(), compared);
}

TEST_P(SharedUlog, ReadLogHandsOnTheDecodedImu) {
  PLUMB_REQUIRE_DATA(path, std::string("px4_ulog/") + GetParam());
  std::string why;
  const std::vector<Dumped> theirs = dump_with_foxglove(path, why);
  if (!why.empty()) PLUMB_SKIP_UNLESS_CI("skipped: " + why);
  std::vector<const Dumped*> combined;
  for (const auto& m : theirs)
    if (m.key == "sensor_combined 0") combined.push_back(&m);
  const ImuLog log = read_log(path);
  EXPECT_EQ(log.imu_source.message, "sensor_combined");
  EXPECT_EQ(log.imu_source.stage, AutopilotStage::kCorrected);
  ASSERT_EQ(log.size(), combined.size());
  auto field = [](const Dumped& m, const std::string& name) {
    for (const auto& [k, v] : m.fields)
      if (k == name) return v;
    return std::string();
  };
  // In integer microseconds: some logs count from 1970, beyond a double's microseconds.
  const std::uint64_t t0 = std::stoull(field(*combined[0], "timestamp"));
  for (std::size_t i = 0; i < log.size(); ++i) {
    const Dumped& m = *combined[i];
    ASSERT_EQ(log.t_s[i], static_cast<double>(std::stoull(field(m, "timestamp")) - t0) * 1e-6) << i;
    for (int k = 0; k < 3; ++k) {
      const std::string idx = "[" + std::to_string(k) + "]";
      ASSERT_EQ(static_cast<float>(log.accel_raw[i][k]),
                std::strtof(field(m, "accelerometer_m_s2" + idx).c_str(), nullptr))
          << i;
      ASSERT_EQ(static_cast<float>(log.gyro_raw[i][k]),
                std::strtof(field(m, "gyro_rad" + idx).c_str(), nullptr))
          << i;
    }
  }
  // Rows (the streamed stages' reader) hand out the same samples.
  auto rows = open_rows(path, {});
  Row row;
  std::size_t n = 0;
  while (rows->next(row)) {
    ASSERT_LT(n, log.size());
    ASSERT_EQ(row.value[static_cast<int>(Role::kTime)], log.t_s[n]);
    ASSERT_EQ(row.value[static_cast<int>(Role::kAx)], log.accel_raw[n][0]);
    ++n;
  }
  EXPECT_EQ(n, log.size());
}

INSTANTIATE_TEST_SUITE_P(Px4, SharedUlog, ::testing::ValuesIn(kFiles));

TEST(SharedUlogFile, RawInstancesPairAccelerometerAndGyroscopeBySampleTime) {
  PLUMB_REQUIRE_DATA(path, "px4_ulog/sample_log_small.ulg");
  std::string why;
  const std::vector<Dumped> theirs = dump_with_foxglove(path, why);
  if (!why.empty()) PLUMB_SKIP_UNLESS_CI("skipped: " + why);
  for (int inst = 0; inst < 3; ++inst) {
    ReadOptions o;
    o.topic = "sensor_accel:" + std::to_string(inst);
    const ImuLog log = read_log(path, o);
    EXPECT_EQ(log.imu_source.stage, AutopilotStage::kRaw);
    std::vector<const Dumped*> acc;
    for (const auto& m : theirs)
      if (m.key == "sensor_accel " + std::to_string(inst)) acc.push_back(&m);
    ASSERT_EQ(log.size(), acc.size()) << inst;  // every accel sample has its gyro partner here
    ASSERT_TRUE(log.has_temp());
    for (std::size_t i = 0; i < acc.size(); ++i) {
      EXPECT_EQ(static_cast<float>(log.accel_raw[i][0]),
                std::strtof(acc[i]->fields[3].second.c_str(), nullptr));  // x
      EXPECT_EQ(acc[i]->fields[3].first, "x");
      EXPECT_EQ(acc[i]->fields[6].first, "temperature");
      EXPECT_EQ(static_cast<float>(log.temp_c[i]),
                std::strtof(acc[i]->fields[6].second.c_str(), nullptr));
    }
  }
}

TEST(SharedUlogFile, AppendedSectionsAreRead) {
  PLUMB_REQUIRE_DATA(path, "px4_ulog/sample_appended_multiple.ulg");
  UlogReader reader(path);
  EXPECT_EQ(reader.appended_offsets().size(), 3u);
  UlogData d;
  while (reader.next(d)) {
  }
  EXPECT_TRUE(reader.damage().empty()) << reader.damage();
  EXPECT_EQ(reader.bytes_read(), reader.total_bytes());
}

TEST(SharedUlogFile, ACutFileIsReadUpToTheCutWithOneLine) {
  PLUMB_REQUIRE_DATA(path, "px4_ulog/sample.ulg");
  test::TempDir tmp;
  const std::string whole = test::slurp(path);
  const std::string cut = tmp.write("cut.ulg", whole.substr(0, whole.size() * 6 / 10));
  // What lies wholly before the cut, by the reader of the whole file.
  UlogReader full(path);
  UlogData d;
  std::size_t before = 0;
  while (full.next(d))
    if (d.subscription->name == "sensor_combined" &&
        d.file_offset + 3 + 2 + d.bytes.size() <= whole.size() * 6 / 10)
      ++before;
  std::string why;
  const std::vector<Dumped> theirs = dump_with_foxglove(cut, why);
  if (why.empty()) EXPECT_EQ(theirs.size(), before);  // the independent reader agrees
  const ImuLog log = read_log(cut);
  EXPECT_EQ(log.size(), before);
  std::size_t lines = 0;
  for (const auto& w : log.warnings)
    if (w.find("cut short") != std::string::npos) {
      ++lines;
      EXPECT_NE(w.find(cut), std::string::npos) << w;
      EXPECT_NE(w.find(std::to_string(whole.size() * 6 / 10)), std::string::npos) << w;
    }
  EXPECT_EQ(lines, 1u);
  const auto r = test::run_cli("inspect '" + cut + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::size_t at = 0, shown = 0;
  while ((at = r.out.find("cut short", at)) != std::string::npos) ++shown, ++at;
  EXPECT_GE(shown, 1u) << r.out;
}

// A calibration in PX4's units (m/s^2, rad/s) that moves every reading by a known amount.
std::string shift_calibration() {
  return R"(format: plumb-calibration/1
generator: test
accelerometer:
  model: linear
  input_units: m/s^2
  output_units: m/s^2
  bias: [0.5, 0, 0]
  scale: [1, 1, 1]
  nonorthogonality: [0, 0, 0]
gyroscope:
  model: matrix
  input_units: rad/s
  output_units: rad/s
  bias: [0, 0.25, 0]
  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
)";
}

TEST(SharedUlogFile, EverySubcommandReadsAFlight) {
  PLUMB_REQUIRE_DATA(path, "px4_ulog/sample_px4_events.ulg");
  test::TempDir tmp;
  const std::string q = "'" + path + "'";
  // A flight has no still poses: calibrate refuses with its reason (a data error, 3).
  auto r = test::run_cli("calibrate " + q);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("static poses"), std::string::npos) << r.err;
  r = test::run_cli("inspect " + q);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sensor_combined           0          -      7783"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("IMU read from sensor_combined: after the autopilot's calibration"),
            std::string::npos)
      << r.out;
  r = test::run_cli("noise -q " + q + " -o '" + tmp.path("imu.yaml") + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const std::string cal = tmp.write("cal.yaml", shift_calibration());
  const std::string out = tmp.path("out.csv");
  r = test::run_cli("apply '" + cal + "' " + q + " -o '" + out + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ImuLog in = read_log(path), corrected = read_log(out);
  ASSERT_EQ(corrected.size(), in.size());
  for (std::size_t i = 0; i < in.size(); i += 97) {
    EXPECT_NEAR(corrected.accel_raw[i][0], in.accel_raw[i][0] - 0.5, 1e-5) << i;
    EXPECT_NEAR(corrected.gyro_raw[i][1], in.gyro_raw[i][1] - 0.25, 1e-6) << i;
  }
  r = test::run_cli("track -q --calibration '" + cal + "' " + q);
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace plumb::io
