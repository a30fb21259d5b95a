#include "plumb/formats/autopilot_params.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <stdexcept>

namespace plumb::formats {
namespace {

TEST(AutopilotParams, Px4LinesAreTabSeparatedWithTheMavlinkType) {
  const std::string text = px4_params_text(
      {{"CAL_ACC0_XOFF", 0.0123}, {"CAL_ACC0_ID", 1310988, true}}, {"written by plumb"});
  EXPECT_EQ(text,
            "# written by plumb\n"
            "# Vehicle-Id Component-Id Name Value Type\n"
            "1\t1\tCAL_ACC0_XOFF\t0.0123\t9\n"
            "1\t1\tCAL_ACC0_ID\t1310988\t6\n");
}

TEST(AutopilotParams, ArduPilotLinesAreNameCommaValue) {
  EXPECT_EQ(ardupilot_param_text({{"INS_ACCOFFS_X", -0.25}, {"INS_TCAL1_ENABLE", 1, true}}, {}),
            "INS_ACCOFFS_X,-0.25\nINS_TCAL1_ENABLE,1\n");
}

// The autopilot keeps a float: the text must read back to the very float the value rounds to.
TEST(AutopilotParams, EveryValueReadsBackToTheSameFloat) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-30, 30);
  for (int i = 0; i < 20000; ++i) {
    const double v = std::ldexp(mantissa(rng), exponent(rng));
    const std::string text = autopilot_value_text({"X", v});
    EXPECT_EQ(std::strtof(text.c_str(), nullptr), static_cast<float>(v)) << text;
  }
}

TEST(AutopilotParams, RefusesWhatTheFileCannotHold) {
  EXPECT_THROW(autopilot_value_text({"X", std::nan("")}), std::invalid_argument);
  EXPECT_THROW(autopilot_value_text({"X", 1e40}), std::invalid_argument);
  EXPECT_THROW(autopilot_value_text({"X", 1.5, true}), std::invalid_argument);
  EXPECT_THROW(autopilot_value_text({"X", 3e9, true}), std::invalid_argument);
  EXPECT_THROW(px4_params_text({{"CAL_ACC0_XOFF_TOO_LONG", 1}}, {}), std::invalid_argument);
  EXPECT_THROW(ardupilot_param_text({{"BAD NAME", 1}}, {}), std::invalid_argument);
  EXPECT_TRUE(valid_autopilot_param_name("TC_A0_X3_0"));
}

}  // namespace
}  // namespace plumb::formats
