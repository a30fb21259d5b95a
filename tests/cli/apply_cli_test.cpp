// plumb apply and plumb compare from the command line.

#include <gtest/gtest.h>

#include <filesystem>

#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;

class ApplyCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(run_cli("simulate -q -o " + rec + " --truth " + truth + " --seed 9").exit_code, 0);
    ASSERT_EQ(run_cli("calibrate -q " + rec + " -o " + cal).exit_code, 0);
  }
  test::TempDir dir;
  std::string rec = dir.path("rec.csv"), truth = dir.path("truth.yaml"), cal = dir.path("cal.yaml");
};

TEST_F(ApplyCli, CorrectedLogReadsBackOnTheUnitSphere) {
  const std::string out = dir.path("corrected.csv");
  auto r = run_cli("apply " + cal + " " + rec + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("accelerometer: corrected"), std::string::npos) << r.err;
  EXPECT_EQ(test::slurp(out).substr(0, 34), "t,ax_g,ay_g,az_g,gx_rads,gy_rads,g");
  const io::ImuLog log = io::read_log(out);
  // The still start reads 1 g once corrected.
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int i = 100; i < 2000; ++i) m += log.accel_raw[i];
  EXPECT_NEAR((m / 1900).norm(), 1.0, 2e-4);
  // Applying twice is refused: the names say the log is in g already.
  auto again = run_cli("apply " + cal + " " + out + " -o " + dir.path("twice.csv"));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(dir.path("twice.csv")));
}

TEST_F(ApplyCli, RefusesToOverwriteTheLog) {
  auto r = run_cli("apply " + cal + " " + rec + " -o " + rec);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("refusing to write over an input file"), std::string::npos) << r.err;
}

TEST_F(ApplyCli, CompareAgainstTheTruth) {
  auto r = run_cli("compare " + cal + " " + truth + " " + rec);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("RMSE of |a| - g over 24 pose means"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gravity-prediction RMS over 23 motions"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace plumb
