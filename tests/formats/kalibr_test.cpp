// Kalibr export: the scale-misalignment intrinsics are the exact inverses of plumb's models
// in SI units, raw-count calibrations are refused with what to do, and the noise keys come
// from `plumb noise`'s file or are left as comments.

#include "plumb/formats/kalibr.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "plumb/core/error.hpp"
#include "plumb/sim/random.hpp"
#include "support/test_support.hpp"

namespace plumb {
namespace {

using formats::kalibr_intrinsics;
using formats::kalibr_yaml;

models::ImuCalibration physical(AccelUnits acc_in, AccelUnits acc_out, GyroUnits gyr_in,
                                GyroUnits gyr_out, bool reflected = false) {
  models::ImuCalibration f;
  models::AccelModel a;
  a.input_units = acc_in;
  a.output_units = acc_out;
  a.bias << 0.0009, -0.0052, 0.0136;
  a.scale << 1.0064, 0.9969, 0.9937;
  a.scale *= accel_factor(acc_in, acc_out);
  a.nonorthogonality << -0.0156, 0.0531, 0.0034;
  f.accelerometer = models::AccelBlock{a, std::nullopt, std::nullopt};
  models::GyroModel g;
  g.input_units = gyr_in;
  g.output_units = gyr_out;
  g.bias << 1.2, -0.4, 0.6;
  Eigen::Matrix3d K;  // T_g·S_g
  K << 1.012, 0, 0, 0.006, 0.991, 0, -0.015, 0.003, 1.005;
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(-0.01, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  g.matrix = R * K * gyro_factor(gyr_in, gyr_out);
  if (reflected) g.matrix.col(1) *= -1.0;  // the y axis wired backwards
  f.gyroscope = models::GyroBlock{g, std::nullopt, std::nullopt};
  return f;
}

void expect_inverse_maps(const models::ImuCalibration& f) {
  const auto k = kalibr_intrinsics(f, "calib.yaml");
  const auto& acc = f.accelerometer->model;
  const auto& gyr = f.gyroscope->model;
  // Kalibr's structure: lower-triangular M's (exact zeros), C_gyro_i a proper rotation.
  EXPECT_EQ(k.M_accel(0, 1), 0.0);
  EXPECT_EQ(k.M_accel(0, 2), 0.0);
  EXPECT_EQ(k.M_accel(1, 2), 0.0);
  EXPECT_EQ(k.M_gyro(0, 1), 0.0);
  EXPECT_EQ(k.M_gyro(0, 2), 0.0);
  EXPECT_EQ(k.M_gyro(1, 2), 0.0);
  EXPECT_GT(k.M_gyro(0, 0), 0.0);
  EXPECT_GT(k.M_gyro(1, 1), 0.0);
  EXPECT_LT((k.C_gyro_i * k.C_gyro_i.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_NEAR(k.C_gyro_i.determinant(), 1.0, 1e-14);
  EXPECT_EQ(k.A.isZero(0.0), !gyr.g_sensitive());

  const double a_in = accel_factor(acc.input_units, AccelUnits::kMetersPerSecond2);
  const double a_out = accel_factor(acc.output_units, AccelUnits::kMetersPerSecond2);
  const double g_in = gyro_factor(gyr.input_units, GyroUnits::kRadPerSecond);
  const double g_out = gyro_factor(gyr.output_units, GyroUnits::kRadPerSecond);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n(0.0, 5.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d a_true = sim::draw3(n, rng);  // m/s^2, IMU frame
    const Eigen::Vector3d w_true = sim::draw3(n, rng);  // rad/s
    // Kalibr's prediction of the measurement, in SI, then in the calibration's input units...
    const Eigen::Vector3d a_meas = k.M_accel * a_true + k.b_accel;
    const Eigen::Vector3d w_meas = k.M_gyro * k.C_gyro_i * w_true + k.A * a_true + k.b_gyro;
    // ...calibrated by plumb's models gives back the true values.
    const Eigen::Vector3d a_back = acc.apply(a_meas / a_in, kNoTemperature) * a_out;
    const Eigen::Vector3d w_back = gyr.apply(w_meas / g_in, a_true, kNoTemperature) * g_out;
    ASSERT_TRUE(test::near_vec(a_true, a_back, 1e-12 * (1 + a_true.norm()))) << trial;
    ASSERT_TRUE(test::near_vec(w_true, w_back, 1e-12 * (1 + w_true.norm()))) << trial;
  }
}

TEST(KalibrExport, InverseMapsComposeToIdentityWithPlumbsModels) {
  expect_inverse_maps(
      physical(AccelUnits::kG, AccelUnits::kG, GyroUnits::kRadPerSecond, GyroUnits::kRadPerSecond));
  expect_inverse_maps(physical(AccelUnits::kG, AccelUnits::kMetersPerSecond2,
                               GyroUnits::kDegPerSecond, GyroUnits::kRadPerSecond));
  expect_inverse_maps(physical(AccelUnits::kMetersPerSecond2, AccelUnits::kG,
                               GyroUnits::kDegPerSecond, GyroUnits::kDegPerSecond));
}

TEST(KalibrExport, GSensitivityBecomesKalibrsA) {
  auto f = physical(AccelUnits::kG, AccelUnits::kMetersPerSecond2, GyroUnits::kDegPerSecond,
                    GyroUnits::kDegPerSecond);
  f.gyroscope->model.g_sensitivity << 1e-3, 4e-3, -8e-3, -1.5e-2, 1e-3, 1e-2, -8e-3, -9e-3, 3e-3;
  expect_inverse_maps(f);
  EXPECT_NE(kalibr_yaml(f, nullptr, "x").find("= M^-1 * G of plumb"), std::string::npos);
}

TEST(KalibrExport, ReflectedGyroTriadKeepsCGyroIARotation) {
  const auto f = physical(AccelUnits::kG, AccelUnits::kG, GyroUnits::kDegPerSecond,
                          GyroUnits::kRadPerSecond, true);
  expect_inverse_maps(f);
  EXPECT_LT(kalibr_intrinsics(f, "x").M_gyro(2, 2), 0.0);
}

TEST(KalibrExport, AccelMatrixIsTheInverseOfTS) {
  const auto f =
      physical(AccelUnits::kG, AccelUnits::kG, GyroUnits::kRadPerSecond, GyroUnits::kRadPerSecond);
  const auto k = kalibr_intrinsics(f, "x");
  EXPECT_LT((k.M_accel * f.accelerometer->model.matrix() - Eigen::Matrix3d::Identity()).norm(),
            1e-15);
  EXPECT_TRUE(test::near_vec(f.accelerometer->model.bias * kStandardGravity, k.b_accel, 1e-15));
}

TEST(KalibrExport, RawCountsAreRefusedSayingWhatToDo) {
  auto f =
      physical(AccelUnits::kG, AccelUnits::kG, GyroUnits::kRadPerSecond, GyroUnits::kRadPerSecond);
  f.accelerometer->model.input_units = AccelUnits::kCounts;
  try {
    (void)kalibr_intrinsics(f, "calib.yaml");
    FAIL() << "counts accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find("calib.yaml: the accelerometer is calibrated from raw counts"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("plumb apply"), std::string::npos) << m;
    EXPECT_NE(m.find("'calibrated'"), std::string::npos) << m;
  }
  f = physical(AccelUnits::kG, AccelUnits::kG, GyroUnits::kRadPerSecond, GyroUnits::kRadPerSecond);
  f.gyroscope->model.input_units = GyroUnits::kCounts;
  EXPECT_THROW((void)kalibr_intrinsics(f, "x"), InputError);
  f.gyroscope.reset();
  EXPECT_THROW((void)kalibr_intrinsics(f, "x"), InputError);
}

TEST(KalibrExport, WithoutNoiseFileTheNoiseKeysAreCommentsSayingRunPlumbNoise) {
  const auto y = kalibr_yaml(
      physical(AccelUnits::kG, AccelUnits::kG, GyroUnits::kRadPerSecond, GyroUnits::kRadPerSecond),
      nullptr, "calib.yaml");
  for (const char* key :
       {"accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density",
        "gyroscope_random_walk", "update_rate", "rostopic"}) {
    EXPECT_NE(y.find(std::string("# ") + key + ": "), std::string::npos) << key << "\n" << y;
    EXPECT_EQ(y.find(std::string("\n") + key + ":"), std::string::npos) << key << "\n" << y;
  }
  EXPECT_NE(y.find("plumb noise"), std::string::npos);
  for (const char* want :
       {"model: scale-misalignment\n", "accelerometers:\n  M:", "gyroscopes:\n  M:", "  A:",
        "  C_gyro_i:", "a_meas = M_accel * a_true + b_a",
        "w_meas = M_gyro * C_gyro_i * w_true + A * a + b_g",
        "from the IMU (accelerometer) frame into the gyro frame"})
    EXPECT_NE(y.find(want), std::string::npos) << want << "\n" << y;
  // Without noise keys the parser says it is not a noise file.
  EXPECT_THROW(formats::parse_kalibr_noise(y, "out.yaml"), InputError);
}

TEST(KalibrExport, NoiseKeysComeFromPlumbNoisesFile) {
  // As `plumb noise -o imu.yaml` writes it.
  const std::string noise =
      "# Kalibr IMU noise file (kalibr_calibrate_imu_camera --imu).\n"
      "accelerometer_noise_density: 1.470000e-03  # [m/s^2/sqrt(Hz)]\n"
      "accelerometer_random_walk: 9.800000e-05  # [m/s^3/sqrt(Hz)]\n"
      "gyroscope_noise_density: 8.730000e-05  # [rad/s/sqrt(Hz)]\n"
      "gyroscope_random_walk: 1.750000e-06  # [rad/s^2/sqrt(Hz)]\n"
      "rostopic: /imu0  # the IMU topic\n"
      "update_rate: 200.0000  # [Hz]\n";
  const auto keys = formats::parse_kalibr_noise(noise, "imu.yaml");
  ASSERT_TRUE(keys.noise.accel_noise_density && keys.noise.gyro_random_walk);
  EXPECT_EQ(*keys.noise.accel_noise_density, 1.47e-3);
  EXPECT_EQ(*keys.noise.update_rate_hz, 200.0);
  EXPECT_EQ(*keys.rostopic, "/imu0");
  const auto y = kalibr_yaml(
      physical(AccelUnits::kG, AccelUnits::kG, GyroUnits::kRadPerSecond, GyroUnits::kRadPerSecond),
      &keys, "calib.yaml");
  EXPECT_NE(y.find("\naccelerometer_noise_density: 0.00147 "), std::string::npos) << y;
  EXPECT_NE(y.find("\ngyroscope_random_walk: 1.75e-06 "), std::string::npos) << y;
  EXPECT_NE(y.find("\nupdate_rate: 200 "), std::string::npos) << y;
  EXPECT_NE(y.find("\nrostopic: /imu0\n"), std::string::npos) << y;
  EXPECT_EQ(y.find("run `plumb noise`"), std::string::npos) << y;
  // The output is itself a noise file Kalibr (and plumb) can read.
  const auto back = formats::parse_kalibr_noise(y, "out.yaml");
  EXPECT_EQ(back.noise.gyro_noise_density, keys.noise.gyro_noise_density);
  EXPECT_EQ(back.noise.accel_random_walk, keys.noise.accel_random_walk);
  // Kalibr's own result files nest the keys under imu0.
  const auto nested = formats::parse_kalibr_noise(
      "imu0:\n  gyroscope_noise_density: 0.004\n  update_rate: 100.0\n", "imu-results.yaml");
  EXPECT_EQ(nested.noise.gyro_noise_density, 0.004);
  EXPECT_FALSE(nested.noise.accel_noise_density);
  EXPECT_THROW(formats::parse_kalibr_noise("gyroscope_noise_density: fast\n", "x"), InputError);
}

}  // namespace
}  // namespace plumb
