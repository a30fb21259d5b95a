// plumb plan end to end: the table, its scaling with the hold, refusals with what to add.

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>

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
