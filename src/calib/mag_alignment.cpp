// The rotation between the magnetometer and accelerometer frames, from the constancy of the
// dip angle over pairs of directions (align_mag_to_accel), and its Jacobians.

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "calib/ceres_support.hpp"
#include "calib/mag_detail.hpp"
#include "plumb/calib/ellipsoid_fit.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace {

using detail::amplification;
using detail::DipResidual;
using detail::make_loss;
using detail::robust_sigma;
using detail::set_alignment_sigmas;
using detail::solver_options;
using detail::sym_basis;
using Options = MagCalibrationOptions;

}  // namespace

namespace {

// The alignment's sample pairs: the gravity direction ĝ (down, accelerometer frame) and the
// field direction m̂ (magnetometer frame) of each, and what a rotation R does to them.
struct DipPairs {
  const std::vector<Eigen::Vector3d>& down_a;
  const std::vector<Eigen::Vector3d>& field_m;
  std::size_t n;

  // The mean of ĝᵀ·R·m̂: the sine of the dip under R.
  double mean_dot(const Eigen::Matrix3d& R) const {
    double m = 0;
    for (std::size_t i = 0; i < n; ++i) m += down_a[i].dot(R * field_m[i]);
    return m / static_cast<double>(n);
  }
  // The sum of squares of ĝᵀ·R·m̂ about its mean.
  double cost(const Eigen::Matrix3d& R) const {
    const double m = mean_dot(R);
    double c = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = down_a[i].dot(R * field_m[i]) - m;
      c += d * d;
    }
    return c;
  }
  // The standard deviation of the per-sample dip under R [deg].
  double spread(const Eigen::Matrix3d& R) const {
    double m = 0, m2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = std::asin(std::clamp(down_a[i].dot(R * field_m[i]), -1.0, 1.0)) * kDegPerRad;
      m += d;
      m2 += d * d;
    }
    m /= static_cast<double>(n);
    return std::sqrt(std::max(0.0, m2 / static_cast<double>(n) - m * m));
  }
};

// The linear solution of ĝᵀ·M·m̂ − s = 0 over the 9 entries of M and s, projected onto SO(3).
Eigen::Matrix3d linear_rotation(const DipPairs& pairs) {
  Eigen::Matrix<double, 10, 10> N = Eigen::Matrix<double, 10, 10>::Zero();
  for (std::size_t i = 0; i < pairs.n; ++i) {
    Eigen::Matrix<double, 10, 1> row;
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) row[j + 3 * k] = pairs.down_a[i][j] * pairs.field_m[i][k];
    row[9] = -1.0;
    N.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  N = N.selfadjointView<Eigen::Lower>();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 10, 10>> es(N);
  const Eigen::Matrix<double, 10, 1> x = es.eigenvectors().col(0);
  Eigen::Matrix3d M;
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) M(j, k) = x[j + 3 * k];
  if (M.determinant() < 0) M = -M;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = -1;
    R = svd.matrixU() * D * svd.matrixV().transpose();
  }
  return R;
}

// Candidates: the 24 axis permutations with signs that are rotations (boards mount their
// chips in any of these), and the linear solution of ĝᵀ·M·m̂ − s = 0 over the 9 entries of
// M and s, projected onto SO(3).
std::vector<Eigen::Matrix3d> rotation_candidates(const DipPairs& pairs) {
  std::vector<Eigen::Matrix3d> candidates;
  const std::array<std::array<int, 3>, 6> perms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (const auto& p : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d R = Eigen::Matrix3d::Zero();
      for (int k = 0; k < 3; ++k) R(k, p[static_cast<std::size_t>(k)]) = (signs >> k) & 1 ? -1 : 1;
      if (R.determinant() > 0) candidates.push_back(R);
    }
  const Eigen::Matrix3d R = linear_rotation(pairs);
  if (R.allFinite()) candidates.push_back(R);
  return candidates;
}

// One candidate refined by the robust fit of the pairs' dot products.
struct RefinedRotation {
  double robust_cost;       // the robust spread of the residuals
  std::array<double, 4> q;  // the rotation (x, y, z, w), not normalised
  double sdot;              // the sine of the dip
  bool converged;
};

// Refines the rotation R0 as the magnetometer fit does its ellipsoid: robust loss, the
// threshold rescaled up to three times.
RefinedRotation refine_rotation(const DipPairs& pairs, const Eigen::Matrix3d& R0,
                                const Options& options, const ceres::Solver::Options& so) {
  const std::size_t n = pairs.n;
  const auto& down_a = pairs.down_a;
  const auto& field_m = pairs.field_m;
  const Eigen::Quaterniond q0(R0);
  std::array<double, 4> q = {q0.x(), q0.y(), q0.z(), q0.w()};
  double sdot = pairs.mean_dot(R0);
  std::vector<double> res(n);
  auto residuals_now = [&] {
    const Eigen::Quaterniond Q(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix3d R = Q.normalized().toRotationMatrix();
    for (std::size_t i = 0; i < n; ++i) res[i] = down_a[i].dot(R * field_m[i]) - sdot;
  };
  residuals_now();
  double delta =
      std::max(options.align_robust_sigmas * robust_sigma(res), options.min_robust_threshold);
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::LossFunctionWrapper loss(make_loss(options.loss, delta), ceres::TAKE_OWNERSHIP);
  for (std::size_t i = 0; i < n; ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DipResidual, 1, 4, 1>(
                                 new DipResidual{down_a[i], field_m[i]}),
                             &loss, q.data(), &sdot);
  problem.SetManifold(q.data(), new ceres::EigenQuaternionManifold);
  ceres::Solver::Summary cs;
  for (int pass = 0; pass < 3; ++pass) {
    ceres::Solve(so, &problem, &cs);
    residuals_now();
    const double next =
        std::max(options.align_robust_sigmas * robust_sigma(res), options.min_robust_threshold);
    if (options.loss == Options::Loss::kNone || std::abs(next - delta) < 0.05 * delta) break;
    delta = next;
    loss.Reset(make_loss(options.loss, delta), ceres::TAKE_OWNERSHIP);
  }
  // Candidates compare by the robust spread of their residuals (spikes do not count).
  return {robust_sigma(res), q, sdot, cs.termination_type == ceres::CONVERGENCE};
}

// Excitation and uncertainty: the rotation is pinned only when the gravity directions vary
// enough. Jacobian in (rotation increment δθ, s), R(δθ) = Exp(δθ)·R_a_m. Refuses a rotation
// the pairs do not pin; sets out.covariance (from the inliers' scatter) and the sigmas.
void set_alignment_uncertainty(const DipPairs& pairs, double best_s, const Options& options,
                               MagAlignment& out) {
  const std::size_t n = pairs.n;
  Eigen::MatrixXd J(static_cast<Eigen::Index>(n), 4);
  std::vector<double> res(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d v = out.R_a_m * pairs.field_m[i];
    J.row(static_cast<Eigen::Index>(i)) << v.cross(pairs.down_a[i]).transpose(), -1.0;
    res[i] = pairs.down_a[i].dot(v) - best_s;
  }
  Eigen::MatrixXd info_inv;
  const double amp = amplification(J, &info_inv);
  if (amp > options.max_amplification)
    throw DataError(fmt::format(
        "the {} sample pairs do not pin the magnetometer-to-accelerometer rotation down (noise "
        "amplified {:.3g}x); the gravity direction must vary: tilt the sensor through all "
        "directions",
        n, amp));
  const double delta =
      std::max(options.align_robust_sigmas * robust_sigma(res), options.min_robust_threshold);
  double ssr = 0;
  std::size_t inliers = 0;
  for (double x : res)
    if (std::abs(x) <= delta) {
      ssr += x * x;
      ++inliers;
    }
  if (inliers > 4) out.covariance = ssr / static_cast<double>(inliers - 4) * info_inv;
  set_alignment_sigmas(out);
}

}  // namespace

MagAlignment align_mag_to_accel(const std::vector<Eigen::Vector3d>& down_a,
                                const std::vector<Eigen::Vector3d>& field_m,
                                const Options& options) {
  require_valid(options, "magnetometer options");
  PLUMB_ENSURE(down_a.size() == field_m.size(), "alignment: unequal numbers of vectors");
  const std::size_t n = down_a.size();
  if (n < options.min_align_samples)
    throw DataError(fmt::format(
        "only {} magnetometer samples have a usable accelerometer sample for the alignment; need "
        "at least {}",
        n, options.min_align_samples));
  const DipPairs pairs{down_a, field_m, n};

  const std::vector<Eigen::Matrix3d> candidates = rotation_candidates(pairs);
  std::vector<std::pair<double, std::size_t>> ranked;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    ranked.emplace_back(pairs.cost(candidates[c]), c);
  std::sort(ranked.begin(), ranked.end());

  // Refine the three best candidates; keep the lowest robust cost.
  MagAlignment out;
  double best_cost = HUGE_VAL;
  Eigen::Quaterniond best_q = Eigen::Quaterniond::Identity();
  double best_s = 0;
  const ceres::Solver::Options so = solver_options(options.max_iterations);
  for (std::size_t c = 0; c < std::min<std::size_t>(3, ranked.size()); ++c) {
    const RefinedRotation f = refine_rotation(pairs, candidates[ranked[c].second], options, so);
    if (c == 0 || f.robust_cost < best_cost) {
      best_cost = f.robust_cost;
      best_q = Eigen::Quaterniond(f.q[3], f.q[0], f.q[1], f.q[2]).normalized();
      best_s = f.sdot;
      out.converged = f.converged;
    }
  }
  out.R_a_m = best_q.toRotationMatrix();
  out.samples = n;
  out.dip_deg = std::asin(std::clamp(best_s, -1.0, 1.0)) * kDegPerRad;
  out.dip_spread_deg = pairs.spread(out.R_a_m);
  out.dip_spread_before_deg = pairs.spread(Eigen::Matrix3d::Identity());
  set_alignment_uncertainty(pairs, best_s, options, out);
  return out;
}

DipResidualJacobian dip_residual_jacobian(const Eigen::Vector3d& down_a,
                                          const Eigen::Matrix3d& R_a_m,
                                          const models::MagModel& unaligned,
                                          const Eigen::Vector3d& mag_raw) {
  const Eigen::Matrix3d& A = unaligned.matrix;
  const Eigen::Vector3d d = mag_raw - unaligned.offset;
  const Eigen::Vector3d u = A * d;
  const double un = u.norm();
  PLUMB_ENSURE(un > 0, "dip_residual_jacobian: a reading at the offset has no direction");
  const Eigen::Vector3d f = u / un;
  DipResidualJacobian j;
  j.rotation_dip << (R_a_m * f).cross(down_a).transpose(), -1.0;
  // d f̂ = (I − f̂ f̂ᵀ)/|u| · du, du = −A·dh + dA·d.
  const Eigen::RowVector3d w =
      down_a.transpose() * R_a_m * (Eigen::Matrix3d::Identity() - f * f.transpose()) / un;
  j.mag.head<3>() = -w * A;
  for (int k = 0; k < 6; ++k) j.mag[3 + k] = w * sym_basis(k) * d;
  return j;
}

Eigen::Matrix<double, 9, 9> aligned_matrix_jacobian(const Eigen::Matrix3d& R_a_m,
                                                    const Eigen::Matrix3d& A) {
  const Eigen::Matrix3d B = R_a_m * A;
  Eigen::Matrix<double, 9, 9> G;
  for (int k = 0; k < 6; ++k) {
    const Eigen::Matrix3d dB = R_a_m * sym_basis(k);
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) G(3 * i + c, k) = dB(i, c);
  }
  // (δθ × B)(i, c) = e_iᵀ·(δθ × b_c) = δθ · (b_c × e_i).
  for (int i = 0; i < 3; ++i)
    for (int c = 0; c < 3; ++c)
      G.block<1, 3>(3 * i + c, 6) = B.col(c).cross(Eigen::Vector3d::Unit(i)).transpose();
  return G;
}

}  // namespace plumb::calib
