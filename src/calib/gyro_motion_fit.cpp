#include "calib/gyro_motion_fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "calib/ceres_support.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib::detail {
namespace {

// The motion cost in M (9, row-major) and b (3).
class MotionCost final : public ceres::SizedCostFunction<3, 9, 3> {
 public:
  MotionCost(MotionResidual3 eval, MotionJacobian* cache) : eval_(eval), cache_(cache) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    // An evaluation of both blocks is kept; one at the kept point is read.
    if (J && J[0] && J[1] && !cache_->at(p[0], p[1])) cache_->evaluate(eval_, p[0], p[1]);
    if (!cache_->at(p[0], p[1])) {
      eval_(p[0], p[1], r, J ? J[0] : nullptr, J ? J[1] : nullptr);
      return true;
    }
    std::copy(cache_->r, cache_->r + 3, r);
    if (J && J[0]) std::copy(cache_->J_M, cache_->J_M + 27, J[0]);
    if (J && J[1]) std::copy(cache_->J_b, cache_->J_b + 9, J[1]);
    return true;
  }

 private:
  MotionResidual3 eval_;
  MotionJacobian* cache_;  // this motion's; each residual block has its own
};

// The motion cost with the bias held: M's 9 derivatives only (its own evaluations leave the
// cache alone: they lack the bias's columns).
class MotionCostFixedBias final : public ceres::SizedCostFunction<3, 9> {
 public:
  MotionCostFixedBias(MotionResidual3 eval, const Eigen::Vector3d& b, const MotionJacobian* cache)
      : eval_(eval), b_(b), cache_(cache) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    if (cache_->at(p[0], b_.data())) {
      std::copy(cache_->r, cache_->r + 3, r);
      if (J && J[0]) std::copy(cache_->J_M, cache_->J_M + 27, J[0]);
      return true;
    }
    eval_(p[0], b_.data(), r, J ? J[0] : nullptr, nullptr);
    return true;
  }

 private:
  MotionResidual3 eval_;
  Eigen::Vector3d b_;  // raw units
  const MotionJacobian* cache_;
};

}  // namespace

// Solves from the current M and b; adds the iterations and sets the 1-sigma in `out`.
void MotionFit::solve(GyroCalibration& out) {
  ceres::Problem problem;
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    const MotionResidual3 eval{&m.data, m.g_from, m.g_to};
    if (options.fit_bias)
      problem.AddResidualBlock(new MotionCost(eval, &m.jacobian), nullptr, M.data(), b.data());
    else
      problem.AddResidualBlock(new MotionCostFixedBias(eval, b, &m.jacobian), nullptr, M.data());
  }
  // Each residual integrates a whole motion: `threads` share them. A relative cost change of
  // 1e-10 leaves the parameters within about 1e-4 of their sigma of the minimum (1e-14 took a
  // third more iterations for nothing a figure shows).
  const ceres::Solver::Options so =
      lm_options(options.max_iterations, {1e-10, 1e-10, 1e-10}, ceres::DENSE_QR, threads);
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  converged = summary.termination_type == ceres::CONVERGENCE;
  solver_message = summary.message;
  out.iterations += static_cast<int>(summary.iterations.size());
  set_sigma(out);
}

// Gauss–Newton covariance, scaled by the residual variance. Each motion's residual is
// the difference of two unit vectors, nearly perpendicular to gravity: two degrees of
// freedom of its three. A bias held at the still start's mean carries its own error into
// M: (JᵀJ)⁻¹Jᵀ·J_b·Σ_b·J_bᵀ·J(JᵀJ)⁻¹ is added (checked by GyroUncertainty.*).
void MotionFit::set_sigma(GyroCalibration& out) {
  // The Jacobian with the bias free, at (M, b): a fit with the bias free has just evaluated
  // it there; one that held it evaluates it now.
  std::vector<const Motion*> used;
  for (const auto& m : motions)
    if (m.info.used) used.push_back(&m);
  const auto rows = static_cast<Eigen::Index>(3 * used.size());
  Eigen::MatrixXd J_all(rows, 12);
  residuals.resize(rows);
  double cost = 0;
  for (std::size_t k = 0; k < used.size(); ++k) {
    const Motion& m = *used[k];
    if (!m.jacobian.at(M.data(), b.data()))
      m.jacobian.evaluate({&m.data, m.g_from, m.g_to}, M.data(), b.data());
    const auto row = static_cast<Eigen::Index>(3 * k);
    J_all.block<3, 9>(row, 0) =
        Eigen::Map<const Eigen::Matrix<double, 3, 9, Eigen::RowMajor>>(m.jacobian.J_M);
    J_all.block<3, 3>(row, 9) =
        Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(m.jacobian.J_b);
    residuals.segment<3>(row) = Eigen::Map<const Eigen::Vector3d>(m.jacobian.r);
    cost += 0.5 * residuals.segment<3>(row).squaredNorm();
  }
  jacobian = J_all;
  const Eigen::MatrixXd J = options.fit_bias ? J_all : Eigen::MatrixXd(J_all.leftCols(9));
  const Eigen::MatrixXd J_b = J_all.rightCols(3);
  const double dof = 2.0 * static_cast<double>(J_all.rows() / 3) - static_cast<double>(J.cols());
  out.sigma.setZero();
  out.matrix_covariance.setZero();
  out.sigma.head<3>() = bias_sigma;
  if (dof > 0) {
    const double s2 = 2 * cost / dof;
    const Eigen::MatrixXd info = J.transpose() * J;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(info);
    if (lu.isInvertible()) {
      const Eigen::MatrixXd info_inv = lu.inverse();
      Eigen::MatrixXd cov = info_inv * s2;
      if (!options.fit_bias) {
        const Eigen::MatrixXd A = info_inv * J.transpose() * J_b;
        cov += A * bias_sigma.cwiseAbs2().asDiagonal() * A.transpose();
      }
      for (int k = 0; k < 9; ++k) out.sigma[3 + k] = std::sqrt(std::max(0.0, cov(k, k))) * unit;
      out.matrix_covariance = cov.topLeftCorner(9, 9) * (unit * unit);
      if (options.fit_bias)
        for (int k = 0; k < 3; ++k) out.sigma[k] = std::sqrt(std::max(0.0, cov(9 + k, 9 + k)));
    }
  }
}

std::size_t drop_outlying_motions(std::vector<Motion>& motions, const Eigen::VectorXd& residuals,
                                  const GyroCalibrationOptions& options, Diagnostics& diagnostics) {
  // Each used motion's error from its residual at the fit, g_to − p for unit g_to and p:
  // |r| = 2·sin(θ/2), so no motion is integrated again.
  std::vector<double> errs;
  for (Eigen::Index row = 0; row + 3 <= residuals.size(); row += 3)
    errs.push_back(2.0 * std::asin(std::min(1.0, 0.5 * residuals.segment<3>(row).norm())) *
                   kDegPerRad);
  const double limit = std::max(2.0, options.outlier_factor * median(errs));
  std::size_t k = 0, dropped = 0;
  for (auto& m : motions) {
    if (!m.info.used) continue;
    if (errs[k++] > limit && used_count(motions) > 6) {
      m.info.used = false;
      m.info.left_out = MotionLeftOut::kOutlier;
      m.info.left_out_figure = errs[k - 1];
      m.info.outlier_limit_deg = limit;
      diagnostics.push_back(left_out_warning(m.info));
      ++dropped;
    }
  }
  return dropped;
}

// The fit without motion j is one Gauss–Newton step from the full fit θ:
// Δ_j = (JᵀJ − J_jᵀJ_j)⁻¹·J_jᵀ·r_j (the full fit's gradient is zero, so leaving j out leaves
// −J_jᵀ·r_j), and motion j is then integrated under θ + Δ_j; or, with exact_refits, a
// Levenberg–Marquardt refit from θ (docs/gyro_model_choice.md).
std::vector<double> held_out_errors(const std::vector<Motion>& motions, const MotionFit& fit,
                                    const ModelOf& model_of) {
  const bool fb = fit.options.fit_bias;
  std::vector<double> out(motions.size(), std::numeric_limits<double>::quiet_NaN());
  if (fit.options.choice.exact_refits) {
    std::vector<Motion> loo = motions;
    for (std::size_t j = 0; j < loo.size(); ++j) {
      if (!loo[j].info.used) continue;
      loo[j].info.used = false;
      MotionFit refit(loo, fit.options, fit.bias_sigma, fit.unit, fit.M, fit.b, fit.threads);
      GyroCalibration scratch;
      refit.solve(scratch);
      loo[j].info.used = true;
      out[j] = predict_error_deg(motions[j], model_of(refit.M, refit.b));
    }
    return out;
  }
  // The Jacobian and residuals set_sigma took at the fit, 3 rows per used motion in order.
  const int np = fb ? 12 : 9;
  const Eigen::MatrixXd J_all = fit.jacobian.leftCols(np);
  const Eigen::MatrixXd A = J_all.transpose() * J_all;
  Eigen::Index row = 0;
  for (std::size_t j = 0; j < motions.size(); ++j) {
    if (!motions[j].info.used) continue;
    const Eigen::MatrixXd J = J_all.middleRows(row, 3);
    const Eigen::Vector3d r = fit.residuals.segment<3>(row);
    row += 3;
    const Eigen::VectorXd step = (A - J.transpose() * J).ldlt().solve(J.transpose() * r);
    const Matrix9 M = fit.M + step.head<9>();
    const Eigen::Vector3d b = fb ? Eigen::Vector3d(fit.b + step.tail<3>()) : fit.b;
    out[j] = predict_error_deg(motions[j], model_of(M, b));
  }
  return out;
}

}  // namespace plumb::calib::detail
