// The tracking filter on real recordings that hold still for minutes (../shared/data; skipped
// without it): the tracked gyroscope bias against the still log's own means, which are the
// data's truth. Scale-only calibrations (the datasheet's LSB per unit, biases left at zero) so
// the filter has the whole bias to find.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "plumb/core/units.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/track/tracker.hpp"
#include "support/test_support.hpp"

namespace plumb::track {
namespace {

models::ImuCalibration scale_only(double accel_lsb_per_g, double gyro_lsb_per_dps) {
  models::ImuCalibration c;
  c.accelerometer.emplace();
  auto& a = c.accelerometer->model;
  a.input_units = AccelUnits::kCounts;
  a.output_units = AccelUnits::kG;
  a.scale.setConstant(1.0 / accel_lsb_per_g);
  c.gyroscope.emplace();
  auto& g = c.gyroscope->model;
  g.input_units = GyroUnits::kCounts;
  g.output_units = GyroUnits::kDegPerSecond;
  g.matrix = Eigen::Matrix3d::Identity() / gyro_lsb_per_dps;
  return c;
}

TrackOptions mpu6050_options() {
  TrackOptions o;
  // Allan deviation of these logs at 1 s (SOURCE.md): gyro ~0.01 deg/s, accel ~3e-4 g.
  o.gyro_noise_density = 2.5e-4;  // [rad/s/√Hz]
  o.gyro_random_walk = 1e-5;
  o.accel_noise_density = 4e-3;
  o.gyro_bias_sigma = 0.15;  // uncalibrated: biases of several deg/s
  o.accel_bias_sigma = 0.6;  // and |a| off by 4 %
  return o;
}

struct Window {
  double worst_dps = 0.0, rms_dps = 0.0;
  /// The differences in units of their combined sigma: the filter's bias sigma and the
  /// window mean's white noise (noise density / sqrt(window)).
  double worst_sigmas = 0.0, rms_sigmas = 0.0;
};

// Tracked bias at the end of each `window_s` against the calibrated gyro's mean over it.
Window compare_windows(const io::ImuLog& log, const models::ImuCalibration& cal,
                       const TrackOptions& o, double window_s, double skip_s) {
  Tracker t(cal, o);
  Window w;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0, windows = 0;
  double w0 = log.t_s.front() + skip_s;
  const auto& gm = cal.gyroscope->model;
  for (std::size_t k = 0; k < log.size(); ++k) {
    const double temp = log.has_temp() ? log.temp_c[k] : kNoTemperature;
    t.add(log.t_s[k], log.accel_raw[k], log.gyro_raw[k], temp);
    if (log.t_s[k] < w0) continue;
    sum += gm.apply(log.gyro_raw[k], Eigen::Vector3d::Zero(), temp) / kDegPerRad;
    ++n;
    if (log.t_s[k] - w0 < window_s) continue;
    const TrackState s = t.state();
    const Eigen::Vector3d d = (s.gyro_bias - sum / static_cast<double>(n)) * kDegPerRad;
    w.worst_dps = std::max(w.worst_dps, d.cwiseAbs().maxCoeff());
    w.rms_dps += d.squaredNorm() / 3.0;
    const double mean_sigma = o.gyro_noise_density / std::sqrt(window_s);
    const Eigen::Vector3d z = d.cwiseQuotient(
        (s.gyro_bias_sigma.array().square() + mean_sigma * mean_sigma).sqrt().matrix() *
        kDegPerRad);
    w.worst_sigmas = std::max(w.worst_sigmas, z.cwiseAbs().maxCoeff());
    w.rms_sigmas += z.squaredNorm() / 3.0;
    ++windows;
    sum.setZero();
    n = 0;
    w0 = log.t_s[k];
  }
  w.rms_dps = std::sqrt(w.rms_dps / static_cast<double>(windows));
  w.rms_sigmas = std::sqrt(w.rms_sigmas / static_cast<double>(windows));
  return w;
}

// A consistent filter's differences are standard normal in their combined sigma: RMS 1 (1.5
// allows for a bias walk the figures understate), and none beyond 4 (odds 6e-5 a draw).
void expect_within_sigma(const Window& w) {
  EXPECT_LT(w.rms_sigmas, 1.5);
  EXPECT_LT(w.worst_sigmas, 4.0);
}

TEST(TrackRecordings, SunsidedTenMinuteStillGyroBiasMatchesTheMeans) {
  PLUMB_REQUIRE_DATA(path,
                     "mpu6050_hmc5883l_sunsided/unmoved-with-x-pointing-forward-10min_mpu6050.csv");
  const io::ImuLog log = io::read_log(path);
  const auto cal = scale_only(4096.0, 131.0);
  const Window w = compare_windows(log, cal, mpu6050_options(), 60.0, 30.0);
  std::printf(
      "sunsided 10 min: tracked vs 60 s means: rms %.4f deg/s, worst %.4f deg/s (rms %.2f, worst "
      "%.2f sigma)\n",
      w.rms_dps, w.worst_dps, w.rms_sigmas, w.worst_sigmas);
  expect_within_sigma(w);
}

TEST(TrackRecordings, TedaldiStaticTestGyroBiasMatchesTheMeans) {
  PLUMB_REQUIRE_DATA(path, "mpu6050_tedaldi_tomisuarez/imu_static_test.csv");
  const io::ImuLog log = io::read_log(path);
  const auto cal = scale_only(16384.0, 131.0);
  TrackOptions o = mpu6050_options();
  o.gyro_noise_density = 3e-4;  // adev(1 s) 0.007..0.011 deg/s
  const Window w = compare_windows(log, cal, o, 30.0, 10.0);
  std::printf(
      "tedaldi static: tracked vs 30 s means: rms %.4f deg/s, worst %.4f deg/s (rms %.2f, worst "
      "%.2f sigma)\n",
      w.rms_dps, w.worst_dps, w.rms_sigmas, w.worst_sigmas);
  expect_within_sigma(w);
}

}  // namespace
}  // namespace plumb::track
