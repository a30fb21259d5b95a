// plumb calibrate on magnetometer logs, end to end.

#include <gtest/gtest.h>

#include <filesystem>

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
}

}  // namespace
}  // namespace plumb
