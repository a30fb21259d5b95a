// The tracking filter against simulated truth: hand motion between still poses, white noise
// and bias random walk at the filter's own figures, and calibration biases off by a draw from
// the filter's prior. Checks coverage (truth within 2 sigma), orientation, observability, the
// temperature line and the updated calibration.

#include "plumb/track/tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>

#include "plumb/core/error.hpp"
#include "plumb/core/rotation.hpp"
#include "plumb/sim/protocol_simulator.hpp"
#include "plumb/sim/random.hpp"
#include "support/test_support.hpp"
#include "track_truth.hpp"

namespace plumb::track {
namespace {

using test::TruthRun;

const TruthRun& standard_run() {
  static const TruthRun run = [] {
    test::TruthSetup s;
    s.seed = 11;
    return test::run_truth(s);
  }();
  return run;
}

// Pooled over 20 seeds with the truth's accelerometer bias drawn from the sigma the calibration
// reports (the filter's prior then): a consistent filter has 95.4 % of its errors within 2
// sigma. One seed is not enough: the errors are correlated over the run, so one component of a
// consistent filter can sit beyond 2 sigma for most of it (seed 11's accelerometer x at 2.6).
TEST(Tracker, BiasesWithinTwoSigmaAfterConvergence) {
  std::size_t in[6] = {}, n = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    test::TruthSetup s;
    s.seed = seed;
    s.calibration_accel_bias_sigma = 0.01;
    const TruthRun r = test::run_truth(s);
    for (const auto& c : r.checks) {
      if (c.t_s < r.converged_s) continue;
      ++n;
      for (int i = 0; i < 6; ++i)
        if (std::abs(c.error[3 + i]) <= 2.0 * std::sqrt(c.P(3 + i, 3 + i))) ++in[i];
    }
  }
  ASSERT_GT(n, 2000u);
  for (int i = 0; i < 6; ++i)
    EXPECT_GE(static_cast<double>(in[i]) / n, 0.9) << "bias component " << i;
}

// The tilt error against the filter's own tilt sigma (sqrt of its x-y covariance's trace):
// a consistent filter's RMS error is its RMS sigma (ratio 1; 1.5 allows for the checks'
// correlation), and an error beyond 4 sigma of a 2-dof normal has odds of 3e-4 a check.
TEST(Tracker, OrientationFollowsTheTruthWithinItsSigma) {
  const TruthRun& r = standard_run();
  double err2 = 0.0, var = 0.0, worst = 0.0;
  std::size_t n = 0;
  for (const auto& c : r.checks) {
    if (c.t_s < r.converged_s) continue;
    const double tilt2 = c.error[0] * c.error[0] + c.error[1] * c.error[1];
    const double sigma2 = c.P(0, 0) + c.P(1, 1);
    err2 += tilt2;
    var += sigma2;
    worst = std::max(worst, std::sqrt(tilt2 / sigma2));
    ++n;
  }
  ASSERT_GT(n, 100u);
  std::printf("tilt: RMS error %.4f deg, RMS sigma %.4f deg, worst %.2f sigma\n",
              std::sqrt(err2 / n) * kDegPerRad, std::sqrt(var / n) * kDegPerRad, worst);
  EXPECT_LT(std::sqrt(err2 / var), 1.5);
  EXPECT_LT(worst, 4.0);
}

TEST(Tracker, TrackedBiasErrorIsSmallAgainstThePrior) {
  const TruthRun& r = standard_run();
  const auto& c = r.checks.back();
  // Within 3 of the filter's own sigma at the end, and that sigma far below the prior's.
  const TrackOptions prior;
  for (int i = 0; i < 3; ++i) {
    const double sg = std::sqrt(c.P(3 + i, 3 + i)), sa = std::sqrt(c.P(6 + i, 6 + i));
    EXPECT_LT(std::abs(c.error[3 + i]), 3.0 * sg) << "gyro " << i;
    EXPECT_LT(std::abs(c.error[6 + i]), 3.0 * sa) << "accel " << i;
    EXPECT_LT(sg, prior.gyro_bias_sigma / 20) << "gyro " << i;
    EXPECT_LT(sa, prior.accel_bias_sigma / 10) << "accel " << i;
  }
  EXPECT_EQ(r.result.observed_ever, kObservedGyro | kObservedAccel);
}

// A sensor that never turns: the accelerometer bias across gravity is tied to the tilt and
// stays at its prior; along gravity it is seen. With zero-rate updates every gyro component
// is seen; without them the component along gravity is not.
TEST(Tracker, StillSensorShowsWhatIsUnobservable) {
  test::TruthSetup s;
  s.poses = 1;
  s.still_start_s = 120.0;
  s.seed = 5;
  const TruthRun r = test::run_truth(s);
  const TrackState& f = r.result.final_state;
  const Eigen::Vector3d up = f.q_w_b.conjugate() * Eigen::Vector3d::UnitZ();  // body frame
  const Eigen::Matrix3d Pa = r.final_P.block<3, 3>(kAccelBias, kAccelBias);
  const double prior2 = s.options.accel_bias_sigma * s.options.accel_bias_sigma;
  EXPECT_LT(std::sqrt(up.dot(Pa * up)), 0.02 * s.options.accel_bias_sigma);
  // Across gravity: any direction perpendicular to up.
  const Eigen::Vector3d across = up.unitOrthogonal();
  EXPECT_GT(across.dot(Pa * across), 0.8 * prior2);
  for (int i = 0; i < 3; ++i) EXPECT_LT(f.gyro_bias_sigma[i], 1e-3);

  test::TruthSetup s2 = s;
  s2.options.still_hold_s = 1e9;  // no zero-rate updates
  const TruthRun r2 = test::run_truth(s2);
  const Eigen::Matrix3d Pg = r2.final_P.block<3, 3>(kGyroBias, kGyroBias);
  const double gprior2 = s.options.gyro_bias_sigma * s.options.gyro_bias_sigma;
  // Along gravity the sigma stays near the prior (the first blocks' tilt uncertainty lets a
  // little through), across it falls by two orders.
  EXPECT_GT(up.dot(Pg * up), 0.2 * gprior2);
  EXPECT_LT(std::sqrt(across.dot(Pg * across)), 0.05 * s.options.gyro_bias_sigma);
}

TEST(Tracker, LearnsTheGyroBiasTemperatureLine) {
  test::TruthSetup s;
  s.seed = 3;
  s.poses = 16;
  s.still_start_s = 60.0;
  s.temp_start_c = 20.0;
  s.temp_tau_s = 150.0;  // a warm-up over minutes, spanning the poses
  s.gyro_bias_temp = Eigen::Vector3d(4e-4, -3e-4, 2e-4);  // [rad/s/K]
  s.options.gyro_random_walk = 2e-4;                      // room for the warm-up's drift
  s.sim_gyro_walk = 2e-5;  // the sensor's own walk, well below the drift
  const TruthRun r = test::run_truth(s);
  ASSERT_TRUE(r.result.gyro_temperature);
  const TemperatureLine& l = *r.result.gyro_temperature;
  EXPECT_GT(l.temp_span_c, 9.0);
  for (int i = 0; i < 3; ++i) {
    // Within 3 of the line's own sigma, and that sigma small enough to tell the slope.
    EXPECT_GT(l.slope_sigma[i], 0.0);
    EXPECT_NEAR(l.slope[i], s.gyro_bias_temp[i], 3.0 * l.slope_sigma[i]) << "axis " << i;
    EXPECT_LT(l.slope_sigma[i], 0.25 * std::abs(s.gyro_bias_temp[i])) << "axis " << i;
  }
  // The updated calibration takes the line: raw-side bias_temp and the bias at its reference.
  const models::ImuCalibration u = updated_calibration(r.calibration, r.result);
  const auto& g = u.gyroscope->model;
  EXPECT_TRUE(test::near_vec(s.gyro_bias_temp, g.bias_temp, 8e-5));
  const Eigen::Vector3d truth_at_ref =
      r.truth_gyro_bias + s.gyro_bias_temp * (g.reference_temp_c - 35.0);
  EXPECT_TRUE(test::near_vec(truth_at_ref, g.bias, 1e-3));
}

TEST(Tracker, UpdatedCalibrationCarriesTheFinalBiases) {
  const TruthRun& r = standard_run();
  const models::ImuCalibration u = updated_calibration(r.calibration, r.result);
  // Identity models in rad/s and g: the raw-side bias is the calibrated-side one.
  const Eigen::Vector3d bg = u.gyroscope->model.bias, sg = u.gyroscope->sigma->head<3>();
  const Eigen::Vector3d ba = u.accelerometer->model.bias, sa = u.accelerometer->sigma->head<3>();
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(std::abs(bg[i] - r.final_truth[3 + i]), 3.0 * sg[i] + 1e-6);
    EXPECT_LT(std::abs(ba[i] * kStandardGravity - r.final_truth[6 + i]),
              3.0 * sa[i] * kStandardGravity + 1e-6);
  }
}

// A calibration that reports its accelerometer bias's 1-sigma sets the filter's prior: that
// sigma carried to the calibrated side through T·S, in m/s². Without one, or told not to use
// it, the option's.
TEST(Tracker, AccelBiasPriorIsTheCalibrationsOwnSigma) {
  models::ImuCalibration c = test::identity_calibration();
  auto& m = c.accelerometer->model;
  m.scale = Eigen::Vector3d(1.0, 2.0, 0.5);
  m.nonorthogonality = Eigen::Vector3d(0.01, 0.0, 0.0);  // t_yx
  models::AccelModel::Params sigma = models::AccelModel::Params::Zero();
  sigma.head<3>() = Eigen::Vector3d(1e-3, 2e-3, 4e-3);  // [g], raw side
  auto prior_of = [](const models::ImuCalibration& cal, const TrackOptions& o = {}) {
    Tracker t(cal, o);
    t.add(0.0, Eigen::Vector3d(0, 0, 2), Eigen::Vector3d::Zero(), kNoTemperature);
    return Eigen::Vector3d(
        t.covariance().block<3, 3>(kAccelBias, kAccelBias).diagonal().cwiseSqrt());
  };
  const Eigen::Vector3d without = prior_of(c);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(without[i], TrackOptions{}.accel_bias_sigma);
  c.accelerometer->sigma = sigma;
  const Eigen::Vector3d with = prior_of(c);
  const double g0 = kStandardGravity;
  EXPECT_NEAR(with[0], 1e-3 * g0, 1e-12);
  EXPECT_NEAR(with[1], std::hypot(0.01 * 1e-3, 2.0 * 2e-3) * g0, 1e-12);
  EXPECT_NEAR(with[2], 0.5 * 4e-3 * g0, 1e-12);
  TrackOptions own;
  own.accel_bias_prior_from_calibration = false;
  EXPECT_DOUBLE_EQ(prior_of(c, own)[2], own.accel_bias_sigma);
  // A sigma of zero (a file that could not say) is no prior: the option's again.
  sigma[1] = 0.0;
  c.accelerometer->sigma = sigma;
  EXPECT_DOUBLE_EQ(prior_of(c)[1], TrackOptions{}.accel_bias_sigma);
}

TEST(Tracker, RefusesBadInputAndOptions) {
  TrackOptions o;
  o.block_s = -1;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  const models::ImuCalibration c = test::identity_calibration();
  EXPECT_THROW(Tracker(c, o), InputError);
  models::ImuCalibration no_gyro = c;
  no_gyro.gyroscope.reset();
  EXPECT_THROW(Tracker(no_gyro, TrackOptions{}), InputError);
  Tracker t(c, TrackOptions{});
  t.add(1.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), kNoTemperature);
  EXPECT_THROW(t.add(1.0, Eigen::Vector3d(0, 0, 1), Eigen::Vector3d::Zero(), kNoTemperature),
               InputError);
}

}  // namespace
}  // namespace plumb::track
