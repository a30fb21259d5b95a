// Noise characterisation of the public still recordings in ../shared/data (each test skips,
// saying so, when its folder is absent): the Allan deviation at 1 s against the figures their
// SOURCE.md reports, and the Kalibr file they give.

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>

#include "plumb/core/units.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

void print(const noise::NoiseAnalysis& r) {
  for (const auto& a : r.axes) {
    const double d = a.gyro ? kDegPerRad : 1.0 / kStandardGravity;
    std::printf("%s: adev(1 s) %.4g %s  N %.4g  B %.4g  K %.4g%s [SI]\n", a.name.c_str(),
                a.adev_1s * d, a.gyro ? "deg/s" : "g", a.fit.fit.white, a.fit.fit.bias_instability,
                a.fit.random_walk_reported, a.fit.random_walk_is_bound ? " (bound)" : "");
  }
}

void expect_kalibr_loads(const noise::NoiseAnalysis& r) {
  const YAML::Node y = YAML::Load(formats::to_kalibr_yaml({r.imu_noise()}));
  for (const char* key : {"accelerometer_noise_density", "accelerometer_random_walk",
                          "gyroscope_noise_density", "gyroscope_random_walk", "update_rate"}) {
    ASSERT_TRUE(y[key]) << key;
    EXPECT_GT(y[key].as<double>(), 0) << key;
  }
  EXPECT_EQ(y["rostopic"].as<std::string>(), "/imu0");
  EXPECT_NEAR(y["update_rate"].as<double>(), r.rate_hz, 1e-3);
}

// sunsided's 10.9-minute still MPU-6050 log: counts (g = count/4096, deg/s = count/131), host
// arrival timestamps (bursty, 40-70 ms bunches), mean rate 99.3 Hz. SOURCE.md: σ(1 s) gyro
// 0.0128 / 0.0091 / 0.0093 deg/s, accel 3.1e-4 / 3.0e-4 / 4.9e-4 g.
TEST(NoiseRecordings, SunsidedTenMinutesMatchesItsSourceAtOneSecond) {
  PLUMB_REQUIRE_DATA(path,
                     "mpu6050_hmc5883l_sunsided/unmoved-with-x-pointing-forward-10min_mpu6050.csv");
  noise::NoiseAnalysisOptions o;
  o.accel_counts_per_g = 4096;
  o.gyro_counts_per_dps = 131;
  const auto r = noise::analyze_still_log(path, o);
  print(r);
  EXPECT_EQ(r.samples, 65067u);
  EXPECT_NEAR(r.rate_hz, 99.3, 0.2);
  EXPECT_TRUE(r.gaps.empty()) << "the bursts are not gaps";
  ASSERT_EQ(r.axes.size(), 6u);
  const double gyro_dps[3] = {0.0128, 0.0091, 0.0093};
  const double accel_g[3] = {3.1e-4, 3.0e-4, 4.9e-4};
  // 10 % : SOURCE.md's own estimate has K = 655 independent averages at 1 s (3 % each), and
  // its τ grid differs from ours.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.axes[i].adev_1s / kStandardGravity / accel_g[i], 1.0, 0.1) << r.axes[i].name;
    EXPECT_NEAR(r.axes[3 + i].adev_1s * kDegPerRad / gyro_dps[i], 1.0, 0.1) << r.axes[3 + i].name;
  }
  expect_kalibr_loads(r);
}

// tomisuarez2's 449 s still MPU-6050 log: counts at 16384 LSB/g and 131 LSB/(deg/s), no
// timestamps, 100 Hz from the `Fs,100` preamble. SOURCE.md: σ(1 s) gyro 0.007-0.011 deg/s,
// accel 3.0e-4-4.3e-4 g.
TEST(NoiseRecordings, TedaldiStaticMatchesItsSourceAtOneSecond) {
  PLUMB_REQUIRE_DATA(path, "mpu6050_tedaldi_tomisuarez/example_data_tinit_calc.csv");
  noise::NoiseAnalysisOptions o;
  o.accel_counts_per_g = 16384;
  o.gyro_counts_per_dps = 131;
  const auto r = noise::analyze_still_log(path, o);
  print(r);
  EXPECT_EQ(r.samples, 44930u);
  EXPECT_DOUBLE_EQ(r.rate_hz, 100.0);
  ASSERT_EQ(r.axes.size(), 6u);
  for (int i = 0; i < 3; ++i) {
    const double g = r.axes[i].adev_1s / kStandardGravity;
    EXPECT_GT(g, 0.9 * 3.0e-4) << r.axes[i].name;
    EXPECT_LT(g, 1.1 * 4.3e-4) << r.axes[i].name;
    const double dps = r.axes[3 + i].adev_1s * kDegPerRad;
    EXPECT_GT(dps, 0.9 * 0.007) << r.axes[3 + i].name;
    EXPECT_LT(dps, 1.1 * 0.011) << r.axes[3 + i].name;
  }
  expect_kalibr_loads(r);
}

}  // namespace
}  // namespace plumb
