// plumb plan end to end: the table, its scaling with the hold, refusals with what to add.

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>

#include "plumb/core/units.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;

// The value printed on the table row of `param`.
double row_value(const std::string& out, const std::string& param) {
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string name;
    double v = 0;
    if (f >> name >> v && name == param) return v;
  }
  ADD_FAILURE() << "no row " << param << " in\n" << out;
  return 0;
}

TEST(PlanCli, PrintsEveryParameterAndQuarteringTheKeptHoldHalvesTheSigmas) {
  const auto a = run_cli("plan --poses 24 --hold 3 --rate 100 --accel-noise 150e-6 --units g");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  for (const char* p : {"b_x", "b_y", "b_z", "s_x", "s_y", "s_z", "t_yx", "t_zx", "t_zy"})
    EXPECT_GT(row_value(a.out, p), 0) << p;
  EXPECT_NE(a.out.find("condition number"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("ppm"), std::string::npos) << a.out;
  const auto b = run_cli("plan --poses 24 --hold 8.4 --rate 100 --accel-noise 150e-6 --units g");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NEAR(row_value(b.out, "b_z") / row_value(a.out, "b_z"), 0.5, 0.002);
  EXPECT_NEAR(row_value(b.out, "t_zy") / row_value(a.out, "t_zy"), 0.5, 0.002);
}

TEST(PlanCli, GyroNoiseAddsTheGyroscopeTableInItsUnits) {
  const std::string base = "plan --poses 24 --hold 3 --still-start 30 --accel-noise 150e-6 ";
  const auto rad = run_cli(base + "--gyro-noise 1e-3 --gyro-units rad/s --move 2");
  ASSERT_EQ(rad.exit_code, 0) << rad.err;
  for (const char* p : {"b_gx", "b_gy", "b_gz", "M_xx", "M_xy", "M_xz", "M_yx", "M_yy", "M_yz",
                        "M_zx", "M_zy", "M_zz"})
    EXPECT_GT(row_value(rad.out, p), 0) << p;
  EXPECT_NE(rad.out.find("gyroscope\nmotions:  23"), std::string::npos) << rad.out;
  EXPECT_NE(rad.out.find("rad/s/sqrt(Hz)"), std::string::npos) << rad.out;
  // The same density in deg/s: the bias rows in deg/s, M (dimensionless) the same.
  const auto deg = run_cli(base + "--gyro-noise " + std::to_string(1e-3 * kDegPerRad) +
                           " --gyro-units deg/s --move 2");
  ASSERT_EQ(deg.exit_code, 0) << deg.err;
  // (4 significant digits printed.)
  EXPECT_NEAR(row_value(deg.out, "b_gz") / row_value(rad.out, "b_gz") / kDegPerRad, 1.0, 2e-3);
  EXPECT_NEAR(row_value(deg.out, "M_zz") / row_value(rad.out, "M_zz"), 1.0, 2e-3);
  // Without --gyro-noise, no gyroscope part.
  const auto acc = run_cli(base);
  ASSERT_EQ(acc.exit_code, 0) << acc.err;
  EXPECT_EQ(acc.out.find("M_xx"), std::string::npos) << acc.out;
}

// --gyro-bias fit: the bias from the motions (far less precise than a 30 s still start's
// mean over 23 motions of 2 s), said so on the motions line.
TEST(PlanCli, GyroBiasFitIsPlannedAsCalibrateFitsIt) {
  const std::string base =
      "plan --poses 24 --hold 3 --still-start 30 --accel-noise 150e-6 "
      "--gyro-noise 1e-3 ";
  const auto still = run_cli(base);
  const auto fit = run_cli(base + "--gyro-bias fit");
  ASSERT_EQ(still.exit_code, 0) << still.err;
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  EXPECT_NE(fit.out.find("bias: fitted with the motions"), std::string::npos) << fit.out;
  EXPECT_NE(still.out.find("bias: the still start's mean"), std::string::npos) << still.out;
  EXPECT_NEAR(row_value(still.out, "b_gx"), 1e-3 / std::sqrt(28.8), 1e-7);
  EXPECT_GT(row_value(fit.out, "b_gx"), row_value(still.out, "b_gx"));
}

TEST(PlanCli, TooFewPosesIsRefusedWithWhatToDo) {
  const auto r = run_cli("plan --poses 6 --accel-noise 150e-6");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("plan 9 or more"), std::string::npos) << r.err;
}

TEST(PlanCli, UpperHemisphereDirectionsNameTheMissingSide) {
  test::TempDir dir;
  // Directions with z >= 0 only, and none in the plane: nothing near -g on z.
  const std::string file = dir.write("dirs.txt",
                                     "# upper hemisphere\n"
                                     "1 0 0.2\n-1 0 0.2\n0 1 0.2\n0 -1 0.2\n0 0 1\n"
                                     "1 1 1\n-1 1 1\n1 -1 1\n-1 -1 1\n"
                                     "1, 0, 1\n-1, 0, 1\n0, 1, 1\n0, -1, 1\n");
  const auto r = run_cli("plan --poses 13 --accel-noise 150e-6 --directions " + file);
  const std::string all = r.out + r.err;
  EXPECT_NE(all.find("z near -g"), std::string::npos) << all;
}

}  // namespace
}  // namespace plumb
