#include "plumb/formats/imu_tk.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "plumb/core/error.hpp"
#include "support/test_support.hpp"

namespace plumb::formats {
namespace {

// imu_tk's own XSens result, as its .calib files hold it (values from
// shared/data/imu_tk/SOURCE.md).
const char* kAcc =
    "1 -0.003359299033 -0.008906394743\n0 1 -0.02133411939\n0 0 1\n\n"
    "0.002412784628 0 0\n0 0.002427122796 0\n0 0 0.002411680276\n\n"
    "33124.18256\n33275.17943\n32364.41565\n\n";
const char* kGyr =
    "1 0.005936340457 0.001111009494\n0.008088118406 1 -0.05355686184\n"
    "0.02530672142 -0.002551302866 1\n\n"
    "0.0002092945259 0 0\n0 0.0002098985397 0\n0 0 0.0002094829842\n\n"
    "32777.13994\n32459.80288\n32511.84746\n\n";

TEST(ImuTkCalib, ParsesAndWritesBack) {
  const auto t = parse_imu_tk_calib(kAcc, "acc.calib");
  EXPECT_DOUBLE_EQ(t.misalignment(0, 1), -0.003359299033);
  EXPECT_DOUBLE_EQ(t.scale(2, 2), 0.002411680276);
  EXPECT_DOUBLE_EQ(t.bias[1], 33275.17943);
  const auto again = parse_imu_tk_calib(to_imu_tk_calib(t), "again");
  EXPECT_TRUE(test::near_vec(Eigen::Map<const Eigen::VectorXd>(t.matrix().data(), 9),
                             Eigen::Map<const Eigen::VectorXd>(again.matrix().data(), 9), 0.0));
}

TEST(ImuTkCalib, MalformedFilesSayWhat) {
  try {
    (void)parse_imu_tk_calib("1 0 0\n0 1 x\n", "bad.calib");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).substr(0, 33), "bad.calib:2: not a number: \"x\" (a");
  }
  EXPECT_THROW((void)parse_imu_tk_calib("1 0 0 0 1 0 0 0 1\n", "short.calib"), InputError);
}

// Carried into plumb's frame, an imu_tk calibration gives the same |a| for every reading and
// the same gyro rates up to the frame rotation, so residuals compare like for like.
TEST(ImuTkCalib, IntoPlumbsFrameKeepsNormsAndRelativeRotations) {
  const auto acc = parse_imu_tk_calib(kAcc, "acc");
  const auto gyr = parse_imu_tk_calib(kGyr, "gyr");
  const auto f = from_imu_tk(acc, &gyr, AccelUnits::kCounts, AccelUnits::kMetersPerSecond2,
                             GyroUnits::kCounts, GyroUnits::kRadPerSecond);
  ASSERT_TRUE(f.accelerometer && f.gyroscope);
  const Eigen::Vector3d raw(36000, 31000, 33000), w_raw(33000, 31000, 34000);
  const Eigen::Vector3d a_tk = acc.matrix() * (raw - acc.bias);
  const Eigen::Vector3d a_pl = f.accelerometer->model.apply(raw, kNoTemperature);
  EXPECT_NEAR(a_tk.norm(), a_pl.norm(), 1e-12 * a_tk.norm());
  const Eigen::Vector3d w_tk = gyr.matrix() * (w_raw - gyr.bias);
  const Eigen::Vector3d w_pl =
      f.gyroscope->model.apply(w_raw, Eigen::Vector3d::Zero(), kNoTemperature);
  // Same rotation R maps both sensors: angles between a and w are kept.
  EXPECT_NEAR(a_tk.dot(w_tk), a_pl.dot(w_pl), 1e-12 * a_tk.norm() * w_tk.norm());
  EXPECT_NEAR(w_tk.norm(), w_pl.norm(), 1e-15);
  // And back to imu_tk's form exactly.
  const auto back = accel_to_imu_tk(*f.accelerometer);
  EXPECT_NEAR((back.matrix() * (raw - back.bias)).norm(), a_tk.norm(), 1e-12 * a_tk.norm());
  const auto gback = gyro_to_imu_tk(*f.gyroscope);
  EXPECT_TRUE(test::near_vec(w_pl, gback.matrix() * (w_raw - gback.bias), 1e-15));
}

}  // namespace
}  // namespace plumb::formats
