// The calibration-file loader on hostile text (cases found by fuzz/calibration_file_fuzz.cpp):
// whatever the YAML holds, the answer is the calibration or one InputError naming the key.

#include "plumb/io/calibration_file.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "plumb/core/error.hpp"

namespace plumb {
namespace {

const std::string kHead = "format: plumb-calibration/1\n";
const std::string kGyro =
    "gyroscope:\n  input_units: counts\n  output_units: rad/s\n  bias: [1, 2, 3]\n"
    "  matrix: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n";

// The InputError's message, or "accepted".
std::string refusal(const std::string& text) {
  try {
    io::parse_calibration(text, "c.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(CalibrationFile, AWellFormedBlockIsAccepted) { EXPECT_EQ(refusal(kHead + kGyro), "accepted"); }

// The log block (an autopilot log's messages and device ids) reads back as written.
TEST(CalibrationFile, TheLogBlockRoundTrips) {
  auto cal = io::parse_calibration(kHead + kGyro, "c.yaml");
  cal.imu_source = models::LogSource{"sensor_accel:1 + sensor_gyro:1", false, 4294967295u};
  cal.mag_source = models::LogSource{"vehicle_magnetometer:0", true, 396297};
  const auto back = io::parse_calibration(io::to_yaml(cal), "c.yaml");
  ASSERT_TRUE(back.imu_source && back.mag_source);
  EXPECT_EQ(back.imu_source->message, "sensor_accel:1 + sensor_gyro:1");
  EXPECT_FALSE(back.imu_source->corrected);
  EXPECT_EQ(back.imu_source->device_id, 4294967295u);
  EXPECT_EQ(back.mag_source->message, "vehicle_magnetometer:0");
  EXPECT_TRUE(back.mag_source->corrected);
  EXPECT_EQ(back.mag_source->device_id, 396297u);
  EXPECT_NE(refusal(kHead + kGyro + "log:\n  imu: {message: x, stage: cooked, device_id: 1}\n")
                .find("log.imu.stage: expected raw or corrected"),
            std::string::npos);
  EXPECT_NE(refusal(kHead + kGyro + "log:\n  imu: {message: x, stage: raw, device_id: 5e9}\n")
                .find("does not fit 32 bits"),
            std::string::npos);
}

TEST(CalibrationFile, AListOrMappingWhereTextBelongsIsAnInputError) {
  // Found by fuzzing: yaml-cpp's conversion exception escaped as an internal error.
  EXPECT_EQ(refusal("format: {a: 1}\n" + kGyro),
            "c.yaml: format: expected a single value (line 1)");
  EXPECT_EQ(refusal(kHead + "generator: [1, 2]\n" + kGyro),
            "c.yaml: generator: expected a single value (line 2)");
  EXPECT_EQ(refusal(kHead + "[1]: x\n" + kGyro),
            "c.yaml: top level key: expected a single value (line 2)");
  EXPECT_EQ(refusal(kHead + "gyroscope: [1, 2]\n"),
            "c.yaml: gyroscope: expected a mapping of keys (line 2)");
  EXPECT_EQ(refusal(kHead + "gyroscope:\n  input_units: [counts]\n"),
            "c.yaml: gyroscope.input_units: expected a single value (line 3)");
}

TEST(CalibrationFile, NonFiniteNumbersAndBadCountsAreRefused) {
  std::string g = kGyro;
  g.replace(g.find("[1, 2, 3]"), 9, "[.nan, 2, 3]");
  EXPECT_EQ(refusal(kHead + g), "c.yaml: gyroscope.bias: expected a finite number (line 5)");
  for (const char* motions : {"-1", "1e300", "2.5", ".inf"}) {
    const std::string fit = std::string("  fit: {motions: ") + motions +
                            ", residual_before_deg: 1, residual_after_deg: 0.5}\n";
    EXPECT_NE(refusal(kHead + kGyro + fit).find("gyroscope.fit.motions: expected a"),
              std::string::npos)
        << motions;
  }
}

TEST(CalibrationFile, AMalformedSigmaIsAnInputError) {
  // Found by fuzzing: the error thrown halfway through Eigen's comma initializer aborted.
  const std::string acc =
      "accelerometer:\n  input_units: counts\n  output_units: g\n  bias: [1, 2, 3]\n"
      "  scale: [1, 1, 1]\n  sigma: {bias: [1, 1, 1], scale: [1, 1, 1], nonorthogonality: x}\n";
  EXPECT_EQ(refusal(kHead + acc),
            "c.yaml: accelerometer.sigma.nonorthogonality: expected a list of 3 numbers (line 7)");
}

TEST(CalibrationFile, NestingThatWouldExhaustTheStackIsRefusedFirst) {
  EXPECT_EQ(refusal(kHead + "x: " + std::string(100000, '[')),
            "c.yaml: line 2: nested deeper than 64 levels: not a plumb calibration file");
  std::string dashes;
  for (int i = 0; i < 1000; ++i) dashes += "- ";
  EXPECT_EQ(refusal(kHead + dashes + "x\n"),
            "c.yaml: line 2: nested deeper than 64 levels: not a plumb calibration file");
  std::string indented = kHead;
  for (int i = 0; i < 300; ++i) indented += std::string(i, ' ') + "k" + std::to_string(i) + ":\n";
  EXPECT_NE(refusal(indented).find("nested deeper than 64 levels"), std::string::npos);
  // Brackets inside quoted text and comments, and an apostrophe, are not nesting.
  EXPECT_EQ(refusal(kHead + "generator: \"" + std::string(200, '[') + "\"  # " +
                    std::string(200, '{') + "\n" + kGyro),
            "accepted");
  EXPECT_EQ(refusal(kHead + "generator: plumb's own\n" + kGyro), "accepted");
}

TEST(CalibrationFile, TooLargeIsRefusedBeforeParsing) {
  EXPECT_EQ(refusal(kHead + kGyro + "# " + std::string(2 << 20, 'x') + "\n"),
            "c.yaml: larger than 1048576 bytes: not a plumb calibration file");
}

}  // namespace
}  // namespace plumb

namespace plumb {
namespace {

// Every accelerometer model, its terms and their sigma, round-trips through the YAML.
models::ImuCalibration extended(models::AccelModelKind kind) {
  models::ImuCalibration f;
  models::AccelBlock a;
  a.model.kind = kind;
  a.model.input_units = AccelUnits::kCounts;
  a.model.output_units = AccelUnits::kMetersPerSecond2;
  a.model.scale << 0.0024, 0.0025, 0.0023;
  a.model.bias << 33123.8, 33275.2, 32364.4;
  a.model.nonorthogonality << -0.0036, -0.0094, -0.0213;
  a.model.quadratic << 1e-4, -2e-4, 3e-4;
  a.model.asymmetry << 0.002, -0.001, 0.0005;
  a.model.reference_temp_c = 31.2;
  a.model.bias_temp << 0.5, -0.25, 0.125;
  a.model.scale_temp << 1e-4, -2e-4, 5e-5;
  Eigen::Matrix<double, 9, 1> sigma;
  sigma << 0.1, 0.2, 0.3, 1e-7, 2e-7, 3e-7, 1e-4, 2e-4, 3e-4;
  a.sigma = sigma;
  const int k = models::extra_param_count(kind);
  if (k > 0) a.extra_sigma = Eigen::VectorXd::LinSpaced(k, 1e-5, 6e-5);
  f.accelerometer = a;
  return f;
}

TEST(CalibrationFile, EveryAccelerometerModelRoundTrips) {
  using models::AccelModelKind;
  for (auto kind : {AccelModelKind::kLinear, AccelModelKind::kQuadratic,
                    AccelModelKind::kAsymmetric, AccelModelKind::kTemperature}) {
    const auto f = extended(kind);
    const std::string text = io::to_yaml(f);
    const auto back = io::parse_calibration(text, "c.yaml");
    ASSERT_TRUE(back.accelerometer) << text;
    const auto& m = back.accelerometer->model;
    EXPECT_EQ(m.kind, kind) << text;
    EXPECT_NE(text.find(fmt::format("model: {}", models::to_string(kind))), std::string::npos);
    const Eigen::Vector3d raw(33000, 34000, 31000);
    EXPECT_LT((m.apply(raw, 28.0) - f.accelerometer->model.apply(raw, 28.0)).norm(), 1e-9) << text;
    EXPECT_EQ(m.extra_params().size(), models::extra_param_count(kind));
    if (kind != AccelModelKind::kLinear) {
      ASSERT_TRUE(back.accelerometer->extra_sigma) << text;
      EXPECT_LT((*back.accelerometer->extra_sigma - *f.accelerometer->extra_sigma).norm(), 1e-15);
    } else {
      EXPECT_FALSE(back.accelerometer->extra_sigma);
    }
  }
}

TEST(CalibrationFile, TheLinearModelIsStillReadUnderItsOldNameSeed9) {
  const std::string acc =
      "accelerometer:\n  input_units: g\n  output_units: g\n  bias: [0, 0, 0]\n"
      "  scale: [1, 1, 1]\n  nonorthogonality: [0, 0, 0]\n";
  for (const char* name : {"seed9", "linear"}) {
    const auto f = io::parse_calibration(kHead + acc + "  model: " + name + "\n", "c.yaml");
    ASSERT_TRUE(f.accelerometer);
    EXPECT_EQ(f.accelerometer->model.kind, models::AccelModelKind::kLinear);
  }
  EXPECT_NE(io::to_yaml(io::parse_calibration(kHead + acc + "  model: seed9\n", "c.yaml"))
                .find("model: linear"),
            std::string::npos);
}

TEST(CalibrationFile, AnExtendedTermOfAnotherModelIsRefused) {
  const std::string acc =
      "accelerometer:\n  input_units: g\n  output_units: g\n  bias: [0, 0, 0]\n"
      "  scale: [1, 1, 1]\n";
  EXPECT_EQ(refusal(kHead + acc + "  model: quadratic\n"),
            "c.yaml: accelerometer: missing key 'quadratic'");
  EXPECT_EQ(refusal(kHead + acc + "  model: seed9\n  quadratic: [0, 0, 0]\n"),
            "c.yaml: accelerometer.quadratic: belongs to model quadratic, but the model is linear");
  EXPECT_NE(refusal(kHead + acc + "  model: cubic\n").find("'cubic' is not known"),
            std::string::npos);
  EXPECT_NE(
      refusal(kHead + acc + "  model: asymmetric\n  asymmetry: [0, 0, 0]\n  asymmetry_width: 0.5\n")
          .find("asymmetry_width: 0.5 is not this version's width 0.02"),
      std::string::npos);
  EXPECT_EQ(refusal(kHead + acc +
                    "  model: temperature\n  bias_temperature: [0, 0, 0]\n"
                    "  scale_temperature: [0, 0, 0]\n"),
            "c.yaml: accelerometer: missing key 'reference_temperature'");
}

}  // namespace
}  // namespace plumb

namespace plumb {
namespace {

// A value of any magnitude from 1e-9 to 1e5 and either sign, with all 53 bits of mantissa.
double any_double(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> mantissa(1.0, 2.0), exponent(-30.0, 17.0);
  const double v = mantissa(rng) * std::ldexp(1.0, static_cast<int>(exponent(rng)));
  return rng() & 1 ? v : -v;
}

template <class M>
void fill(M& m, std::mt19937_64& rng, bool positive = false) {
  for (Eigen::Index i = 0; i < m.size(); ++i)
    m.data()[i] = positive ? std::abs(any_double(rng)) : any_double(rng);
}

// Every number of a calibration read back from its file is the double that was written.
TEST(CalibrationFile, EveryNumberReadsBackToTheSameDouble) {
  std::mt19937_64 rng(20261223);
  for (int trial = 0; trial < 50; ++trial) {
    models::ImuCalibration f;
    models::AccelBlock a;
    fill(a.model.bias, rng);
    fill(a.model.scale, rng, true);
    fill(a.model.nonorthogonality, rng);
    a.sigma = models::AccelModel::Params();
    fill(*a.sigma, rng, true);
    models::AccelFitInfo fi;
    fi.poses = 24;
    fi.rmse_before = std::abs(any_double(rng));
    fi.rmse_after = std::abs(any_double(rng));
    fi.gravity = std::abs(any_double(rng));
    fi.threshold_factor = std::abs(any_double(rng));
    fi.rmse_held_out = std::abs(any_double(rng));
    a.fit = fi;
    f.accelerometer = a;
    models::GyroBlock g;
    fill(g.model.bias, rng);
    fill(g.model.matrix, rng);
    g.sigma = models::GyroModel::Params();
    fill(*g.sigma, rng, true);
    g.fit = models::GyroFitInfo{37, std::abs(any_double(rng)), std::abs(any_double(rng))};
    f.gyroscope = g;
    models::MagBlock m;
    fill(m.model.offset, rng);
    fill(m.model.matrix, rng);
    const Eigen::Matrix3d soft_iron = m.model.matrix;  // unaligned: symmetric
    m.model.matrix = soft_iron + soft_iron.transpose();
    m.model.field_norm = std::abs(any_double(rng));
    f.magnetometer = m;

    const std::string text = io::to_yaml(f);
    const auto back = io::parse_calibration(text, "c.yaml");
    ASSERT_TRUE(back.accelerometer && back.gyroscope && back.magnetometer) << text;
    const auto& ba = *back.accelerometer;
    ASSERT_EQ(ba.model.bias, a.model.bias) << text;
    ASSERT_EQ(ba.model.scale, a.model.scale) << text;
    ASSERT_EQ(ba.model.nonorthogonality, a.model.nonorthogonality) << text;
    ASSERT_TRUE(ba.sigma && ba.fit) << text;
    ASSERT_EQ(*ba.sigma, *a.sigma) << text;
    ASSERT_EQ(ba.fit->rmse_before, fi.rmse_before) << text;
    ASSERT_EQ(ba.fit->rmse_after, fi.rmse_after) << text;
    ASSERT_EQ(ba.fit->gravity, fi.gravity) << text;
    ASSERT_EQ(ba.fit->threshold_factor, fi.threshold_factor) << text;
    ASSERT_EQ(ba.fit->rmse_held_out, fi.rmse_held_out) << text;
    const auto& bg = *back.gyroscope;
    ASSERT_EQ(bg.model.bias, g.model.bias) << text;
    ASSERT_EQ(bg.model.matrix, g.model.matrix) << text;
    ASSERT_TRUE(bg.sigma && bg.fit) << text;
    ASSERT_EQ(*bg.sigma, *g.sigma) << text;
    ASSERT_EQ(bg.fit->residual_before_deg, g.fit->residual_before_deg) << text;
    ASSERT_EQ(bg.fit->residual_after_deg, g.fit->residual_after_deg) << text;
    const auto& bm = *back.magnetometer;
    ASSERT_EQ(bm.model.offset, m.model.offset) << text;
    ASSERT_EQ(bm.model.matrix, m.model.matrix) << text;
    ASSERT_EQ(bm.model.field_norm, m.model.field_norm) << text;
  }
}

}  // namespace
}  // namespace plumb
