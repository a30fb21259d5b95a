#include "plumb/calib/accel_calibrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "plumb/core/error.hpp"
#include "plumb/core/rotation.hpp"
#include "plumb/core/units.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "support/test_support.hpp"

namespace plumb::calib {
namespace {

using models::AccelModel;

AccelModel truth_counts() {
  AccelModel m;
  m.input_units = AccelUnits::kCounts;
  m.output_units = AccelUnits::kG;
  m.scale = Eigen::Vector3d(1.0064, 0.9969, 0.9937) / 16384.0;
  m.bias << 15, -85, 223;
  m.nonorthogonality << -0.0156, 0.0531, 0.0034;
  return m;
}

sim::ProtocolOptions protocol(double noise, std::uint64_t seed = 3) {
  sim::ProtocolOptions o;
  o.seed = seed;
  o.poses = 24;
  o.rate_hz = 100;
  o.still_start_s = 20;
  o.hold_s = 4;
  o.move_s = 2;
  o.accel = truth_counts();
  o.gyro.input_units = GyroUnits::kRadPerSecond;
  o.gyro.output_units = GyroUnits::kRadPerSecond;
  o.accel_noise_density = noise;
  o.gyro_noise_density = noise > 0 ? 1e-4 : 0.0;
  return o;
}

AccelCalibrationOptions options_g() {
  AccelCalibrationOptions o;
  o.input_units = AccelUnits::kCounts;
  o.output_units = AccelUnits::kG;
  return o;
}

TEST(AccelNormResidual, AnalyticJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> nd;
  for (int trial = 0; trial < 200; ++trial) {
    AccelModel::Params p;
    p << 100 * nd(rng), 100 * nd(rng), 100 * nd(rng), 1e-4 * (1 + 0.1 * nd(rng)),
        1e-4 * (1 + 0.1 * nd(rng)), 1e-4 * (1 + 0.1 * nd(rng)), 0.05 * nd(rng), 0.05 * nd(rng),
        0.05 * nd(rng);
    Eigen::Vector3d a;  // drawn in order: constructor arguments are not (g++ and clang differ)
    for (int k = 0; k < 3; ++k) a[k] = 1e4 * nd(rng);
    Eigen::Matrix<double, 1, 9> J;
    accel_norm_residual(p, a, 1.0, &J);
    for (int k = 0; k < 9; ++k) {
      const double h = 1e-6 * std::max(1e-4, std::abs(p[k]));
      AccelModel::Params pp = p, pm = p;
      pp[k] += h;
      pm[k] -= h;
      const double num =
          (accel_norm_residual(pp, a, 1.0, nullptr) - accel_norm_residual(pm, a, 1.0, nullptr)) /
          (2 * h);
      // 1e-5: the central difference's own rounding reaches 1e-6 on some draws.
      ASSERT_NEAR(J[k], num, 1e-5 * std::max(1.0, std::abs(num)))
          << "trial " << trial << " parameter " << k;
    }
  }
}

TEST(AccelCalibration, NoiselessSimulationRecoversAllNineParameters) {
  const auto rec = sim::simulate_protocol(protocol(0.0));
  const auto cal = calibrate_accel(rec.log, options_g());
  const AccelModel truth = truth_counts();
  const AccelModel& m = cal.fit.model;
  EXPECT_EQ(cal.poses.size(), 24u);
  // Bias compared in output units (counts × scale), scale relatively, angles absolutely.
  EXPECT_TRUE(
      test::near_vec(truth.bias.cwiseProduct(truth.scale), m.bias.cwiseProduct(truth.scale), 1e-9));
  EXPECT_TRUE(test::near_vec(Eigen::Vector3d::Ones(), m.scale.cwiseQuotient(truth.scale), 1e-9));
  EXPECT_TRUE(test::near_vec(truth.nonorthogonality, m.nonorthogonality, 1e-9));
  EXPECT_LT(cal.fit.rmse_after, 1e-12);
}

// The bound the noise implies: white noise of density σ_c gives per-sample σ = σ_c·√rate on
// each axis; the norm of a pose mean over n samples then has σ/√n. The Cramér–Rao bound of
// the 9 parameters is (Jᵀ·W·J)⁻¹ with J the residual Jacobian at the truth over the true pose
// readings, W = diag(n_i/σ²). Each parameter's error must be within 4 of its bound's sigmas.
TEST(AccelCalibration, NoisyErrorsWithinFourSigmaOfTheNoiseBound) {
  const double density = 150e-6;  // g/√Hz
  int within = 0, total = 0;
  for (std::uint64_t seed : {11u, 12u, 13u, 14u, 15u}) {
    const auto o = protocol(density, seed);
    const auto rec = sim::simulate_protocol(o);
    const auto cal = calibrate_accel(rec.log, options_g());
    ASSERT_EQ(cal.poses.size(), 24u) << "seed " << seed;
    const AccelModel truth = truth_counts();
    const double sigma = density * std::sqrt(o.rate_hz);
    Eigen::MatrixXd J(cal.poses.size(), 9);
    for (std::size_t i = 0; i < cal.poses.size(); ++i) {
      const Eigen::Vector3d ideal = truth.invert(
          truth.apply(cal.poses[i].accel_mean_raw, kNoTemperature).normalized(), kNoTemperature);
      Eigen::Matrix<double, 1, 9> row;
      accel_norm_residual(truth.params(), ideal, 1.0, &row);
      J.row(static_cast<Eigen::Index>(i)) = row * std::sqrt(double(cal.poses[i].samples())) / sigma;
    }
    const Eigen::MatrixXd cov = (J.transpose() * J).inverse();
    const AccelModel::Params err = cal.fit.model.params() - truth.params();
    for (int k = 0; k < 9; ++k) {
      const double bound = std::sqrt(cov(k, k));
      EXPECT_LT(std::abs(err[k]), 4 * bound) << "seed " << seed << " parameter " << k;
      // The reported uncertainty agrees with the bound (same information, estimated noise).
      EXPECT_NEAR(cal.fit.sigma[k], bound, 0.6 * bound) << "seed " << seed << " parameter " << k;
      within += std::abs(err[k]) < 2 * bound;
      ++total;
    }
  }
  // Over 45 errors, about 95 % fall inside 2 sigma; fewer than 80 % would mean a biased fit.
  EXPECT_GE(within, total * 8 / 10);
}

TEST(AccelCalibration, PhysicalUnitsInAndOut) {
  auto o = protocol(0.0);
  o.accel.input_units = AccelUnits::kMetersPerSecond2;
  o.accel.output_units = AccelUnits::kMetersPerSecond2;
  o.accel.scale << 1.0064, 0.9969, 0.9937;
  o.accel.bias << 0.0088, -0.051, 0.133;
  o.gravity = kStandardGravity;
  const auto rec = sim::simulate_protocol(o);
  AccelCalibrationOptions opt;  // units detected from the still start
  const auto cal = calibrate_accel(rec.log, opt);
  EXPECT_EQ(cal.fit.model.input_units, AccelUnits::kMetersPerSecond2);
  EXPECT_EQ(cal.fit.model.output_units, AccelUnits::kMetersPerSecond2);
  EXPECT_DOUBLE_EQ(cal.fit.gravity, kStandardGravity);
  EXPECT_TRUE(test::near_vec(o.accel.params(), cal.fit.model.params(), 1e-8));
  EXPECT_EQ(cal.fit.before_model, BeforeModel::kIdentity);
}

TEST(AccelCalibration, TooFewPosesIsAnErrorThatSaysWhatToDo) {
  auto o = protocol(100e-6);
  o.poses = 7;
  const auto rec = sim::simulate_protocol(o);
  try {
    (void)calibrate_accel(rec.log, options_g());
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("only 7 static poses found; need at least 9"),
              std::string::npos)
        << e.what();
  }
}

TEST(AccelCalibration, PosesInOnePlaneDoNotPinTheModel) {
  // Every pose has z horizontal: z's bias and scale cannot be told apart.
  std::vector<detect::StillPose> poses;
  const AccelModel truth = truth_counts();
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * kPi * i / 16;
    detect::StillPose p;
    p.accel_mean_raw = truth.invert(Eigen::Vector3d(std::cos(a), std::sin(a), 0.0), kNoTemperature);
    p.accel_cov_raw = Eigen::Matrix3d::Identity() * 4.0;
    p.sample_count = 300;
    poses.push_back(p);
  }
  AccelFitOptions fo;
  fo.input_units = AccelUnits::kCounts;
  try {
    (void)fit_accel(poses, fo);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("z near +g"), std::string::npos) << msg;
    EXPECT_NE(msg.find("z near -g"), std::string::npos) << msg;
  }
}

// A still start of 1.5 s and holds of 1.5 s (what people record without a protocol): no 5 s
// still start, so the still level comes from the log's quietest windows; every pose is found
// and the parameters land within 4 of the fit's own sigmas (the noise bound, checked above).
TEST(AccelCalibration, ShortHoldsCalibrateFromTheQuietestWindows) {
  auto o = protocol(150e-6, 5);
  o.still_start_s = 1.5;
  o.hold_s = 1.5;
  const auto rec = sim::simulate_protocol(o);
  const auto cal = calibrate_accel(rec.log, options_g());
  EXPECT_EQ(cal.still_start.rule, detect::StillRule::kQuietestWindows);
  EXPECT_GE(cal.poses.size(), 23u);
  const AccelModel::Params err = cal.fit.model.params() - truth_counts().params();
  for (int k = 0; k < 9; ++k) {
    EXPECT_GT(cal.fit.sigma[k], 0.0);
    EXPECT_LT(std::abs(err[k]), 4 * cal.fit.sigma[k]) << "parameter " << k;
  }
  bool said = false;
  for (const auto& n : messages(cal.diagnostics, Severity::kNote))
    said |= n.find("quietest") != std::string::npos;
  EXPECT_TRUE(said);
}

// A hand tumble that never stops: the body turns at 15-25 deg/s about an axis that wanders,
// read through the counts model with white noise. Accelerometer only, as hobby tumble logs are.
io::ImuLog slow_tumble(double seconds, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 150e-6 * std::sqrt(100.0));
  const AccelModel truth = truth_counts();
  io::ImuLog log;
  log.source = "tumble.csv";
  log.rate_hz = 100.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  for (int i = 0; i < static_cast<int>(seconds * 100); ++i) {
    const double t = i / 100.0;
    const Eigen::Vector3d axis =
        Eigen::Vector3d(std::sin(0.13 * t), std::cos(0.07 * t), std::sin(0.05 * t + 1))
            .normalized();
    const double rate = (20.0 + 5.0 * std::sin(0.3 * t)) * kPi / 180.0;
    R = R * exp_so3(axis * rate / 100.0);
    const Eigen::Vector3d f = R.transpose() * Eigen::Vector3d(0, 0, 1);
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    log.t_s.push_back(t);
    log.accel_raw.push_back(truth.invert(f + n, kNoTemperature));
  }
  return log;
}

// The quietest stretches of a slow tumble are turning: a mean shorter than its samples.
// Refused, never calibrated.
TEST(AccelCalibration, ASlowTumbleIsNotTakenForStillPoses) {
  const io::ImuLog log = slow_tumble(120.0, 6);
  auto opt = options_g();
  opt.data = AccelData::kPoses;
  try {
    const auto cal = calibrate_accel(log, opt);
    FAIL() << "expected DataError; found " << cal.poses.size() << " poses";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("moving"), std::string::npos) << e.what();
  }
  // auto calibrates from the tumble's quasi-static samples instead, saying so.
  opt.data = AccelData::kAuto;
  const auto cal = calibrate_accel(log, opt);
  EXPECT_EQ(cal.data, AccelData::kTumble) << describe(cal.data_choice, "g");
}

// A sensor that needs no calibration: identity truth, only noise. The fit on the training
// poses always reads lower than raw, but the held-out poses read worse: refused, not written.
TEST(AccelCalibration, NotBetterThanRawIsRefused) {
  auto o = protocol(300e-6, 7);
  o.accel = AccelModel{};
  o.accel.input_units = AccelUnits::kG;
  o.accel.output_units = AccelUnits::kG;
  o.poses = 12;
  const auto rec = sim::simulate_protocol(o);
  AccelCalibrationOptions opt;
  opt.threshold_factor = 6.0;
  opt.data = AccelData::kPoses;
  try {
    const auto cal = calibrate_accel(rec.log, opt);
    FAIL() << "expected DataError; RMSE raw " << cal.fit.rmse_before << ", held-out "
           << cal.fit.rmse_held_out;
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("not be better than the raw readings"), std::string::npos)
        << e.what();
  }
}

TEST(AccelCalibration, ThresholdSweepPicksAUsableFactorAndReportsIt) {
  const auto rec = sim::simulate_protocol(protocol(150e-6));
  const auto cal = calibrate_accel(rec.log, options_g());
  ASSERT_EQ(cal.sweep.size(), AccelCalibrationOptions{}.sweep_factors.size());
  EXPECT_TRUE(cal.threshold_auto);
  bool found = false;
  for (const auto& t : cal.sweep) {
    if (t.factor == cal.threshold_factor) {
      found = true;
      for (const auto& u : cal.sweep)
        if (u.failure.empty()) EXPECT_LE(t.sigma_hat, u.sigma_hat);
    }
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace plumb::calib
