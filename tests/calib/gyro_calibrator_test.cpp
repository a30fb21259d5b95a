#include "plumb/calib/gyro_calibrator.hpp"

#include <gtest/gtest.h>

#include <random>

#include "plumb/core/error.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/sim/random.hpp"
#include "support/protocol_options.hpp"
#include "support/test_support.hpp"

namespace plumb::calib {
namespace {

using models::GyroModel;

sim::ProtocolOptions protocol(double rate, int poses) {
  return test::physical_protocol(rate, poses);
}

Eigen::Matrix3d truth_matrix() { return protocol(100, 24).gyro.matrix; }

// The model the options name, not chosen: what these tests check.
GyroCalibrationOptions fixed_model() {
  GyroCalibrationOptions o;
  o.choose_model = false;
  return o;
}

struct Fitted {
  AccelCalibration accel;
  GyroCalibration gyro;
};

Fitted fit(const io::ImuLog& log, GyroCalibrationOptions go = fixed_model()) {
  Fitted f;
  f.accel = calibrate_accel(log, {});
  f.gyro = calibrate_gyro(log, f.accel, go);
  return f;
}

TEST(GyroCalibration, IntegrationMatchesAConstantRate) {
  io::ImuLog log;
  for (int k = 0; k <= 100; ++k) {
    log.t_s.push_back(0.01 * k);
    log.gyro_raw.emplace_back(0.0, 0.0, kPi / 2);  // 90 deg in 1 s about z
  }
  const Eigen::Quaterniond q = integrate_rotation(log, 0, 100, GyroModel{});
  const Eigen::Quaterniond expect(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(q.angularDistance(expect), 1e-9);  // RK4's truncation of the exponential
}

TEST(GyroCalibration, NoiselessSimulationRecoversMatrixAndBias) {
  const auto o = protocol(100, 24);
  const auto rec = sim::simulate_protocol(o);
  const auto f = fit(rec.log);
  // The only error left is the integration's: RK4 on a cubic through the samples of a
  // minimum-jerk rotation at 100 Hz, about 1e-8 rad per motion.
  EXPECT_LT((f.gyro.model.matrix - truth_matrix()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((f.gyro.model.bias - o.gyro.bias).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(f.gyro.rms_after_deg, 1e-5);
  EXPECT_EQ(f.gyro.motions_used, 23u);
}

// Every entry of the fitted bias and matrix within `k` of the 1-sigma the fit reports.
void expect_within_sigma(const calib::GyroCalibration& g, const Eigen::Vector3d& bias,
                         const Eigen::Matrix3d& matrix, double k) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(g.sigma[i], 0.0) << "bias " << i;
    EXPECT_LT(std::abs(g.model.bias[i] - bias[i]), k * g.sigma[i]) << "bias " << i;
  }
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(std::abs(g.model.matrix(r, c) - matrix(r, c)), k * g.sigma[3 + 3 * r + c] + 1e-6)
          << r << "," << c;
}

TEST(GyroCalibration, RealisticNoiseAt200HzWithThirtyPoses) {
  auto o = protocol(200, 30);
  o.accel_noise_density = 100e-6;             // g/sqrt(Hz)
  o.gyro_noise_density = 0.005 / kDegPerRad;  // 0.005 deg/s/sqrt(Hz)
  const auto rec = sim::simulate_protocol(o);
  const auto f = fit(rec.log);
  // The reported uncertainty covers the error: 4 sigma (odds of 6e-5 an entry, 12 entries).
  expect_within_sigma(f.gyro, o.gyro.bias, truth_matrix(), 4.0);
}

// A motion bumped mid-turn (a 0.3 s knock of 30 deg/s about x, as a hand that hits the table
// gives): its error stands far above the others', it is left out with a warning naming it,
// and the fit of the rest recovers the matrix as if it had never been recorded.
TEST(GyroCalibration, ABumpedMotionIsLeftOutAndTheFitHolds) {
  auto o = protocol(200, 30);
  o.accel_noise_density = 100e-6;
  o.gyro_noise_density = 0.005 / kDegPerRad;
  auto rec = sim::simulate_protocol(o);
  const auto clean = fit(rec.log);
  // The knock: in the middle of the motion from pose 10 to pose 11.
  const double mid = 0.5 * (rec.holds[10].second + rec.holds[11].first);
  for (std::size_t i = 0; i < rec.log.size(); ++i)
    if (std::abs(rec.log.t_s[i] - mid) < 0.15) rec.log.gyro_raw[i][0] += 30.0 / kDegPerRad;
  const auto bumped = fit(rec.log);
  EXPECT_EQ(bumped.gyro.motions_used + 1, clean.gyro.motions_used);
  ASSERT_EQ(bumped.gyro.motions.size(), clean.gyro.motions.size());
  int left_out = -1;
  for (std::size_t i = 0; i < bumped.gyro.motions.size(); ++i)
    if (!bumped.gyro.motions[i].used) left_out = static_cast<int>(i);
  EXPECT_EQ(left_out, 10);
  bool warned = false;
  for (const auto& w : messages(bumped.gyro.diagnostics, Severity::kWarning))
    warned |= w.find("motion 11 -> 12") != std::string::npos &&
              w.find("bumped, or too fast?") != std::string::npos;
  EXPECT_TRUE(warned);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(std::abs(bumped.gyro.model.matrix(r, c) - truth_matrix()(r, c)),
                4 * bumped.gyro.sigma[3 + 3 * r + c] + 1e-6)
          << r << "," << c;
}

TEST(GyroCalibration, RawCountsConvergeWithoutANominalScale) {
  auto o = protocol(100, 24);
  o.gyro.input_units = GyroUnits::kCounts;
  o.gyro.output_units = GyroUnits::kDegPerSecond;
  o.gyro.matrix = truth_matrix() / 131.0;  // 131 LSB per deg/s
  o.gyro.bias << -427.5, 147.9, -80.7;
  o.accel.input_units = AccelUnits::kCounts;
  o.accel.scale /= 16384.0;
  o.accel.bias << 15, -85, 223;
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 0.005;
  o.quantize = true;
  const auto rec = sim::simulate_protocol(o);
  GyroCalibrationOptions go = fixed_model();
  go.output_units = GyroUnits::kDegPerSecond;
  const auto f = fit(rec.log, go);
  const Eigen::Matrix3d rel = f.gyro.model.matrix * 131.0 - truth_matrix();
  EXPECT_LT(rel.cwiseAbs().maxCoeff(), 2e-3) << f.gyro.model.matrix * 131.0;
  EXPECT_EQ(f.gyro.model.input_units, GyroUnits::kCounts);
}

// The closed-form start: an axis wired backwards (a raw axis of negative sign) and raw counts
// with no nominal scale. The scale-only start finds the signs and the scale the motions
// turn by; the fit then lands on the truth.
TEST(GyroCalibration, ScaleOnlyStartFindsSignsAndScaleInClosedForm) {
  auto o = protocol(100, 24);
  o.gyro.input_units = GyroUnits::kCounts;
  o.gyro.output_units = GyroUnits::kDegPerSecond;
  const Eigen::Vector3d signs(1, -1, -1);
  o.gyro.matrix = truth_matrix() * signs.asDiagonal() / 131.0;  // 131 LSB per deg/s
  o.gyro.bias << 310.2, -55.0, 12.5;
  o.gyro_noise_density = 0.005;
  const auto rec = sim::simulate_protocol(o);
  GyroCalibrationOptions go = fixed_model();
  go.output_units = GyroUnits::kDegPerSecond;
  const auto f = fit(rec.log, go);
  const Eigen::Matrix3d start = f.gyro.initial.matrix * 131.0;
  EXPECT_EQ(f.gyro.before_model, BeforeModel::kScaleOnly);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(start(k, k) > 0, signs[k] > 0) << "axis " << k;
    // The truth's scales differ by up to a few percent per axis; one scale fits them all.
    EXPECT_NEAR(std::abs(start(k, k)), 1.0, 0.05) << "axis " << k;
  }
  const Eigen::Matrix3d rel = f.gyro.model.matrix * 131.0 - truth_matrix() * signs.asDiagonal();
  EXPECT_LT(rel.cwiseAbs().maxCoeff(), 2e-3) << f.gyro.model.matrix * 131.0;
}

TEST(GyroCalibration, DegreesPerSecondInAndOut) {
  auto o = protocol(100, 24);
  o.gyro.input_units = GyroUnits::kDegPerSecond;
  o.gyro.output_units = GyroUnits::kDegPerSecond;
  o.gyro.bias << 1.2, -0.4, 0.6;
  const auto rec = sim::simulate_protocol(o);
  GyroCalibrationOptions go = fixed_model();
  go.input_units = GyroUnits::kDegPerSecond;
  go.output_units = GyroUnits::kDegPerSecond;
  const auto f = fit(rec.log, go);
  EXPECT_LT((f.gyro.model.matrix - truth_matrix()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(f.gyro.before_model, BeforeModel::kIdentity);
}

TEST(GyroCalibration, TimestampJitterDoesNotDegradeTheFitBeyondTheNoise) {
  auto o = protocol(200, 30);
  o.accel_noise_density = 100e-6;
  o.gyro_noise_density = 0.005 / kDegPerRad;
  const auto clean = fit(sim::simulate_protocol(o).log);
  o.timestamp_jitter = 0.10;  // ±5 % of a period
  const auto jittery = fit(sim::simulate_protocol(o).log);
  const double e0 = (clean.gyro.model.matrix - truth_matrix()).cwiseAbs().maxCoeff();
  const double e1 = (jittery.gyro.model.matrix - truth_matrix()).cwiseAbs().maxCoeff();
  EXPECT_LT(e1, 1e-3);
  EXPECT_LT(e1, 3 * e0 + 2e-4) << "clean " << e0 << ", jittery " << e1;
}

TEST(GyroCalibration, FittedBiasRecoversTheBias) {
  auto o = protocol(100, 24);
  o.gyro_noise_density = 0.005 / kDegPerRad;
  const auto rec = sim::simulate_protocol(o);
  GyroCalibrationOptions go = fixed_model();
  go.fit_bias = true;
  const auto f = fit(rec.log, go);
  EXPECT_LT((f.gyro.model.bias - o.gyro.bias).cwiseAbs().maxCoeff(), 2e-4);
}

TEST(GyroCalibration, RotationsAboutOneAxisAreWarnedAbout) {
  // Poses around a circle in the x-y plane of the world, so every motion turns about world z,
  // which in the body is always z: x and y are hardly excited.
  io::ImuLog log;
  const double rate = 100;
  double t = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1e-4);
  auto hold = [&](double s) {
    for (int k = 0; k < s * rate; ++k, t += 1 / rate) {
      log.t_s.push_back(t);
      log.accel_raw.push_back(q.conjugate() * Eigen::Vector3d(0, 0, 1));
      log.gyro_raw.push_back(sim::draw3(noise, rng));
    }
  };
  // Lay the sensor on its side (x up) so turning about z of the body sweeps gravity round.
  q = Eigen::Quaterniond(Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY()));
  hold(20);
  for (int i = 0; i < 12; ++i) {
    for (int k = 0; k < rate; ++k, t += 1 / rate) {
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 6 / rate, Eigen::Vector3d::UnitZ()));
      log.t_s.push_back(t);
      log.accel_raw.push_back(q.conjugate() * Eigen::Vector3d(0, 0, 1));
      log.gyro_raw.emplace_back(noise(rng), noise(rng), kPi / 6 + noise(rng));
    }
    hold(3);
  }
  log.rate_hz = rate;
  log.accel_units = AccelUnits::kG;
  log.gyro_units = GyroUnits::kRadPerSecond;
  // The accelerometer cannot be calibrated from one plane; give it the truth.
  AccelCalibration accel;
  detect::StaticDetector det(log, {});
  accel.still_start = det.still_start();
  accel.poses = detect::summarize_poses(log, det.intervals(accel.still_start, 6), 2.0);
  accel.fit.model = models::AccelModel{};
  ASSERT_GE(accel.poses.size(), 10u);
  GyroCalibrationOptions go = fixed_model();
  go.input_units = GyroUnits::kRadPerSecond;
  const auto g = calibrate_gyro(log, accel, go);
  bool warned_x = false, warned_y = false;
  for (const auto& w : messages(g.diagnostics, Severity::kWarning)) {
    warned_x |= w.find("about the x axis") != std::string::npos;
    warned_y |= w.find("about the y axis") != std::string::npos;
  }
  EXPECT_TRUE(warned_x && warned_y);
}

// A g-sensitivity like the one imu_tk's XSens gyro shows (up to 2.7e-4 rad/s per m/s², mostly
// across axes), read by a gyro with realistic noise.
Eigen::Matrix3d truth_g_sensitivity() {
  Eigen::Matrix3d G;
  G << 1.6e-5, 6.1e-5, 1.36e-4, -2.65e-4, 1.7e-5, 1.74e-4, -1.40e-4, -1.67e-4, 4.9e-5;
  return G;
}

sim::ProtocolOptions g_sensitive_protocol() {
  auto o = protocol(200, 30);
  o.accel_noise_density = 100e-6;
  o.gyro_noise_density = 0.005 / kDegPerRad;
  o.gyro.g_sensitivity = truth_g_sensitivity();
  return o;
}

TEST(GyroCalibration, GSensitiveModelRecoversGFromTheStillPoses) {
  const auto o = g_sensitive_protocol();
  const auto rec = sim::simulate_protocol(o);
  GyroCalibrationOptions go = fixed_model();
  go.g_sensitive = true;
  const auto f = fit(rec.log, go);
  // Each pose mean carries 0.005 deg/s/sqrt(Hz) over >= 3 s: 5e-5 rad/s; 30 poses with gravity
  // over +-9.8 m/s^2 pin H to about 5e-5 / (9.8 * sqrt(30 / 3)) = 1.6e-6 per element.
  const Eigen::Matrix3d err = f.gyro.model.g_sensitivity - truth_g_sensitivity();
  EXPECT_LT(err.cwiseAbs().maxCoeff(), 1e-5) << f.gyro.model.g_sensitivity;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_GT(f.gyro.g_sensitivity_sigma(r, c), 0.0);
      EXPECT_LT(std::abs(err(r, c)), 4 * f.gyro.g_sensitivity_sigma(r, c)) << r << "," << c;
    }
  expect_within_sigma(f.gyro, o.gyro.bias, truth_matrix(), 4.0);
  // The plain model on the same data: a warning naming the cure, and a worse prediction.
  const auto plain = calibrate_gyro(rec.log, f.accel, fixed_model());
  bool warned = false;
  for (const auto& w : messages(plain.diagnostics, Severity::kWarning))
    warned |= w.find("g-sensitive") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_LT(f.gyro.rms_after_deg, 0.5 * plain.rms_after_deg)
      << f.gyro.rms_after_deg << " vs " << plain.rms_after_deg;
  // The calibrated rate of the model takes G·a out: a still reading maps to zero rate.
  const auto& p = f.accel.poses[5];
  const Eigen::Vector3d a =
      f.accel.fit.model.apply(p.accel_mean_raw, kNoTemperature) * kStandardGravity;
  EXPECT_LT(f.gyro.model.apply(p.gyro_mean_raw, a, kNoTemperature).norm(), 2e-4);
}

TEST(GyroCalibration, NoGSensitivityIsNotInvented) {
  auto o = g_sensitive_protocol();
  o.gyro.g_sensitivity.setZero();
  const auto rec = sim::simulate_protocol(o);
  GyroCalibrationOptions go = fixed_model();
  go.g_sensitive = true;
  const auto f = fit(rec.log, go);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(std::abs(f.gyro.model.g_sensitivity(r, c)), 4 * f.gyro.g_sensitivity_sigma(r, c));
  const auto plain = calibrate_gyro(rec.log, f.accel, fixed_model());
  for (const auto& w : messages(plain.diagnostics, Severity::kWarning))
    EXPECT_EQ(w.find("g-sensitive"), std::string::npos) << w;
  ASSERT_TRUE(plain.pose_rates.has_value());
  EXPECT_LT(plain.pose_rates->f_statistic, 10.0);
}

TEST(GyroCalibration, GSensitiveModelNeedsGravityAlongEveryAxis) {
  const auto rec = sim::simulate_protocol(g_sensitive_protocol());
  auto accel = calibrate_accel(rec.log, {});
  // Tip every pose's gravity into the x-y plane: the z column of G is then free.
  for (auto& p : accel.poses) {
    Eigen::Vector3d a = accel.fit.model.apply(p.accel_mean_raw, kNoTemperature);
    a.z() = 0;
    p.accel_mean_raw = accel.fit.model.invert(a.normalized(), kNoTemperature);
  }
  GyroCalibrationOptions go = fixed_model();
  go.g_sensitive = true;
  EXPECT_THROW((void)calibrate_gyro(rec.log, accel, go), DataError);
}

TEST(GyroCalibrationFile, GSensitiveBlockRoundTripsAndIsStrict) {
  models::ImuCalibration f;
  models::GyroBlock b;
  b.model.matrix = truth_matrix();
  b.model.bias << 0.02, -0.013, 0.007;
  b.model.g_sensitivity = truth_g_sensitivity();
  b.g_sensitivity_sigma = truth_g_sensitivity().cwiseAbs() * 0.01;
  f.gyroscope = b;
  const std::string text = io::to_yaml(f);
  EXPECT_NE(text.find("model: g-sensitive"), std::string::npos) << text;
  const auto back = io::parse_calibration(text, "t.yaml");
  ASSERT_TRUE(back.gyroscope);
  EXPECT_LT((back.gyroscope->model.g_sensitivity - truth_g_sensitivity()).cwiseAbs().maxCoeff(),
            1e-15);
  // The model key and the matrix go together.
  std::string no_g = text;
  no_g.replace(no_g.find("model: g-sensitive"), 18, "model: matrix");
  EXPECT_THROW((void)io::parse_calibration(no_g, "t.yaml"), InputError);
  b.model.g_sensitivity.setZero();
  f.gyroscope = b;
  EXPECT_EQ(io::to_yaml(f).find("g_sensitivity"), std::string::npos);
}

TEST(GyroCalibration, TooFewMotionsIsAnError) {
  auto o = protocol(100, 24);
  const auto rec = sim::simulate_protocol(o);
  auto accel = calibrate_accel(rec.log, {});
  accel.poses.resize(4);
  EXPECT_THROW((void)calibrate_gyro(rec.log, accel, fixed_model()), DataError);
}

}  // namespace
}  // namespace plumb::calib

namespace plumb::calib {
namespace {

// --gyro-bias temperature: a gyro whose bias drifts 0.03 deg/s per K through a 12 K warm-up.
TEST(GyroBiasTemperature, TheDriftIsRecoveredAndTheMotionsPredictBetter) {
  sim::ProtocolOptions o;
  o.seed = 9;
  o.poses = 30;
  o.rate_hz = 200;
  o.still_start_s = 30;
  o.hold_s = 4;
  o.move_s = 2;
  o.shuffle_poses = true;
  o.accel.input_units = o.accel.output_units = AccelUnits::kG;
  test::add_seed_accel_errors(o.accel);
  o.gyro.input_units = o.gyro.output_units = GyroUnits::kRadPerSecond;
  o.gyro.matrix << 1.012, 0.004, -0.011, -0.006, 0.991, 0.008, 0.015, -0.003, 1.005;
  o.gyro.bias << 0.02, -0.013, 0.007;
  o.gyro.reference_temp_c = 30.0;
  o.gyro.bias_temp << 5e-4, -3e-4, 4e-4;  // rad/s per K
  o.accel_noise_density = 100e-6;
  o.gyro_noise_density = 0.005 / kDegPerRad;
  o.temp_start_c = 22.0;
  o.temp_end_c = 34.0;
  o.temp_tau_s = 60.0;
  const auto rec = sim::simulate_protocol(o);
  AccelCalibrationOptions ao;
  const auto acc = calibrate_accel(rec.log, ao);
  GyroCalibrationOptions plain = fixed_model();
  const auto still = calibrate_gyro(rec.log, acc, plain);
  GyroCalibrationOptions with_temp = fixed_model();
  with_temp.bias_temperature = true;
  const auto temp = calibrate_gyro(rec.log, acc, with_temp);
  ASSERT_TRUE(temp.model.temperature_compensated());
  const Eigen::Vector3d err = temp.model.bias_temp - o.gyro.bias_temp;
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(temp.bias_temp_sigma[k], 0);
    EXPECT_LT(std::abs(err[k]), 4 * temp.bias_temp_sigma[k] + 1e-6) << k << ": " << err[k];
  }
  // The bias at the reference temperature is the truth's there.
  const Eigen::Vector3d b_ref =
      o.gyro.bias + o.gyro.bias_temp * (temp.model.reference_temp_c - o.gyro.reference_temp_c);
  // It and the matrix within 4 of their reported sigma (odds of 6e-5 an entry, 12 entries).
  expect_within_sigma(temp, b_ref, o.gyro.matrix, 4.0);
  std::printf(
      "[ gyro temperature ] beta error (%.2g, %.2g, %.2g) rad/s/K, sigma (%.2g, %.2g, %.2g); "
      "RMS %.4f deg with, %.4f deg without\n",
      err[0], err[1], err[2], temp.bias_temp_sigma[0], temp.bias_temp_sigma[1],
      temp.bias_temp_sigma[2], temp.rms_after_deg, still.rms_after_deg);
  // The still-start bias is wrong by the drift; the motions say so.
  EXPECT_LT(temp.rms_after_deg, 0.5 * still.rms_after_deg)
      << "temperature " << temp.rms_after_deg << " still " << still.rms_after_deg;
  // The same predictions through the public function (the model alone, as compare uses it).
  const auto errors = gravity_prediction_errors_deg(
      rec.log, acc.poses,
      [&](const Eigen::Vector3d& r) { return acc.fit.model.apply(r, kNoTemperature); }, temp.model,
      accel_factor(AccelUnits::kG, AccelUnits::kMetersPerSecond2));
  double ss = 0;
  for (double e : errors) ss += e * e;
  EXPECT_LT(std::sqrt(ss / static_cast<double>(errors.size())), 2 * temp.rms_after_deg + 0.05);
}

TEST(GyroBiasTemperature, NeedsATemperatureThatChanges) {
  sim::ProtocolOptions o;
  o.poses = 20;
  o.accel.input_units = o.accel.output_units = AccelUnits::kG;
  test::add_seed_accel_errors(o.accel);
  o.gyro.input_units = o.gyro.output_units = GyroUnits::kRadPerSecond;
  o.temp_start_c = o.temp_end_c = 25.0;
  const auto rec = sim::simulate_protocol(o);
  const auto acc = calibrate_accel(rec.log, AccelCalibrationOptions{});
  GyroCalibrationOptions g = fixed_model();
  g.bias_temperature = true;
  try {
    (void)calibrate_gyro(rec.log, acc, g);
    FAIL() << "a constant temperature accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("needs 1 K or more"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace plumb::calib

namespace plumb::calib {
namespace {

// The reported 1-sigma of the gyroscope's 9 matrix entries and 3 biases, over 50
// seeded recordings: the fraction of errors within 2 sigma must be a normal error's (0.90-0.99).
TEST(GyroUncertainty, TwoSigmaCoverageOverFiftySimulations) {
  int within_m = 0, total_m = 0, within_b = 0, total_b = 0;
  double z2 = 0;
  for (std::uint64_t seed = 200; seed < 250; ++seed) {
    auto o = test::physical_protocol(100.0, 20, seed);
    o.shuffle_poses = true;
    o.accel_noise_density = 100e-6;
    o.gyro_noise_density = 2e-3;  // rad/s/sqrt(Hz)
    const auto rec = sim::simulate_protocol(o);
    const auto acc = calibrate_accel(rec.log, AccelCalibrationOptions{});
    const auto g = calibrate_gyro(rec.log, acc, fixed_model());
    const models::GyroModel::Params err = g.model.params() - o.gyro.params();
    for (int k = 0; k < 12; ++k) {
      const double z = err[k] / g.sigma[k];
      (k < 3 ? within_b : within_m) += std::abs(z) < 2;
      (k < 3 ? total_b : total_m) += 1;
      if (k >= 3) z2 += z * z;
    }
  }
  const double fm = static_cast<double>(within_m) / total_m;
  const double fb = static_cast<double>(within_b) / total_b;
  std::printf(
      "[ coverage ] gyro M: %d of %d within 2 sigma (%.3f), RMS error/sigma %.2f; bias: %d of %d "
      "(%.3f)\n",
      within_m, total_m, fm, std::sqrt(z2 / total_m), within_b, total_b, fb);
  EXPECT_GE(fm, 0.90);
  EXPECT_LE(fm, 0.99);
  EXPECT_GE(fb, 0.90);
  EXPECT_LE(fb, 0.99);
}

}  // namespace
}  // namespace plumb::calib

namespace plumb::calib {
namespace {

// A temperature accelerometer model moves the gravity directions with the temperature (0.5
// mg/K over a 12 K warm-up is 0.3 deg): the gyro fit must take them at the poses' own
// temperatures. Evaluated at the reference temperature instead, the motions' RMS error was
// 0.11 deg on this recording; at their own, it is the noise's 0.02.
TEST(GyroCalibration, GravityFollowsATemperatureAccelerometerModel) {
  auto o = test::physical_protocol(100.0, 30, 3);
  o.shuffle_poses = true;
  o.accel.kind = models::AccelModelKind::kTemperature;
  o.accel.reference_temp_c = 30.0;
  o.accel.bias_temp << 0.5e-3, -0.4e-3, 0.6e-3;  // g/K
  o.accel.scale_temp << 2e-4, -1.5e-4, 1e-4;
  o.temp_start_c = 22.0;
  o.temp_end_c = 34.0;
  o.accel_noise_density = 150e-6;
  o.gyro_noise_density = 0.005 / kDegPerRad;
  const auto rec = sim::simulate_protocol(o);
  AccelCalibrationOptions ao;
  ao.fit.model = models::AccelModelKind::kTemperature;
  const auto acc = calibrate_accel(rec.log, ao);
  ASSERT_EQ(acc.fit.model.kind, models::AccelModelKind::kTemperature);
  const auto g = calibrate_gyro(rec.log, acc, fixed_model());
  EXPECT_LT(g.rms_after_deg, 0.05);
  // The same through the public function with the temperature-aware frame.
  const auto& am = acc.fit.model;
  const auto errors = gravity_prediction_errors_deg(
      rec.log, acc.poses,
      AccelToFrameAt([&am](const Eigen::Vector3d& raw, double t) { return am.apply(raw, t); }),
      g.model);
  double ss = 0;
  for (double e : errors) ss += e * e;
  EXPECT_LT(std::sqrt(ss / static_cast<double>(errors.size())), 0.06);
}

}  // namespace
}  // namespace plumb::calib

namespace plumb::calib {
namespace {

// The gyroscope's extended terms: the reported 1-sigma of G (--gyro-model
// g-sensitive) and of the bias's temperature slope beta (--gyro-bias temperature), over 50
// seeded recordings each: the fraction of errors within 2 sigma must be a normal error's.
sim::ProtocolOptions coverage_protocol(std::uint64_t seed) {
  auto o = test::physical_protocol(100.0, 20, seed);
  o.shuffle_poses = true;
  o.accel_noise_density = 100e-6;
  o.gyro_noise_density = 2e-3;  // rad/s/sqrt(Hz)
  return o;
}

TEST(GyroUncertainty, TwoSigmaCoverageOfG) {
  int within = 0, total = 0;
  for (std::uint64_t seed = 300; seed < 350; ++seed) {
    auto o = coverage_protocol(seed);
    o.gyro.g_sensitivity = truth_g_sensitivity();
    const auto rec = sim::simulate_protocol(o);
    GyroCalibrationOptions go = fixed_model();
    go.g_sensitive = true;
    const auto f = fit(rec.log, go);
    const Eigen::Matrix3d err = f.gyro.model.g_sensitivity - truth_g_sensitivity();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c, ++total)
        within += std::abs(err(r, c)) < 2 * f.gyro.g_sensitivity_sigma(r, c);
  }
  const double fraction = static_cast<double>(within) / total;
  std::printf("[ coverage ] gyro G: %d of %d within 2 sigma (%.3f)\n", within, total, fraction);
  EXPECT_GE(fraction, 0.90);
  EXPECT_LE(fraction, 0.99);
}

TEST(GyroUncertainty, TwoSigmaCoverageOfTheTemperatureSlope) {
  int within = 0, total = 0;
  for (std::uint64_t seed = 300; seed < 350; ++seed) {
    auto o = coverage_protocol(seed);
    o.gyro.reference_temp_c = 30.0;
    o.gyro.bias_temp << 5e-4, -3e-4, 4e-4;  // rad/s per K
    o.temp_start_c = 22.0;
    o.temp_end_c = 34.0;
    o.temp_tau_s = 60.0;
    const auto rec = sim::simulate_protocol(o);
    GyroCalibrationOptions go = fixed_model();
    go.bias_temperature = true;
    const auto f = fit(rec.log, go);
    const Eigen::Vector3d err = f.gyro.model.bias_temp - o.gyro.bias_temp;
    for (int k = 0; k < 3; ++k, ++total) within += std::abs(err[k]) < 2 * f.gyro.bias_temp_sigma[k];
  }
  const double fraction = static_cast<double>(within) / total;
  std::printf("[ coverage ] gyro beta: %d of %d within 2 sigma (%.3f)\n", within, total, fraction);
  EXPECT_GE(fraction, 0.90);
  EXPECT_LE(fraction, 0.99);
}

}  // namespace
}  // namespace plumb::calib
