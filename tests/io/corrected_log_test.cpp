#include "plumb/io/corrected_log.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "plumb/core/error.hpp"
#include "plumb/io/imu_log.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

using test::TempDir;

models::ImuCalibration seed_calibration() {
  models::ImuCalibration f;
  models::AccelBlock a;
  a.model.nonorthogonality << -0.0156, 0.0531, 0.0034;
  a.model.scale << 1.0064, 0.9969, 0.9937;
  a.model.bias << 0.0009, -0.0052, 0.0136;
  f.accelerometer = a;
  models::GyroBlock g;
  g.model.matrix << 1.01, 0.002, 0, -0.003, 0.99, 0.001, 0, 0.004, 1.02;
  g.model.bias << 0.1, -0.2, 0.3;
  g.model.input_units = GyroUnits::kDegPerSecond;
  g.model.output_units = GyroUnits::kRadPerSecond;
  f.gyroscope = g;
  return f;
}

TEST(ApplyCalibration, CorrectsSensorColumnsAndCopiesTheRest) {
  TempDir d;
  const auto in = d.write("log.csv",
                          "Fs,100\nt,ax,ay,az,gx,gy,gz,temp,label\n"
                          "0.00,0.1,0.2,0.97,1,2,3,25.5,a\n0.01,0.11,0.21,0.96,1.5,2,3,25.5,b\n"
                          "0.02,0.1,0.2,0.97,1,2,3,25.6,c\n");
  const auto out = d.path("out.csv");
  const auto cal = seed_calibration();
  const auto stats = apply_calibration(cal, in, out);
  EXPECT_EQ(stats.rows, 3u);
  const std::string text = test::slurp(out);
  EXPECT_EQ(text.substr(0, text.find('\n', 7) + 1),
            "Fs,100\nt,ax_g,ay_g,az_g,gx_rads,gy_rads,gz_rads,temp,label\n");
  EXPECT_NE(text.find(",25.5,a\n"), std::string::npos) << text;
  // The corrected log reads back with its units from the names, equal to the model.
  ReadOptions ro;
  const ImuLog back = read_log(out, ro);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back.accel_units, AccelUnits::kG);
  EXPECT_EQ(back.gyro_units, GyroUnits::kRadPerSecond);
  EXPECT_TRUE(test::near_vec(cal.accelerometer->model.apply({0.11, 0.21, 0.96}, kNoTemperature),
                             back.accel_raw[1], 1e-8));
  EXPECT_TRUE(test::near_vec(
      cal.gyroscope->model.apply({1.5, 2, 3}, Eigen::Vector3d::Zero(), kNoTemperature),
      back.gyro_raw[1], 1e-8));
}

TEST(ApplyCalibration, GSensitiveGyroUsesTheCalibratedAccelerationOfTheSameRow) {
  TempDir d;
  const auto in = d.write("log.csv",
                          "t,ax,ay,az,gx,gy,gz\n0.00,0.1,0.2,0.97,1,2,3\n"
                          "0.01,-0.9,0.21,0.1,1.5,2,3\n0.02,0.1,-0.95,0.2,1,2,3\n");
  auto cal = seed_calibration();
  cal.gyroscope->model.g_sensitivity << 1e-4, 3e-4, -2e-4, -2.6e-4, 2e-5, 1.7e-4, 1e-4, -5e-5, 0;
  const auto out = d.path("out.csv");
  apply_calibration(cal, in, out);
  const ImuLog back = read_log(out, {});
  const ImuLog raw = read_log(in, {});
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    // The accelerometer block outputs g; G is per m/s^2.
    const Eigen::Vector3d a =
        cal.accelerometer->model.apply(raw.accel_raw[i], kNoTemperature) * kStandardGravity;
    EXPECT_TRUE(test::near_vec(cal.gyroscope->model.apply(raw.gyro_raw[i], a, kNoTemperature),
                               back.gyro_raw[i], 1e-8))
        << i;
  }
  // Without the accelerometer's columns there is no specific force: refused, nothing written.
  const auto gyro_only = d.write("g.csv", "t,gx,gy,gz\n0,1,2,3\n0.01,1,2,3\n0.02,1,2,3\n");
  const auto out2 = d.path("out2.csv");
  try {
    apply_calibration(cal, gyro_only, out2);
    ADD_FAILURE() << "a g-sensitive gyro without accelerometer columns was corrected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("g-sensitive"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out2));
}

TEST(ApplyCalibration, RefusesAnAlreadyCorrectedLog) {
  TempDir d;
  const auto in = d.write("c.csv", "t,ax_g,ay_g,az_g\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n");
  auto cal = seed_calibration();
  cal.accelerometer->model.input_units = AccelUnits::kCounts;
  try {
    (void)apply_calibration(cal, in, d.path("o.csv"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("column 'ax_g' is in g by its name, but the calibration's "
                                         "accelerometer takes counts"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(d.path("o.csv")));
}

TEST(ApplyCalibration, NeverWritesOverItsInput) {
  TempDir d;
  const auto in = d.write("l.csv", "t,ax,ay,az\n0,0,0,1\n0.01,0,0,1\n0.02,0,0,1\n");
  const std::string before = test::slurp(in);
  EXPECT_THROW((void)apply_calibration(seed_calibration(), in, in), InputError);
  EXPECT_EQ(test::slurp(in), before);
}

TEST(ApplyCalibration, ABadRowLeavesNoOutput) {
  TempDir d;
  std::string text = "t,ax,ay,az\n";
  for (int i = 0; i < 20000; ++i) text += std::to_string(i * 0.01) + ",0,0,1\n";
  text += "200.0,0,x,1\n";
  const auto in = d.write("b.csv", text);
  EXPECT_THROW((void)apply_calibration(seed_calibration(), in, d.path("o.csv")), InputError);
  EXPECT_FALSE(std::filesystem::exists(d.path("o.csv")));
  for (const auto& e : std::filesystem::directory_iterator(d.path("")))
    EXPECT_EQ(e.path().filename().string().find(".o.csv"), std::string::npos)
        << "temporary left behind";
}

TEST(ApplyCalibration, HeaderlessLogGetsRoleNames) {
  TempDir d;
  const auto in = d.write("x.mat", "0.00 1 2 3\n0.01 1 2 3\n0.02 1 2 3\n");
  const auto out = d.path("x.csv");
  (void)apply_calibration(seed_calibration(), in, out);
  EXPECT_EQ(test::slurp(out).substr(0, 20), "t ax_g ay_g az_g\n0.0");
}

}  // namespace
}  // namespace plumb::io

namespace plumb::io {
namespace {

TEST(ApplyCalibration, ExtendedAccelerometerModelsAreAppliedSampleBySample) {
  TempDir d;
  const auto in =
      d.write("log.csv", "t,ax,ay,az,temp\n0.00,0.1,0.2,0.97,25.5\n0.01,-0.61,0.21,-0.76,27.0\n");
  for (auto kind : {models::AccelModelKind::kQuadratic, models::AccelModelKind::kAsymmetric,
                    models::AccelModelKind::kTemperature}) {
    models::ImuCalibration cal = seed_calibration();
    cal.gyroscope.reset();
    auto& m = cal.accelerometer->model;
    m.kind = kind;
    m.quadratic << 0.003, -0.002, 0.004;
    m.asymmetry << 0.002, -0.003, 0.0015;
    m.reference_temp_c = 26.0;
    m.bias_temp << 1e-3, -2e-3, 5e-4;
    m.scale_temp << 2e-4, -1e-4, 3e-4;
    const auto out = d.path(fmt::format("out_{}.csv", models::to_string(kind)));
    (void)apply_calibration(cal, in, out);
    ReadOptions ro;
    const ImuLog back = read_log(out, ro);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_TRUE(test::near_vec(m.apply({-0.61, 0.21, -0.76}, 27.0), back.accel_raw[1], 1e-8))
        << models::to_string(kind);
    // Not the linear part alone: the extra term shows.
    const Eigen::Vector3d linear = m.matrix() * (Eigen::Vector3d(-0.61, 0.21, -0.76) - m.bias);
    EXPECT_GT((linear - back.accel_raw[1]).norm(), 1e-4) << models::to_string(kind);
  }
}

TEST(ApplyCalibration, TheTemperatureModelNeedsTheTemperatureColumn) {
  TempDir d;
  const auto in = d.write("log.csv", "t,ax,ay,az\n0.00,0.1,0.2,0.97\n0.01,0.1,0.2,0.97\n");
  models::ImuCalibration cal = seed_calibration();
  cal.gyroscope.reset();
  cal.accelerometer->model.kind = models::AccelModelKind::kTemperature;
  const auto out = d.path("out.csv");
  try {
    (void)apply_calibration(cal, in, out);
    FAIL() << "applied without a temperature";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("needs the log's temperature column"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace plumb::io
