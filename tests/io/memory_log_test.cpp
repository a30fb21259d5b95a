#include "plumb/io/memory_log.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <random>

#include "plumb/core/error.hpp"
#include "plumb/io/corrected_log.hpp"
#include "plumb/io/log_rows.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "support/test_support.hpp"

namespace plumb::io {
namespace {

using test::TempDir;

// Every term a correction can have: an extended accelerometer model with a temperature, a
// g-sensitive gyroscope whose bias follows the temperature, a magnetometer.
models::ImuCalibration full_calibration() {
  models::ImuCalibration f;
  models::AccelBlock a;
  a.model.kind = models::AccelModelKind::kQuadratic;
  a.model.nonorthogonality << -0.0156, 0.0531, 0.0034;
  a.model.scale << 1.0064, 0.9969, 0.9937;
  a.model.bias << 0.0009, -0.0052, 0.0136;
  a.model.quadratic << 0.002, -0.001, 0.003;
  f.accelerometer = a;
  models::GyroBlock g;
  g.model.matrix << 1.01, 0.002, 0, -0.003, 0.99, 0.001, 0, 0.004, 1.02;
  g.model.bias << 0.1, -0.2, 0.3;
  g.model.g_sensitivity << 1e-4, 3e-4, -2e-4, -2.6e-4, 2e-5, 1.7e-4, 1e-4, -5e-5, 0;
  g.model.bias_temp << 0.01, -0.02, 0.005;
  g.model.reference_temp_c = 25;
  g.model.input_units = GyroUnits::kDegPerSecond;
  f.gyroscope = g;
  models::MagBlock m;
  m.model.offset << 10, -20, 5;
  m.model.matrix << 0.02, 0.001, 0, 0.001, 0.021, 0, 0, 0, 0.019;
  f.magnetometer = m;
  return f;
}

std::string random_log(std::size_t rows, bool with_mag) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::string text = with_mag ? "t,ax,ay,az,gx,gy,gz,mx,my,mz,temp\n" : "t,ax,ay,az,gx,gy,gz\n";
  for (std::size_t i = 0; i < rows; ++i) {
    text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}",
                        static_cast<double>(i) * 0.01, 0.01 * n(rng), 0.01 * n(rng),
                        1 + 0.01 * n(rng), 5 * n(rng), 5 * n(rng), 5 * n(rng));
    if (with_mag)
      text += fmt::format(",{:.17g},{:.17g},{:.17g},{:.17g}", 40 * n(rng), 40 * n(rng), 40 * n(rng),
                          25 + static_cast<double>(i) * 0.01);
    text += '\n';
  }
  return text;
}

TEST(ApplyInMemory, EqualsTheStreamedApplyOfTheSameLog) {
  TempDir d;
  const auto in = d.write("log.csv", random_log(200, true));
  const auto cal = full_calibration();
  apply_calibration(cal, in, d.path("out.csv"));
  const ImuLog file = read_log(d.path("out.csv"));  // 9 significant digits
  const ImuLog mem = apply_calibration(cal, read_log(in));
  ASSERT_EQ(mem.size(), file.size());
  // The file holds 9 significant digits: 1e-8 relative to the reading's size.
  auto tol = [](const Eigen::Vector3d& v) { return 1e-8 * std::max(1.0, v.cwiseAbs().maxCoeff()); };
  for (std::size_t i = 0; i < mem.size(); ++i) {
    ASSERT_TRUE(test::near_vec(file.accel_raw[i], mem.accel_raw[i], tol(file.accel_raw[i]))) << i;
    ASSERT_TRUE(test::near_vec(file.gyro_raw[i], mem.gyro_raw[i], tol(file.gyro_raw[i]))) << i;
    ASSERT_TRUE(test::near_vec(file.mag_raw[i], mem.mag_raw[i], tol(file.mag_raw[i]))) << i;
  }
  EXPECT_EQ(mem.t_s, read_log(in).t_s);
  EXPECT_EQ(mem.accel_units, AccelUnits::kG);
  EXPECT_EQ(mem.gyro_units, GyroUnits::kRadPerSecond);
}

TEST(ApplyInMemory, RefusesWhatTheStreamedApplyRefuses) {
  TempDir d;
  const ImuLog no_temp = read_log(d.write("l.csv", random_log(20, false)));
  auto cal = full_calibration();
  try {
    (void)apply_calibration(cal, no_temp);  // the gyro bias follows the temperature
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.remedy(), Remedy::kGiveTemperature) << e.what();
  }
  cal.gyroscope->model.bias_temp.setZero();
  ImuLog counts = no_temp;
  counts.accel_units = AccelUnits::kCounts;
  EXPECT_THROW((void)apply_calibration(cal, counts), InputError);  // the model takes g
  cal.accelerometer.reset();  // the g-sensitive gyro has no specific force
  EXPECT_THROW((void)apply_calibration(cal, no_temp), InputError);
  models::ImuCalibration mag_only;
  mag_only.magnetometer = full_calibration().magnetometer;
  EXPECT_THROW((void)apply_calibration(mag_only, no_temp), InputError);
}

TEST(FinishLog, SynthesisesTimeFromTheRateAndChecksTheArrays) {
  ImuLog log;
  log.source = "arrays";
  log.accel_raw.assign(4, Eigen::Vector3d(0, 0, 1));
  finish_log(log, 200.0);
  EXPECT_EQ(log.t_s, (std::vector<double>{0, 0.005, 0.01, 0.015}));
  EXPECT_TRUE(log.timestamps_synthesised);
  EXPECT_DOUBLE_EQ(log.rate_hz, 200.0);

  auto refused = [](ImuLog l, const std::string& what) {
    try {
      finish_log(l);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  ImuLog short_acc = log;
  short_acc.accel_raw.pop_back();
  refused(short_acc, "the accelerometer has 3 samples, the timestamps 4");
  ImuLog back = log;
  back.t_s[2] = back.t_s[1];
  refused(back, "sample 2: time 0.005 s is not after the one before");
  ImuLog nan = log;
  nan.accel_raw[3].x() = std::numeric_limits<double>::quiet_NaN();
  refused(nan, "sample 3: accelerometer reading is not a finite number");
  ImuLog no_t;
  no_t.source = "arrays";
  no_t.gyro_raw.assign(3, Eigen::Vector3d::Zero());
  refused(no_t, "no timestamps and no rate");
}

TEST(RowsOf, NoiseOfALogInMemoryIsThatOfItsFile) {
  TempDir d;
  const auto path = d.write("still.csv", random_log(6000, false));
  noise::NoiseAnalysisOptions o;
  o.read.accel_units = AccelUnits::kG;
  o.read.gyro_units = GyroUnits::kDegPerSecond;
  const noise::NoiseAnalysis file = noise::analyze_still_log(path, o);
  ImuLog log = read_log(path, o.read);
  const auto rows = rows_of(log);
  const noise::NoiseAnalysis mem = noise::analyze_still_rows(*rows, o);
  ASSERT_EQ(mem.axes.size(), 6u);
  EXPECT_EQ(mem.samples, file.samples);
  for (std::size_t k = 0; k < 6; ++k) {
    ASSERT_EQ(mem.axes[k].curve.points.size(), file.axes[k].curve.points.size());
    for (std::size_t i = 0; i < mem.axes[k].curve.points.size(); ++i)
      EXPECT_NEAR(mem.axes[k].curve.points[i].adev, file.axes[k].curve.points[i].adev,
                  1e-12 * file.axes[k].curve.points[i].adev);
    EXPECT_NEAR(mem.axes[k].fit.fit.white, file.axes[k].fit.fit.white,
                1e-10 * file.axes[k].fit.fit.white);
  }
  // The units come from the log (its column hints), as from a file's names.
  const auto rows2 = rows_of(log);
  EXPECT_EQ(rows2->layout().unit_hints[static_cast<int>(Role::kAx)], "g");
}

}  // namespace
}  // namespace plumb::io
