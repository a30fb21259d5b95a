// Every analytic Jacobian of the tracking filter against central differences: the three
// measurement models and the transition (orientation error against the gyroscope bias and
// against itself, over one RK4 step and over a block of them).

#include "plumb/track/filter_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "plumb/core/rotation.hpp"
#include "plumb/sim/random.hpp"
#include "support/test_support.hpp"

namespace plumb::track {
namespace {

NominalState random_state(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> nd;
  NominalState x;
  x.q_w_b = Eigen::Quaterniond(sim::draw4(nd, rng).normalized());
  x.gyro_bias = 0.01 * sim::draw3(nd, rng);
  x.accel_bias = 0.1 * sim::draw3(nd, rng);
  x.mag_offset = 0.05 * sim::draw3(nd, rng);
  x.field_norm = 0.5 + 0.1 * std::abs(nd(rng));
  x.field_dip_rad = 1.0 + 0.2 * nd(rng);
  return x;
}

template <typename F>
Eigen::Matrix<double, 3, kStateSize> numeric(const NominalState& x, F&& f) {
  Eigen::Matrix<double, 3, kStateSize> J;
  const double eps = 1e-6;
  for (int i = 0; i < kStateSize; ++i) {
    StateVector d = StateVector::Zero();
    d[i] = eps;
    J.col(i) = (f(inject(x, d)) - f(inject(x, -d))) / (2 * eps);
  }
  return J;
}

Eigen::VectorXd flat(const Eigen::MatrixXd& m) {
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

TEST(TrackFilterModel, MeasurementJacobiansMatchCentralDifferences) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const NominalState x = random_state(seed);
    Eigen::Matrix<double, 3, kStateSize> H;
    predict_accel(x, 9.81, &H);
    EXPECT_TRUE(test::near_vec(
        flat(numeric(x, [](const NominalState& y) { return predict_accel(y, 9.81); })), flat(H),
        1e-7));
    predict_mag(x, &H);
    EXPECT_TRUE(test::near_vec(
        flat(numeric(x, [](const NominalState& y) { return predict_mag(y); })), flat(H), 1e-8));
    predict_zero_rate(x, &H);
    EXPECT_TRUE(
        test::near_vec(flat(numeric(x, [](const NominalState& y) { return predict_zero_rate(y); })),
                       flat(H), 1e-9));
  }
}

// Rates of a smooth rotation, sampled at 200 Hz.
Eigen::Vector3d rate_at(double t) {
  return {1.2 * std::sin(2.0 * t), -0.7 + 0.5 * std::cos(3.0 * t), 0.9 * std::sin(1.3 * t + 0.4)};
}

// The nominal orientation after `steps` RK4 steps from q0 with the bias b removed.
Eigen::Quaterniond propagate(const Eigen::Quaterniond& q0, const Eigen::Vector3d& b, int steps,
                             double h) {
  Eigen::Quaterniond q = q0;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Vector3d w0 = rate_at(k * h) - b, w1 = rate_at((k + 1) * h) - b;
    q = rk4_step(q, w0, 0.5 * (w0 + w1), w1, h);
  }
  return q;
}

TEST(TrackFilterModel, TransitionJacobiansMatchCentralDifferences) {
  const double h = 0.005;
  const Eigen::Vector3d b(0.01, -0.02, 0.005);
  for (int steps : {1, 10, 40}) {
    const Eigen::Quaterniond q0 = random_state(static_cast<std::uint64_t>(steps)).q_w_b;
    // Analytic: the block's sum, as the filter accumulates it.
    Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
    Eigen::Quaterniond q = q0;
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector3d w0 = rate_at(k * h) - b, w1 = rate_at((k + 1) * h) - b;
      const Eigen::Vector3d wm = 0.5 * (w0 + w1);
      q = rk4_step(q, w0, wm, w1, h);
      F += theta_gyro_bias_jacobian(q, wm, h);
    }
    const Eigen::Quaterniond q_end = propagate(q0, b, steps, h);
    // Numeric: the left error δθ = Log(q(b + ε)·q(b)⁻¹) per unit bias error.
    Eigen::Matrix3d Fn, Ftheta;
    const double eps = 1e-6;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = eps * Eigen::Vector3d::Unit(i);
      Fn.col(i) = (log_so3(propagate(q0, b + e, steps, h) * q_end.conjugate()) -
                   log_so3(propagate(q0, b - e, steps, h) * q_end.conjugate())) /
                  (2 * eps);
      const Eigen::Quaterniond qp = exp_so3_quaternion(e) * q0, qm = exp_so3_quaternion(-e) * q0;
      Ftheta.col(i) = (log_so3(propagate(qp, b, steps, h) * q_end.conjugate()) -
                       log_so3(propagate(qm, b, steps, h) * q_end.conjugate())) /
                      (2 * eps);
    }
    // The analytic form takes the step's mean rate; RK4's start/mid/end rates differ from it
    // by O(h²·|ω̇|) per step.
    EXPECT_TRUE(test::near_vec(flat(Fn), flat(F), 2e-6 * steps)) << steps << " steps";
    EXPECT_TRUE(test::near_vec(flat(Eigen::Matrix3d::Identity()), flat(Ftheta), 1e-8));
  }
}

TEST(TrackFilterModel, Rk4StepMatchesTheExponentialAtConstantRate) {
  const Eigen::Vector3d w(0.3, -1.1, 0.6);
  const Eigen::Quaterniond q0 = random_state(7).q_w_b;
  const Eigen::Quaterniond q = rk4_step(q0, w, w, w, 0.01);
  const Eigen::Quaterniond want = q0 * exp_so3_quaternion(w * 0.01);
  EXPECT_LT(q.angularDistance(want), 1e-10);
}

}  // namespace
}  // namespace plumb::track
