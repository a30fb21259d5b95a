// DataFlash logs that are damaged or malformed: a file cut short is read up to the cut with
// one line saying where, garbage between messages is skipped to the next header (counted
// truly), a message of a type no FMT described is skipped (counted), a malformed FMT stops the
// reading with one line naming the file, the byte and the field; `inspect` lists what a file
// holds. The files are made by plumb's writer (its output checked independently in
// dataflash_roundtrip_test.cpp) and then damaged here.

#include "plumb/io/dataflash_reader.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "plumb/core/error.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/io/row_source.hpp"
#include "plumb/sim/dataflash_writer.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

// 600 IMU samples at 100 Hz and 60 magnetometer samples, SI units, a temperature ramp.
ImuLog small_log() {
  ImuLog log;
  log.source = "small log";
  for (int i = 0; i < 600; ++i) {
    const double t = 0.01 * i;
    log.t_s.push_back(t);
    log.accel_raw.emplace_back(0.01 * std::sin(t), -0.02, 9.81 + 0.001 * i);
    log.gyro_raw.emplace_back(0.001 * i, -0.002, 0.003 * std::cos(t));
    log.temp_c.push_back(20 + 0.01 * i);
    if (i % 10 == 0) {
      log.mag_t_s.push_back(t);
      log.mag_raw.emplace_back(0.2, -0.1 + 0.001 * i, 0.4);
    }
  }
  log.accel_units = AccelUnits::kMetersPerSecond2;
  log.gyro_units = GyroUnits::kRadPerSecond;
  log.mag_units = MagUnits::kGauss;
  return log;
}

// Where each message handed out starts, and where the file ends.
std::vector<std::uint64_t> message_offsets(const std::string& path) {
  DataflashReader r(path);
  DataflashMessage m;
  std::vector<std::uint64_t> out;
  while (r.next(m)) out.push_back(m.file_offset);
  return out;
}

std::string bytes_of(const ImuLog& log, const sim::DataflashWriteOptions& o = {}) {
  return sim::dataflash_bytes(log, o);
}

TEST(DataflashReader, AFileCutAt60PercentIsReadUpToTheCutWithOneLine) {
  const ImuLog log = small_log();
  const std::string whole = bytes_of(log);
  test::TempDir dir;
  const std::string full = dir.write("full.bin", whole);
  const std::size_t cut = whole.size() * 6 / 10;
  const std::string path = dir.write("cut.bin", whole.substr(0, cut));
  // The IMU messages (54 bytes) wholly before the cut are the samples there are to read.
  std::size_t before = 0;
  DataflashReader r(full);
  DataflashMessage m;
  while (r.next(m))
    if (m.format->name == "IMU" && m.file_offset + 54 <= cut) ++before;
  const ImuLog read = read_log(path);
  EXPECT_EQ(read.size(), before);
  ASSERT_EQ(read.warnings.size(), 1u);
  const std::string& w = read.warnings[0];
  EXPECT_NE(w.find(path + ": cut short at byte "), std::string::npos) << w;
  EXPECT_NE(w.find("read up to there"), std::string::npos) << w;
  EXPECT_EQ(w.find('\n'), std::string::npos);
  for (std::size_t i = 0; i < read.size(); ++i)
    ASSERT_EQ(read.accel_raw[i][2], static_cast<float>(log.accel_raw[i][2])) << i;
}

TEST(DataflashReader, GarbageBetweenMessagesIsSkippedToTheNextHeader) {
  const ImuLog log = small_log();
  const std::string whole = bytes_of(log);
  test::TempDir dir;
  const std::vector<std::uint64_t> at = message_offsets(dir.write("clean.bin", whole));
  // Three runs of bytes that hold no 0xA3 0x95, between messages 100, 300 and 500.
  std::string damaged;
  std::uint64_t from = 0, added = 0;
  const std::vector<std::pair<std::size_t, std::string>> runs = {
      {100, std::string(7, '\x11')},
      {300, std::string("\xA3\x11\x95\x00\xA3", 5)},
      {500, std::string(40, 'x')}};
  for (const auto& [i, junk] : runs) {
    damaged += whole.substr(from, at[i] - from) + junk;
    from = at[i];
    added += junk.size();
  }
  damaged += whole.substr(from);
  const std::string path = dir.write("garbage.bin", damaged);
  const ImuLog read = read_log(path);
  EXPECT_EQ(read.size(), log.size());
  EXPECT_EQ(read.mag_raw.size(), log.mag_raw.size());
  ASSERT_EQ(read.warnings.size(), 1u);
  EXPECT_NE(
      read.warnings[0].find(fmt::format("{} bytes that were not a message at 3 places", added)),
      std::string::npos)
      << read.warnings[0];
}

TEST(DataflashReader, AMessageOfATypeNoFmtDescribedIsSkippedAndCounted) {
  const ImuLog log = small_log();
  std::string whole = bytes_of(log);
  test::TempDir dir;
  const std::vector<std::uint64_t> at = message_offsets(dir.write("clean.bin", whole));
  // Two messages of type 201 (no FMT) with 10-byte payloads, before messages 50 and 51.
  const std::string alien = std::string("\xA3\x95\xC9", 3) + std::string(10, '\x01');
  whole.insert(at[51], alien);
  whole.insert(at[50], alien);
  const std::string path = dir.write("alien.bin", whole);
  const ImuLog read = read_log(path);
  EXPECT_EQ(read.size(), log.size());
  ASSERT_EQ(read.warnings.size(), 1u);
  EXPECT_NE(
      read.warnings[0].find(fmt::format(
          "2 messages of types no FMT had described (the first of type 201 at byte {})", at[50])),
      std::string::npos)
      << read.warnings[0];
}

// A FMT whose length field says `length`: the first FMT after FMT's own (PARM's).
std::string with_fmt_length(std::string bytes, unsigned char length) {
  bytes[89 + 4] = static_cast<char>(length);
  return bytes;
}

TEST(DataflashReader, AMalformedFmtIsOneLineNamingTheFileTheByteAndTheField) {
  const std::string whole = bytes_of(small_log());
  test::TempDir dir;
  for (const auto& [length, expect] : std::vector<std::pair<int, std::string>>{
           {2, "field length: 2 is less than the 3 header bytes"},
           {60, "field length: 60 bytes, but the format 'QNff' implies 35"}}) {
    const std::string path =
        dir.write("bad.bin", with_fmt_length(whole, static_cast<unsigned char>(length)));
    try {
      read_log(path);
      FAIL() << "length " << length << " was taken";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path + ": byte 89: FMT of type 64 ('PARM'): " + expect), std::string::npos)
          << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
    const auto r = test::run_cli("inspect " + path);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("byte 89"), std::string::npos) << r.err;
  }
  std::string bad_code = whole;
  bad_code[89 + 3 + 2 + 4] = 'x';  // PARM's first format character
  const std::string path = dir.write("code.bin", bad_code);
  EXPECT_THROW(read_log(path), InputError);
}

// Random damage (fixed seed): bytes overwritten, a run deleted, the file cut, in 300 copies of
// a small log. Each is read whole and as rows; either it reads, with times that increase and
// as many readings as times, or it is refused as bad input. Anything else (a crash, another
// exception, a sanitizer's finding) fails.
TEST(DataflashReader, RandomlyDamagedFilesAreReadOrRefusedNeverMisread) {
  sim::DataflashWriteOptions o;
  o.parameters = {{"INS_ACCOFFS_X", 0.1}};
  ImuLog log = small_log();
  log.t_s.resize(120);
  log.accel_raw.resize(120);
  log.gyro_raw.resize(120);
  log.temp_c.resize(120);
  log.mag_t_s.resize(12);
  log.mag_raw.resize(12);
  const std::string whole = bytes_of(log, o);
  test::TempDir dir;
  std::mt19937 rng(11);
  std::size_t read = 0, refused = 0;
  for (int copy = 0; copy < 300; ++copy) {
    std::string b = whole;
    for (int k = 0; k < 1 + copy % 8; ++k) b[rng() % b.size()] = static_cast<char>(rng());
    if (copy % 3 == 0) b.erase(rng() % b.size(), rng() % 200);
    if (copy % 5 == 0) b.resize(3 + rng() % (b.size() - 3));
    const std::string path = dir.write("damaged.bin", b);
    try {
      const ImuLog r = read_log(path);
      for (std::size_t i = 1; i < r.size(); ++i) ASSERT_GT(r.t_s[i], r.t_s[i - 1]) << copy;
      ASSERT_EQ(r.accel_raw.size(), r.size()) << copy;
      ASSERT_EQ(r.mag_raw.size(), r.mag_t_s.size()) << copy;
      const auto rows = open_rows(path, {});
      Row row;
      while (rows->next(row)) {
      }
      ++read;
    } catch (const InputError&) {
      ++refused;
    } catch (const DataError&) {
      ++refused;
    }
  }
  EXPECT_EQ(read + refused, 300u);
  EXPECT_GT(read, 0u);
}

TEST(DataflashReader, AFileThatIsNotDataflashIsNotTakenForOne) {
  test::TempDir dir;
  const std::string path = dir.write("x.bin", "t,ax\n0,1\n");
  EXPECT_FALSE(is_dataflash(path));
  EXPECT_THROW(DataflashReader{path}, InputError);
}

TEST(DataflashReader, InspectListsTheMessagesTheirRatesSpansTemperaturesAndStage) {
  test::TempDir dir;
  sim::DataflashWriteOptions o;
  o.parameters = {{"INS_ACCOFFS_X", 0.1}, {"INS_ACCOFFS_Y", 0.2}};
  const std::string path = dir.write("log.bin", bytes_of(small_log(), o));
  const DataflashContents c = list_dataflash(path);
  ASSERT_EQ(c.topics.size(), 3u);
  EXPECT_EQ(c.parameters, 2u);
  const DataflashTopic* imu = nullptr;
  for (const auto& t : c.topics)
    if (t.name == "IMU") imu = &t;
  ASSERT_TRUE(imu);
  EXPECT_EQ(imu->messages, 600u);
  EXPECT_NEAR(imu->rate_hz, 100.0, 1e-9);
  EXPECT_DOUBLE_EQ(imu->first_s, 1.0);
  EXPECT_NEAR(imu->last_s, 6.99, 1e-12);
  EXPECT_NEAR(imu->temp_min_c, 20.0, 1e-5);
  EXPECT_NEAR(imu->temp_max_c, 25.99, 1e-5);
  EXPECT_EQ(imu->stage, AutopilotStage::kCorrected);
  EXPECT_EQ(imu->units, "GyrX rad/s, AccX m/s/s");
  const auto r = test::run_cli("inspect " + path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("dataflash: ArduPilot DataFlash, times in TimeUS"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("MAG"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("MagX Gauss x 0.001"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("IMU read from IMU:0: after the autopilot's calibration"), std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace plumb::io
