// plumb thermal, end to end: a simulated warm-up (CSV) to YAML and both autopilots' files;
// a log without temperature and the real PX4 flights refused in one line, nothing written.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "plumb/sim/warmup_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using test::run_cli;
using test::TempDir;

TEST(ThermalCli, AWarmUpGivesTheYamlAndBothAutopilotsFiles) {
  TempDir dir;
  const std::string log = dir.path("warm.csv"), yaml = dir.path("thermal.yaml"),
                    px4 = dir.path("tc.params"), ap = dir.path("tcal.param");
  sim::WarmupOptions o;
  o.seed = 4;
  sim::write_warmup_csv(o, log);
  const auto r = run_cli("thermal " + log + " -o " + yaml + " --px4 " + px4 + " --ardupilot " + ap +
                         " --accel-id 1310988 --gyro-id 2359308");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sweep:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gyroscope [deg/s/K^k]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("residual"), std::string::npos) << r.out;
  const YAML::Node y = YAML::LoadFile(yaml);
  EXPECT_EQ(y["order"].as<int>(), 3);
  ASSERT_TRUE(y["gyroscope"]["fitted"].as<bool>());
  // The file's coefficient against the truth: within 3 sigma of its own covariance.
  const double c1 = y["gyroscope"]["x"]["coefficients"][1].as<double>();
  const double var = y["gyroscope"]["x"]["covariance"][1][1].as<double>();
  const double t_ref = y["t_ref_c"].as<double>();
  // d/dT of the truth's polynomial at T_ref (the simulator's coefficients about 25 degC).
  const double d = t_ref - o.poly_ref_c;
  const double truth =
      o.gyro_poly(0, 1) + 2 * o.gyro_poly(0, 2) * d + 3 * o.gyro_poly(0, 3) * d * d;
  EXPECT_LE(std::abs(c1 - truth), 3 * std::sqrt(var));
  const std::string p = test::slurp(px4);
  EXPECT_NE(p.find("\tTC_G0_ID\t2359308\t6\n"), std::string::npos) << p;
  EXPECT_NE(p.find("\tTC_A_ENABLE\t1\t6\n"), std::string::npos) << p;
  EXPECT_NE(test::slurp(ap).find("INS_TCAL1_GYR3_Z,"), std::string::npos);
}

TEST(ThermalCli, ALogWithoutTemperatureIsOneLineAndExitTwo) {
  TempDir dir;
  std::string text = "t,ax,ay,az,gx,gy,gz\n";
  for (int i = 0; i < 500; ++i) text += std::to_string(i * 0.01) + ",0,0,1,0,0,0\n";
  const std::string log = dir.write("no_temp.csv", text), out = dir.path("t.yaml");
  const auto r = run_cli("thermal " + log + " -o " + out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(test::count_of(r.err, "\n"), 1u) << r.err;
  EXPECT_NE(r.err.find(log + ": no temperature column"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ThermalCli, PX4WithoutDeviceIdsWritesNothing) {
  TempDir dir;
  const std::string log = dir.path("warm.csv"), yaml = dir.path("t.yaml"),
                    px4 = dir.path("tc.params");
  sim::WarmupOptions o;
  o.duration_s = 1200;
  sim::write_warmup_csv(o, log);
  const auto r = run_cli("thermal " + log + " -o " + yaml + " --px4 " + px4);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("TC_A0_ID"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(yaml));
  EXPECT_FALSE(std::filesystem::exists(px4));
}

// The shared ULogs are flights, not warm-ups on a bench. What plumb reads by default is
// sensor_combined (after PX4's calibration, without temperature): refused in one line; where
// a log also has the raw sensor_accel (at 1 Hz, a few seconds), that is refused too.
class ThermalSharedUlog : public ::testing::TestWithParam<const char*> {};

TEST_P(ThermalSharedUlog, AFlightIsRefusedWithItsReason) {
  PLUMB_REQUIRE_DATA(path, std::string("px4_ulog/") + GetParam());
  TempDir dir;
  const std::string out = dir.path("t.yaml");
  const auto r = run_cli("thermal '" + path + "' -o " + out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(test::count_of(r.err, "\n"), 1u) << r.err;
  EXPECT_NE(r.err.find(path + ": sensor_combined holds no temperature"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(ThermalCli, AFlightsRawSensorIsTooShort) {
  PLUMB_REQUIRE_DATA(path, "px4_ulog/sample_log_small.ulg");
  TempDir dir;
  const std::string out = dir.path("t.yaml");
  const auto r = run_cli("thermal '" + path + "' --topic sensor_accel:0 -o " + out);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(test::count_of(r.err, "\n"), 1u) << r.err;
  EXPECT_NE(r.err.find("give 0 windows of 10 s with 10 samples or more"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(Logs, ThermalSharedUlog,
                         ::testing::Values("sample.ulg", "sample_appended_multiple.ulg",
                                           "sample_log_small.ulg",
                                           "sample_logging_tagged_and_default_params.ulg",
                                           "sample_px4_events.ulg"));

}  // namespace
}  // namespace plumb
