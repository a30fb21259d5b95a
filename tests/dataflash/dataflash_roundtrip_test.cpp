// Simulated recordings written as ArduPilot DataFlash logs by plumb's writer
// (plumb/sim/dataflash_writer.hpp): the independent decoder (tests/dataflash/dataflash_dump.py,
// Python's struct, written from the format's documentation) reads every IMU, ACC, GYR, MAG and
// PARM message back as written and as plumb's reader reads it; a protocol calibrates as its
// CSV twin (1e-9 relative); a warm-up's thermal fit holds the truth within 3 sigma. The writer
// is trusted only because the independent decoder agrees with it sample for sample.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "calib/thermal_truth.hpp"
#include "dataflash/python_dump.hpp"
#include "dataflash/simulated_si.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/calib/thermal_fit.hpp"
#include "plumb/io/dataflash.hpp"
#include "plumb/io/dataflash_reader.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/sim/dataflash_writer.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/sim/warmup_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

using namespace python_decoder;
using namespace dataflash_test;

std::string write_bin(const test::TempDir& dir, const std::string& name, const ImuLog& log,
                      const sim::DataflashWriteOptions& o = {}) {
  const std::string path = dir.path(name);
  sim::write_log_dataflash(log, path, o);
  return path;
}

TEST(DataflashRoundTrip, TheIndependentDecoderReadsEveryMessageAsWrittenAndAsPlumbReadsIt) {
  const ImuLog log = simulate_si(4);
  test::TempDir dir;
  sim::DataflashWriteOptions o;
  o.parameters = {{"INS_ACCOFFS_X", 0.125}, {"COMPASS_OFS_Y", -37.0}, {"AHRS_ORIENTATION", 0}};
  const std::string bin = write_bin(dir, "protocol.bin", log, o);
  std::string why;
  const std::vector<Decoded> theirs = decode_with_python(bin, why);
  if (!why.empty()) PLUMB_SKIP_UNLESS_CI("skipped: " + why);
  ASSERT_EQ(theirs.size(), log.size() + log.mag_raw.size() + o.parameters.size());

  // Against what was written: the float32 readings, the microsecond times, int16 milligauss.
  std::size_t imu = 0, mag = 0, parm = 0, mismatched = 0;
  for (const auto& d : theirs) {
    if (d.name == "PARM") {
      const auto it = o.parameters.find(field(d, "Name"));
      mismatched +=
          it == o.parameters.end() || !same(field(d, "Value"), static_cast<float>(it->second));
      ++parm;
      continue;
    }
    const bool is_mag = d.name == "MAG";
    const std::size_t i = is_mag ? mag++ : imu++;
    const double t = is_mag ? log.mag_t_s[i] : log.t_s[i];
    mismatched += field(d, "TimeUS") != std::to_string(1000000 + std::llround(t * 1e6));
    mismatched += field(d, "I") != "0";
    for (int k = 0; k < 3; ++k) {
      const std::string axis(1, static_cast<char>('X' + k));
      if (is_mag) {
        mismatched += !same(field(d, "Mag" + axis), std::round(log.mag_raw[i][k] * 1000));
        continue;
      }
      mismatched += !same(field(d, "Acc" + axis), static_cast<float>(log.accel_raw[i][k]));
      mismatched += !same(field(d, "Gyr" + axis), static_cast<float>(log.gyro_raw[i][k]));
    }
    if (!is_mag) mismatched += !same(field(d, "T"), static_cast<float>(log.temp_c[i]));
  }
  EXPECT_EQ(imu, log.size());
  EXPECT_EQ(mag, log.mag_raw.size());
  EXPECT_EQ(parm, o.parameters.size());
  EXPECT_EQ(mismatched, 0u);

  // Against plumb's reader, message by message and field by field.
  DataflashReader reader(bin);
  DataflashMessage m;
  std::size_t n = 0, fields = 0;
  mismatched = 0;
  while (reader.next(m)) {
    ASSERT_LT(n, theirs.size());
    const Decoded& d = theirs[n++];
    ASSERT_EQ(d.name, m.format->name);
    for (const auto& f : m.format->fields) {
      ++fields;
      mismatched += f.numeric ? !same(field(d, f.name), m.number(f))
                              : field(d, f.name) != std::string(m.text(f));
    }
  }
  EXPECT_EQ(n, theirs.size());
  EXPECT_GT(fields, 10 * n);
  EXPECT_EQ(mismatched, 0u);
  EXPECT_TRUE(reader.damage().empty()) << reader.damage();
  EXPECT_EQ(reader.skipped_summary(), "");
  const auto params = dataflash_parameters(bin);
  EXPECT_EQ(params.at("INS_ACCOFFS_X"), 0.125);
  EXPECT_EQ(params.at("COMPASS_OFS_Y"), -37.0);
}

// The CSV twin: each float32 as the 17 digits of its exact double, the time as the reader
// makes it (microseconds from the first sample, times 1e-6), so both files hold the same
// doubles.
std::string csv_twin(const ImuLog& log) {
  std::string out = "t,ax,ay,az,gx,gy,gz,temp\n";
  char line[512];
  const auto us = [&](std::size_t i) { return std::llround(log.t_s[i] * 1e6); };
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto f = [](double v) { return static_cast<double>(static_cast<float>(v)); };
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                  static_cast<double>(us(i) - us(0)) * 1e-6, f(log.accel_raw[i][0]),
                  f(log.accel_raw[i][1]), f(log.accel_raw[i][2]), f(log.gyro_raw[i][0]),
                  f(log.gyro_raw[i][1]), f(log.gyro_raw[i][2]), f(log.temp_c[i]));
    out += line;
  }
  return out;
}

void expect_same(double a, double b, const char* what, int k) {
  EXPECT_LE(std::abs(a - b), 1e-9 * std::max(std::abs(a), std::abs(b)) + 1e-15)
      << what << "[" << k << "]: " << a << " vs " << b;
}

TEST(DataflashRoundTrip, ASimulatedProtocolCalibratesAsItsCsvTwin) {
  ImuLog log = simulate_si(4);
  log.mag_raw.clear();
  log.mag_t_s.clear();
  test::TempDir dir;
  const std::string bin = write_bin(dir, "protocol.bin", log);
  const std::string csv = dir.write("protocol.csv", csv_twin(log));

  const ImuLog from_bin = read_log(bin);
  ReadOptions si;
  si.accel_units = AccelUnits::kMetersPerSecond2;
  si.gyro_units = GyroUnits::kRadPerSecond;
  const ImuLog from_csv = read_log(csv, si);
  ASSERT_EQ(from_bin.size(), log.size());
  ASSERT_EQ(from_csv.size(), log.size());
  EXPECT_EQ(from_bin.imu_source.message, "IMU:0");
  EXPECT_EQ(from_bin.imu_source.stage, AutopilotStage::kCorrected);
  for (std::size_t i = 0; i < log.size(); ++i) {
    ASSERT_EQ(from_bin.t_s[i], from_csv.t_s[i]) << i;
    ASSERT_EQ(from_bin.accel_raw[i], from_csv.accel_raw[i]) << i;
    ASSERT_EQ(from_bin.gyro_raw[i], from_csv.gyro_raw[i]) << i;
    ASSERT_EQ(from_bin.temp_c[i], from_csv.temp_c[i]) << i;
  }

  const calib::CalibrationResult b = calib::calibrate(from_bin);
  const calib::CalibrationResult c = calib::calibrate(from_csv);
  ASSERT_TRUE(b.accel && c.accel && b.gyro && c.gyro);
  EXPECT_EQ(b.accel->poses.size(), c.accel->poses.size());
  const auto pb = b.calibration.accelerometer->model.params(),
             pc = c.calibration.accelerometer->model.params();
  for (int k = 0; k < models::AccelModel::kNumParams; ++k) expect_same(pb[k], pc[k], "accel", k);
  for (int k = 0; k < 9; ++k)
    expect_same(b.calibration.gyroscope->model.matrix(k), c.calibration.gyroscope->model.matrix(k),
                "gyro M", k);
  for (int k = 0; k < 3; ++k)
    expect_same(b.calibration.gyroscope->model.bias[k], c.calibration.gyroscope->model.bias[k],
                "gyro b", k);
  ASSERT_TRUE(b.calibration.imu_source);
  EXPECT_TRUE(b.calibration.imu_source->corrected);
}

// Every sample of `log` in `read` as the float32 (and int16 milligauss) the file holds.
void expect_samples(const ImuLog& log, const ImuLog& read, bool temp) {
  ASSERT_EQ(read.size(), log.size());
  std::size_t bad = 0;
  for (std::size_t i = 0; i < log.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      bad += read.accel_raw[i][k] != static_cast<float>(log.accel_raw[i][k]);
      bad += read.gyro_raw[i][k] != static_cast<float>(log.gyro_raw[i][k]);
      if (temp && k == 0) bad += read.temp_c[i] != static_cast<float>(log.temp_c[i]);
    }
  ASSERT_EQ(read.mag_raw.size(), log.mag_raw.size());
  for (std::size_t i = 0; i < log.mag_raw.size(); ++i)
    for (int k = 0; k < 3; ++k)
      bad += read.mag_raw[i][k] != std::round(log.mag_raw[i][k] * 1e3) * 1e-3;
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(read.has_temp(), temp);
}

TEST(DataflashRoundTrip, OlderLogsWithTimeMsAndNumberedNamesReadTheSame) {
  const ImuLog log = simulate_si(5);
  test::TempDir dir;
  sim::DataflashWriteOptions o;
  o.legacy = true;
  o.instance = 1;
  const std::string bin = write_bin(dir, "old.bin", log, o);
  const ImuLog read = read_log(bin);
  EXPECT_EQ(read.imu_source.message, "IMU:1");
  EXPECT_EQ(read.mag_source.message, "MAG:1");
  expect_samples(log, read, true);
  const DataflashContents c = list_dataflash(bin);
  EXPECT_NE(c.format.find("TimeMS"), std::string::npos) << c.format;
  ASSERT_GE(c.topics.size(), 2u);
  EXPECT_EQ(c.topics[0].logged_as, "IMU2");
  EXPECT_EQ(c.topics[0].instance, 1);
}

TEST(DataflashRoundTrip, AccAndGyrBatchMessagesArePairedBySampleTime) {
  const ImuLog log = simulate_si(6);
  test::TempDir dir;
  sim::DataflashWriteOptions o;
  o.batch = true;
  const std::string bin = write_bin(dir, "batch.bin", log, o);
  const ImuLog read = read_log(bin);
  EXPECT_EQ(read.imu_source.message, "ACC:0 + GYR:0");
  expect_samples(log, read, false);
  ReadOptions gyr;
  gyr.topic = "GYR:0";
  EXPECT_EQ(read_log(bin, gyr).imu_source.message, "ACC:0 + GYR:0");
  gyr.topic = "IMU:0";
  try {
    read_log(bin, gyr);
    FAIL() << "IMU:0 is not in the file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no message 'IMU:0'; its sensor messages: ACC:0 ("),
              std::string::npos)
        << e.what();
  }
}

TEST(DataflashRoundTrip, AWarmUpFitsWithinThreeSigmaOfTheTruth) {
  sim::WarmupOptions o;
  o.seed = 2;
  ImuLog log = sim::simulate_warmup(o);
  log.source = "simulated warm-up";
  test::TempDir dir;
  const std::string bin = write_bin(dir, "warmup.bin", log);
  test::expect_thermal_truth(calib::fit_thermal(read_log(bin)), o);
  const auto r = test::run_cli("thermal " + bin + " -o " + dir.path("thermal.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace plumb::io
