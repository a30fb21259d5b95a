// plumb calibrate on magnetometer logs, end to end.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <sstream>

#include "plumb/io/calibration_file.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

TEST(CalibrateMagCli, Qmc5883lMagOnlyLogWritesAMagnetometerBlock) {
  PLUMB_REQUIRE_DATA(path, "qmc5883l_mag_tomisuarez/filtered_raw_data.csv");
  TempDir dir;
  const std::string out = dir.path("calib.yaml");
  auto r = run_cli("calibrate " + path + " --field-norm 50 -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("magnetometer"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RMS of |m| - r:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(sphere fit) ->"), std::string::npos) << r.out;
  const auto cal = io::read_calibration(out);
  EXPECT_FALSE(cal.accelerometer.has_value());
  ASSERT_TRUE(cal.magnetometer.has_value());
  const auto& m = *cal.magnetometer;
  EXPECT_EQ(m.model.field_norm, 50.0);
  EXPECT_FALSE(m.model.aligned_to_accelerometer);
  EXPECT_EQ(m.model.input_units, MagUnits::kCounts);
  ASSERT_TRUE(m.fit.has_value());
  EXPECT_EQ(m.fit->samples, 22745u);
  EXPECT_LT(m.fit->rmse_after, m.fit->rmse_before);
  EXPECT_GT(m.model.offset[0], 5000);
  // 1-sigma beside the parameters and in the block, unaligned: no rotation.
  EXPECT_NE(r.out.find("(1-sigma ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1-sigma ["), std::string::npos) << r.out;
  ASSERT_TRUE(m.sigma.has_value());
  EXPECT_GT(m.sigma->offset.minCoeff(), 0);
  EXPECT_GT(m.sigma->matrix.minCoeff(), 0);
  // 22745 samples: the offset to far better than 1 % of the ~1000-count radius.
  EXPECT_LT(m.sigma->offset.maxCoeff(), 10.0);
  EXPECT_FALSE(m.sigma->rotation_deg.has_value());
}

// A headerless three-column file given with --mag alone: the summary counts its samples (it
// said "0 samples", counting the absent inertial ones).
TEST(CalibrateMagCli, MagOnlyFileSummaryCountsItsSamples) {
  PLUMB_REQUIRE_DATA(path, "qmc5883l_mag_tomisuarez/filtered_raw_data.csv");
  TempDir dir;
  std::string rows;
  std::size_t n = 0;
  std::istringstream in(test::slurp(path));
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && (std::isdigit(static_cast<unsigned char>(line[0])) || line[0] == '-')) {
      rows += line + "\n";
      ++n;
    }
  const std::string mag = dir.write("mag_data.txt", rows);
  auto r = run_cli("calibrate --mag " + mag + " --rate 50 --no-accel -o " + dir.path("m.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(fmt::format("({} magnetometer samples, 50.0 Hz", n)), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("(0 samples"), std::string::npos) << r.out;
}

// Accelerometer and magnetometer in one log: the block is aligned and its sigma carries the
// rotation's, in the YAML and in --json.
TEST(CalibrateMagCli, AlignedBlockCarriesTheRotationSigma) {
  PLUMB_REQUIRE_DATA(path, "ck_explorer_acc_mag/acc_mag_log.csv");
  TempDir dir;
  const std::string out = dir.path("calib.yaml");
  auto r = run_cli("calibrate " + path + " --rate 50 --json -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto cal = io::read_calibration(out);
  ASSERT_TRUE(cal.magnetometer.has_value());
  const auto& m = *cal.magnetometer;
  ASSERT_TRUE(m.model.aligned_to_accelerometer);
  ASSERT_TRUE(m.sigma.has_value());
  ASSERT_TRUE(m.sigma->rotation_deg.has_value());
  ASSERT_TRUE(m.sigma->dip_deg.has_value());
  EXPECT_GT(m.sigma->rotation_deg->minCoeff(), 0);
  EXPECT_LT(m.sigma->rotation_deg->maxCoeff(), 1.0);  // thousands of pairs: well below a degree
  EXPECT_GT(m.sigma->matrix.minCoeff(), 0);
  EXPECT_NE(r.out.find("\"rotation_deg\""), std::string::npos) << r.out;
}

// sunsided's full-sphere session: an MPU-6050 tumbled by hand (no still poses) beside an
// HMC5883L. The accelerometer's poses are refused; with --acc-data poses the refusal says how
// to get the magnetometer alone, and --no-accel gives it, in its own frame. (The default takes
// the accelerometer from the tumble.)
TEST(CalibrateMagCli, NoAccelCalibratesTheMagnetometerOfATumbleAlone) {
  PLUMB_REQUIRE_DATA(acc, "mpu6050_hmc5883l_sunsided/full-sphere_mpu6050.csv");
  PLUMB_REQUIRE_DATA(mag, "mpu6050_hmc5883l_sunsided/full-sphere_hmc5883l.csv");
  TempDir dir;
  const std::string out = dir.path("calib.yaml");
  const std::string inputs = "--accel " + acc + " --mag " + mag + " -o " + out;
  auto refused = run_cli("calibrate " + inputs + " --acc-data poses");
  EXPECT_EQ(refused.exit_code, 3) << refused.err;
  EXPECT_NE(refused.err.find("add --no-accel"), std::string::npos) << refused.err;
  EXPECT_FALSE(std::filesystem::exists(out));

  auto r = run_cli("calibrate " + inputs + " --no-accel");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto cal = io::read_calibration(out);
  EXPECT_FALSE(cal.accelerometer.has_value());
  EXPECT_FALSE(cal.gyroscope.has_value());
  ASSERT_TRUE(cal.magnetometer.has_value());
  EXPECT_FALSE(cal.magnetometer->model.aligned_to_accelerometer);
  ASSERT_TRUE(cal.magnetometer->fit.has_value());
  EXPECT_LE(cal.magnetometer->fit->rmse_after, 0.5);  // percent of the field, as the library's
}

// --no-accel with nothing else to calibrate is a usage mistake, refused before any fit.
TEST(CalibrateMagCli, NoAccelWithoutAMagnetometerIsRefused) {
  PLUMB_REQUIRE_DATA(acc, "mpu6050_hmc5883l_sunsided/full-sphere_mpu6050.csv");
  auto r = run_cli("calibrate " + acc + " --no-accel");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--no-accel leaves nothing to calibrate (the log has no magnetometer"),
            std::string::npos)
      << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
}  // namespace plumb
