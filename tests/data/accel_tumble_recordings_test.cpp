// The accelerometer from a real hand tumble (../shared/data/mpu6050_hmc5883l_sunsided: the
// MPU-6050 turned by hand about all axes, no still poses); skips when the folder is absent.
// Figures are printed so the report can quote them.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

TEST(AccelTumbleRecordings, Mpu6050FullSphereTumbleBeatsRaw) {
  PLUMB_REQUIRE_DATA(path, "mpu6050_hmc5883l_sunsided/full-sphere_mpu6050.csv");
  const io::ImuLog log = io::read_log(path);
  calib::AccelCalibrationOptions o;
  o.data = calib::AccelData::kTumble;
  o.input_units = AccelUnits::kCounts;
  const auto cal = calib::calibrate_accel(log, o);
  ASSERT_EQ(cal.data, calib::AccelData::kTumble);
  // Raw: the counts at the data sheet's 4096 a g (SOURCE.md), over the windows fitted.
  std::vector<double> raw, after;
  for (const auto& w : cal.quasi_static) {
    raw.push_back(w.accel_mean_raw.norm() / 4096.0 - 1.0);
    after.push_back(cal.fit.model.apply(w.accel_mean_raw, kNoTemperature).norm() - 1.0);
  }
  const auto& q = cal.quasi_static_summary;
  std::printf(
      "MPU-6050 full sphere: %zu of %zu windows quasi-static (%zu rejected), RMSE |a|-g raw "
      "(4096/g) %.5f g, sphere fit %.5f g -> calibrated %.5f g; b = (%.1f, %.1f, %.1f) counts, "
      "1-sigma (%.1f, %.1f, %.1f)\n",
      q.quasi_static, q.windows, q.rejected, rms(raw), q.rmse_before, rms(after),
      cal.fit.model.bias[0], cal.fit.model.bias[1], cal.fit.model.bias[2], cal.fit.sigma[0],
      cal.fit.sigma[1], cal.fit.sigma[2]);
  EXPECT_LT(rms(after), rms(raw));
  EXPECT_LT(rms(after), q.rmse_before);
}

}  // namespace
}  // namespace plumb
