#include "plumb/calib/motion_integration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace plumb::calib {
namespace {

// A smooth body rate [rad/s] turning about every axis, with its axis changing (coning).
Eigen::Vector3d rate_at(double t) {
  return {1.5 * std::sin(2.0 * t), 0.8 * std::cos(3.0 * t), 1.2 * std::sin(1.3 * t + 0.4)};
}

// The reference: RK4 on dq/dt = ½·q ⊗ (0, ω(t)) with the exact rate, 200 substeps per sample.
Eigen::Quaterniond reference_rotation(double duration_s) {
  const int n = static_cast<int>(std::lround(duration_s * 20000));
  const double h = duration_s / n;
  auto qdot = [](const Eigen::Quaterniond& q, const Eigen::Vector3d& w) {
    const Eigen::Quaterniond p = q * Eigen::Quaterniond(0, w[0], w[1], w[2]);
    return Eigen::Vector4d(0.5 * p.coeffs());
  };
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (int k = 0; k < n; ++k) {
    const double t = k * h;
    const Eigen::Vector4d k1 = qdot(q, rate_at(t));
    const Eigen::Vector4d k2 =
        qdot(Eigen::Quaterniond(Eigen::Vector4d(q.coeffs() + 0.5 * h * k1)), rate_at(t + h / 2));
    const Eigen::Vector4d k3 =
        qdot(Eigen::Quaterniond(Eigen::Vector4d(q.coeffs() + 0.5 * h * k2)), rate_at(t + h / 2));
    const Eigen::Vector4d k4 =
        qdot(Eigen::Quaterniond(Eigen::Vector4d(q.coeffs() + h * k3)), rate_at(t + h));
    q.coeffs() += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    q.normalize();
  }
  return q;
}

// Raw samples at `rate_hz` over [0, duration] and one sample beyond each end (the cubics'
// neighbours, as a motion inside a log has) of a gyro reading raw = M⁻¹·ω + b.
struct Samples {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> w;
};
Samples sample(double rate_hz, double duration_s, const Eigen::Matrix3d& M,
               const Eigen::Vector3d& b) {
  Samples s;
  const Eigen::Matrix3d Minv = M.inverse();
  const int n = static_cast<int>(std::lround(duration_s * rate_hz));
  for (int k = -1; k <= n + 1; ++k) {
    s.t.push_back(k / rate_hz);
    s.w.push_back(Minv * rate_at(k / rate_hz) + b);
  }
  return s;
}

double error_rad(double rate_hz, double duration_s) {
  const Samples s =
      sample(rate_hz, duration_s, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  const auto m = motion_rates(s.t, s.w, 1, s.t.size() - 2);
  return integrate_motion(m, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())
      .angularDistance(reference_rotation(duration_s));
}

TEST(MotionIntegration, FourthOrderAgainstAFineReference) {
  // 3 s of 1-2 rad/s about a turning axis. At 100 and 200 Hz a step spans two sample intervals;
  // at 30 and 60 Hz one. The end rotation within 5e-8 rad at 100 Hz, and the error falls about
  // 16-fold per halving of the step (fourth order), not 4-fold, either way.
  const double e100 = error_rad(100, 3.0), e200 = error_rad(200, 3.0);
  const double e30 = error_rad(30, 3.0), e60 = error_rad(60, 3.0);
  EXPECT_LT(e100, 5e-8);
  EXPECT_GT(e100 / e200, 12.0) << e100 << " " << e200;
  EXPECT_GT(e30 / e60, 12.0) << e30 << " " << e60;
  std::printf(
      "end-rotation error: %.3g rad at 30 Hz, %.3g at 60 Hz, %.3g at 100 Hz, %.3g at 200 Hz\n", e30,
      e60, e100, e200);
}

TEST(MotionIntegration, ConstantRateIsExact) {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> w;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.01 * k);
    w.emplace_back(0.0, 0.0, M_PI / 2);  // 90 deg in 1 s about z
  }
  const auto q = integrate_motion(motion_rates(t, w, 0, 100), Eigen::Matrix3d::Identity(),
                                  Eigen::Vector3d::Zero());
  EXPECT_LT(
      q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()))),
      1e-14);
}

// The rotation's derivatives in M and b against central differences of Log(q₀⁻¹·q(θ + ε)),
// at a general M (scales, cross terms) and bias in raw counts, with uneven timestamps.
TEST(MotionIntegration, JacobianMatchesFiniteDifferences) {
  Eigen::Matrix3d M;
  M << 2.1e-4, 3.0e-6, -2.0e-6, 1.0e-6, 2.0e-4, 5.0e-6, -4.0e-6, 2.0e-6, 2.05e-4;
  const Eigen::Vector3d b(320.0, -150.0, 75.0);
  Samples s = sample(100, 2.0, M, b);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-1e-3, 1e-3);
  for (std::size_t k = 1; k + 1 < s.t.size(); ++k) s.t[k] += jitter(rng);
  const auto m = motion_rates(s.t, s.w, 0, s.t.size() - 1);
  const MotionRotation at = integrate_motion_with_jacobian(m, M, b);
  EXPECT_LT(at.q.angularDistance(integrate_motion(m, M, b)), 1e-15);
  // The derivative along one direction is the Jacobian applied to it.
  Eigen::Matrix3d dM;
  dM << 1.0, 0.2, -0.1, 0.3, -0.8, 0.4, 0.05, -0.2, 1.2;
  const MotionTurn along = integrate_motion_along(m, M, b, dM);
  const Eigen::Vector3d expect =
      at.d_M * Eigen::Map<const Eigen::Matrix<double, 9, 1>>(
                   Eigen::Matrix<double, 3, 3, Eigen::RowMajor>(dM).data());
  EXPECT_LT(along.q.angularDistance(at.q), 1e-15);
  EXPECT_LT((along.turn - expect).norm(), 1e-12 * expect.norm());
  auto turn = [&](const Eigen::Matrix3d& Mp, const Eigen::Vector3d& bp) {
    const Eigen::AngleAxisd d(at.q.conjugate() * integrate_motion(m, Mp, bp));
    return Eigen::Vector3d(d.angle() * d.axis());
  };
  for (int p = 0; p < 12; ++p) {
    Eigen::Matrix3d Mp = M, Mm = M;
    Eigen::Vector3d bp = b, bm = b;
    double eps;
    if (p < 9) {
      eps = 1e-9;
      Mp(p / 3, p % 3) += eps;
      Mm(p / 3, p % 3) -= eps;
    } else {
      eps = 1e-3;
      bp[p - 9] += eps;
      bm[p - 9] -= eps;
    }
    const Eigen::Vector3d fd = (turn(Mp, bp) - turn(Mm, bm)) / (2 * eps);
    const Eigen::Vector3d an =
        p < 9 ? Eigen::Vector3d(at.d_M.col(p)) : Eigen::Vector3d(at.d_b.col(p - 9));
    EXPECT_LT((fd - an).norm(), 1e-6 * an.norm() + 1e-9)
        << "parameter " << p << "\nfd " << fd.transpose() << "\nan " << an.transpose();
  }
}

// The gyroscope fit's residual g_to − Rᵀ·g_from and its Jacobians against central differences.
TEST(MotionIntegration, GravityResidualJacobianMatchesFiniteDifferences) {
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> M;
  M << 2.1e-4, 3.0e-6, -2.0e-6, 1.0e-6, 2.0e-4, 5.0e-6, -4.0e-6, 2.0e-6, 2.05e-4;
  const Eigen::Vector3d b(320.0, -150.0, 75.0);
  const Samples s = sample(100, 1.5, M, b);
  const auto m = motion_rates(s.t, s.w, 1, s.t.size() - 2);
  const Eigen::Vector3d g_from = Eigen::Vector3d(0.2, -0.3, 0.93).normalized();
  const Eigen::Vector3d g_to = Eigen::Vector3d(-0.5, 0.1, 0.86).normalized();
  Eigen::Matrix<double, 12, 1> theta;
  theta.head<9>() = Eigen::Map<const Eigen::Matrix<double, 9, 1>>(M.data());
  theta.tail<3>() = b;
  double r[3], J_M[27], J_b[9];
  gravity_residual(m, theta.data(), theta.data() + 9, g_from, g_to, r, J_M, J_b);
  double r_only[3];
  gravity_residual(m, theta.data(), theta.data() + 9, g_from, g_to, r_only);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(r[i], r_only[i]);
  for (int p = 0; p < 12; ++p) {
    const double eps = p < 9 ? 1e-9 : 1e-3;
    Eigen::Matrix<double, 12, 1> up = theta, down = theta;
    up[p] += eps;
    down[p] -= eps;
    Eigen::Vector3d ru, rd;
    gravity_residual(m, up.data(), up.data() + 9, g_from, g_to, ru.data());
    gravity_residual(m, down.data(), down.data() + 9, g_from, g_to, rd.data());
    const Eigen::Vector3d fd = (ru - rd) / (2 * eps);
    Eigen::Vector3d an;
    for (int i = 0; i < 3; ++i) an[i] = p < 9 ? J_M[9 * i + p] : J_b[3 * i + p - 9];
    EXPECT_LT((fd - an).norm(), 1e-6 * an.norm() + 1e-9) << "parameter " << p;
  }
}

}  // namespace
}  // namespace plumb::calib
