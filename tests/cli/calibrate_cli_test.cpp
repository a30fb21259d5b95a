// The plumb command line, end to end: exit codes, messages, and files written or not.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

#include "plumb/core/units.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

class CalibrateCli : public ::testing::Test {
 protected:
  TempDir dir;
  std::string out() const { return dir.path("calib.yaml"); }
};

TEST_F(CalibrateCli, SimulateThenCalibrateRecoversTheTruth) {
  const std::string rec = dir.path("rec.csv"), truth = dir.path("truth.yaml");
  auto sim = run_cli("simulate -q -o " + rec + " --truth " + truth + " --seed 5");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto r = run_cli("calibrate " + rec + " -o " + out());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("RMSE of |a| - g over 24 poses"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ACC_fy = "), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("accelerometer units: counts"), std::string::npos) << r.err;
  const auto cal = io::read_calibration(out());
  const auto t = io::read_calibration(truth);
  ASSERT_TRUE(cal.accelerometer && t.accelerometer);
  const auto& m = cal.accelerometer->model;
  const auto& mt = t.accelerometer->model;
  // Every parameter within 3 of the 1-sigma the file reports (odds of 3e-3 a parameter); the
  // truth's bias is the start's, and the simulation's walk (its default 1e-5 g/s/sqrt(Hz))
  // moves the mean the poses see by K*sqrt(T/3), added to the bias sigma.
  ASSERT_TRUE(cal.accelerometer->sigma.has_value());
  const auto p = m.params(), pt = mt.params(), sg = *cal.accelerometer->sigma;
  const double walk_g = 1e-5 * std::sqrt(io::read_log(rec).duration_s() / 3.0);
  for (int k = 0; k < 9; ++k) {
    const double sigma = std::hypot(sg[k], k < 3 ? walk_g / mt.scale[k] : 0.0);
    EXPECT_LT(std::abs(p[k] - pt[k]), 3.0 * sigma)
        << "parameter " << k << ": " << p[k] << " vs " << pt[k] << ", sigma " << sigma;
  }
  ASSERT_TRUE(cal.accelerometer->fit.has_value());
  EXPECT_EQ(cal.accelerometer->fit->poses, 24u);
  EXPECT_LT(cal.accelerometer->fit->rmse_after, cal.accelerometer->fit->rmse_before);
}

TEST_F(CalibrateCli, BadNumberIsOneLineExitTwoAndNoOutput) {
  const auto log =
      dir.write("log.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n0.03,0,0,1.2.3\n");
  auto r = run_cli("calibrate " + log + " -o " + out());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "plumb: " + log + ":5: column 'az': not a number: \"1.2.3\"\n");
  EXPECT_FALSE(std::filesystem::exists(out()));
}

TEST_F(CalibrateCli, TooFewPosesIsExitThreeAndNoOutput) {
  const std::string rec = dir.path("rec.csv");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --poses 7").exit_code, 0);
  auto r = run_cli("calibrate -q " + rec + " -o " + out());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("only 7 static poses found; need at least 9"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << "no confident numbers: " << r.out;
  EXPECT_FALSE(std::filesystem::exists(out()));
}

TEST_F(CalibrateCli, RefusesToWriteOverItsInput) {
  const std::string rec = dir.path("rec.csv");
  ASSERT_EQ(run_cli("simulate -q -o " + rec).exit_code, 0);
  const std::string before = test::slurp(rec);
  auto r = run_cli("calibrate -q " + rec + " -o " + rec);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("refusing to write over an input file"), std::string::npos) << r.err;
  EXPECT_EQ(test::slurp(rec), before);
}

TEST_F(CalibrateCli, UsageErrorIsExitOne) {
  auto r = run_cli("calibrate --no-such-flag");
  EXPECT_EQ(r.exit_code, 1);
}

TEST_F(CalibrateCli, InspectListsTheStillIntervals) {
  const std::string rec = dir.path("rec.csv");
  ASSERT_EQ(run_cli("simulate -q -o " + rec + " --poses 12").exit_code, 0);
  auto r = run_cli("inspect " + rec);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("still start: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("still intervals at 6 x the still start's variance: 12"), std::string::npos)
      << r.out;
}

// A headerless log of six columns in m/s^2 and rad/s: nothing states the units. The
// accelerometer's are told from |a| (printed with the figure); the gyroscope, fitted as counts,
// comes out within a few percent of the identity to rad/s, so it is written and printed as
// rad/s with that reason, never as counts.
TEST(CalibrateUnits, AHeaderlessRadPerSecondLogIsWrittenAsRadPerSecondWithTheReason) {
  test::TempDir dir;
  const std::string sim = dir.path("sim.csv"), log = dir.path("log.txt");
  ASSERT_EQ(test::run_cli("simulate -q --units physical --seed 3 -o " + sim).exit_code, 0);
  std::istringstream in(test::slurp(sim));
  std::ostringstream out;
  std::string line;
  std::getline(in, line);  // the header (t, ax, ...): dropped, as the time column is
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(row, cell, ',')) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 7u) << line;
    out << fmt::format("{} {} {} {} {} {}\n", v[1] * kStandardGravity, v[2] * kStandardGravity,
                       v[3] * kStandardGravity, v[4] / kDegPerRad, v[5] / kDegPerRad,
                       v[6] / kDegPerRad);
  }
  dir.write("log.txt", out.str());
  const std::string cal = dir.path("cal.yaml");
  const auto r = test::run_cli("calibrate --rate 100 " + log + " -o " + cal);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("gyroscope units: rad/s (not stated; the matrix fitted"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("treated as counts"), std::string::npos) << r.err;
  const auto c = io::read_calibration(cal);
  ASSERT_TRUE(c.gyroscope);
  EXPECT_EQ(c.gyroscope->model.input_units, GyroUnits::kRadPerSecond);
  EXPECT_EQ(r.out.find("counts"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace plumb
