#include "plumb/calib/accel_fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "calib/accel_fit_detail.hpp"
#include "calib/ceres_support.hpp"
#include "plumb/calib/ellipsoid_fit.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/linalg.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace {

using Params = models::AccelModel::Params;
using Row9 = Eigen::Matrix<double, 1, 9>;

constexpr const char* kParamNames[9] = {"b_x", "b_y",  "b_z",  "s_x", "s_y",
                                        "s_z", "t_yx", "t_zx", "t_zy"};

// One pose's weighted residual with the analytic Jacobian (checked against central
// differences in tests/calib/accel_calibrator_test.cpp).
class PoseNormCost final : public ceres::SizedCostFunction<1, 9> {
 public:
  PoseNormCost(Eigen::Vector3d mean, double gravity, double inv_sigma)
      : mean_(std::move(mean)), gravity_(gravity), inv_sigma_(inv_sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Params> p(parameters[0]);
    Row9 J;
    const double r = accel_norm_residual(p, mean_, gravity_, jacobians ? &J : nullptr);
    residuals[0] = r * inv_sigma_;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Row9> out(jacobians[0]);
      out = J * inv_sigma_;
    }
    return std::isfinite(r);
  }

 private:
  Eigen::Vector3d mean_;
  double gravity_;
  double inv_sigma_;
};

// A model whose K = T·S maps the ellipsoid onto the sphere of radius g.
std::optional<models::AccelModel> model_from_ellipsoid(const Ellipsoid& e, double g, AccelUnits in,
                                                       AccelUnits out) {
  const Eigen::Matrix3d K = lower_triangular_root(e.shape) * g;
  if (!K.allFinite() || !(K.diagonal().minCoeff() > 0)) return std::nullopt;
  models::AccelModel m;
  m.bias = e.center;
  m.scale = K.diagonal();
  const Eigen::Matrix3d T = K * m.scale.cwiseInverse().asDiagonal();
  m.nonorthogonality << T(1, 0), T(2, 0), T(2, 1);
  m.input_units = in;
  m.output_units = out;
  return m;
}

std::string axis_dir(int axis, int sign) {
  return fmt::format("{} near {}g", "xyz"[axis], sign > 0 ? "+" : "-");
}

}  // namespace

std::string_view accel_param_name(int k) { return k >= 0 && k < 9 ? kParamNames[k] : "?"; }

double AccelFitOptions::gravity_or_default() const {
  if (gravity > 0) return gravity;
  return output_units == AccelUnits::kMetersPerSecond2 ? kStandardGravity : 1.0;
}

bool AccelFitOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (output_units == AccelUnits::kCounts) return bad("output units must be g or m/s^2");
  if (gravity < 0) return bad("gravity must be positive");
  if (min_poses < 9) return bad("min_poses must be at least 9 (9 parameters)");
  if (!(max_amplification > warn_amplification)) return bad("max_amplification must exceed warn");
  return true;
}

double accel_norm_residual(const Params& p, const Eigen::Vector3d& a_raw, double gravity,
                           Row9* jacobian) {
  // u = a − b, v = S·u, w = T·v, r = |w| − g.
  const Eigen::Vector3d u = a_raw - p.segment<3>(0);
  const Eigen::Vector3d v = p.segment<3>(3).cwiseProduct(u);
  const Eigen::Vector3d w(v[0], p[6] * v[0] + v[1], p[7] * v[0] + p[8] * v[1] + v[2]);
  const double n = w.norm();
  if (jacobian != nullptr) {
    const Eigen::Vector3d wh = w / n;
    // dr/dv = ŵᵀ·T
    const Eigen::RowVector3d drdv(wh[0] + p[6] * wh[1] + p[7] * wh[2], wh[1] + p[8] * wh[2], wh[2]);
    jacobian->segment<3>(0) = -drdv.cwiseProduct(p.segment<3>(3).transpose());
    jacobian->segment<3>(3) = drdv.cwiseProduct(u.transpose());
    (*jacobian)[6] = wh[1] * v[0];
    (*jacobian)[7] = wh[2] * v[0];
    (*jacobian)[8] = wh[2] * v[1];
  }
  return n - gravity;
}

std::string describe(const AccelFitSummary& fit) {
  return fmt::format(
      "{} poses; RMSE of |a| - g {:.6g} ({}) -> {:.6g}; {} after {} iterations",
      fit.residual_after.size(), fit.rmse_before, to_string(fit.before_model), fit.rmse_after,
      fit.status == FitStatus::kConverged ? "converged" : "NOT converged", fit.iterations);
}

std::string_view to_string(AccelStart s) {
  switch (s) {
    case AccelStart::kEllipsoid:
      return "ellipsoid";
    case AccelStart::kAxisAlignedEllipsoid:
      return "axis-aligned ellipsoid";
    case AccelStart::kSphere:
      return "sphere";
  }
  return "unknown";
}

namespace {

// Closed-form start: a general ellipsoid, else an axis-aligned one, else a sphere.
models::AccelModel closed_form_start(const std::vector<Eigen::Vector3d>& means, double g,
                                     const AccelFitOptions& options, AccelFitSummary& s) {
  const std::size_t n = means.size();
  std::optional<models::AccelModel> init;
  if (auto e = fit_ellipsoid_general(means)) {
    init = model_from_ellipsoid(*e, g, options.input_units, options.output_units);
    s.initial_method = AccelStart::kEllipsoid;
  }
  if (!init) {
    if (auto e = fit_ellipsoid_axis_aligned(means)) {
      init = model_from_ellipsoid(*e, g, options.input_units, options.output_units);
      s.initial_method = AccelStart::kAxisAlignedEllipsoid;
    }
  }
  if (!init) {
    if (auto e = fit_sphere(means)) {
      init = model_from_ellipsoid(*e, g, options.input_units, options.output_units);
      s.initial_method = AccelStart::kSphere;
    }
  }
  if (!init)
    throw DataError(fmt::format(
        "the {} pose means do not lie on any ellipsoid; the poses are too few or too alike "
        "(spread them over all directions)",
        n));
  return *init;
}

// Coverage: the gravity direction of each pose under the start model. Sets
// s.missing_orientations.
void find_missing_orientations(const std::vector<Eigen::Vector3d>& means,
                               const models::AccelModel& init, AccelFitSummary& s) {
  std::array<double, 6> best{-1, -1, -1, -1, -1, -1};
  for (const auto& m : means) {
    const Eigen::Vector3d u = init.apply(m, kNoTemperature).normalized();
    for (int k = 0; k < 3; ++k) {
      best[2 * k] = std::max(best[2 * k], u[k]);
      best[2 * k + 1] = std::max(best[2 * k + 1], -u[k]);
    }
  }
  for (int k = 0; k < 3; ++k)
    for (int sgn : {+1, -1})
      if (best[2 * k + (sgn > 0 ? 0 : 1)] < std::cos(55.0 / kDegPerRad))
        s.missing_orientations.push_back(axis_dir(k, sgn));
}

// Distinct orientations: an ellipsoid needs 9 different points, not 9 repeats of 6. Sets
// s.distinct_orientations; refuses fewer than options.min_poses.
void count_distinct_orientations(const std::vector<Eigen::Vector3d>& means,
                                 const models::AccelModel& init, const AccelFitOptions& options,
                                 AccelFitSummary& s) {
  const std::size_t n = means.size();
  std::vector<Eigen::Vector3d> reps;
  const double cmax = std::cos(options.distinct_angle_deg / kDegPerRad);
  for (const auto& m : means) {
    const Eigen::Vector3d u = init.apply(m, kNoTemperature).normalized();
    if (std::none_of(reps.begin(), reps.end(), [&](const auto& r) { return r.dot(u) > cmax; }))
      reps.push_back(u);
  }
  s.distinct_orientations = reps.size();
  if (reps.size() < options.min_poses)
    throw DataError(fmt::format(
        "the {} static poses hold only {} distinct orientations ({:g} deg apart); need at "
        "least {}; add poses in new orientations{}",
        n, reps.size(), options.distinct_angle_deg, options.min_poses,
        s.missing_orientations.empty()
            ? std::string()
            : fmt::format(", e.g. {}", fmt::join(s.missing_orientations, ", "))));
}

// The noise each pose's |a| is weighted by; `uniform` when the input is noiseless.
struct PoseWeights {
  std::vector<double> sigma;
  bool uniform = false;
};

// Noise of each pose's |a|: the sample covariance along the gravity direction over the
// sample count. Counts are capped at twice the median so a long still start does not
// outweigh every other pose (its mean carries slow bias drift that white noise does not).
// Pieces of one pose (the temperature model's still start) share that pose's capped weight.
PoseWeights pose_weights(const std::vector<detect::StillPose>& poses,
                         const std::vector<Eigen::Vector3d>& means, const models::AccelModel& init,
                         double g) {
  const std::size_t n = poses.size();
  std::vector<std::size_t> counts(n);
  for (std::size_t i = 0; i < n; ++i) counts[i] = std::max<std::size_t>(1, poses[i].samples());
  // One group per whole pose: a pose alone, or every piece of one pose together.
  std::vector<std::size_t> group(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int parent = poses[i].piece_of;
    group[i] = parent >= 0 ? n + static_cast<std::size_t>(parent) : i;
  }
  std::vector<double> group_total(2 * n + 1, 0.0);  // quasi-static windows stay out of it
  for (std::size_t i = 0; i < n; ++i)
    if (!poses[i].quasi_static)
      group_total[std::min(group[i], 2 * n)] += static_cast<double>(counts[i]);
  std::vector<double> whole;  // sample counts of whole poses, pieces summed
  for (double c : group_total)
    if (c > 0) whole.push_back(c);
  std::vector<double> group_count(n);
  for (std::size_t i = 0; i < n; ++i) group_count[i] = group_total[std::min(group[i], 2 * n)];
  const double cap = whole.empty() ? 0.0 : 2.0 * median(whole);
  std::vector<double> sigma(n), still_sigma;
  const Eigen::Matrix3d K0 = init.matrix();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d wh = init.apply(means[i], kNoTemperature).normalized();
    const Eigen::Vector3d w = K0.transpose() * wh;
    // A quasi-static window's covariance is already that of its mean: no cap.
    const double share =
        poses[i].quasi_static ? 1.0 : std::min(group_count[i], cap) / group_count[i];
    const double n_eff = static_cast<double>(counts[i]) * share;
    sigma[i] = std::sqrt(std::max(0.0, w.dot(poses[i].accel_cov_raw * w)) / n_eff);
    if (!poses[i].quasi_static) still_sigma.push_back(sigma[i]);
  }
  const double median_sigma = median(still_sigma.empty() ? sigma : still_sigma);
  const bool uniform = !(median_sigma > 1e-12 * g);  // noiseless input: weigh poses alike
  for (std::size_t i = 0; i < n; ++i)
    sigma[i] = uniform                 ? 1.0
               : poses[i].quasi_static ? std::max(sigma[i], 1e-3 * median_sigma)
                                       : std::max(sigma[i], 0.25 * median_sigma);
  return {std::move(sigma), uniform};
}

// Levenberg–Marquardt from the start `init`: sets the iterations, convergence and model of
// `s` and returns the parameters. Refuses a diverged fit.
Params solve_linear(const std::vector<Eigen::Vector3d>& means, const std::vector<double>& sigma,
                    double g, const models::AccelModel& init, const AccelFitOptions& options,
                    AccelFitSummary& s) {
  const std::size_t n = means.size();
  Params p = init.params();
  ceres::Problem problem;
  for (std::size_t i = 0; i < n; ++i)
    problem.AddResidualBlock(new PoseNormCost(means[i], g, 1.0 / sigma[i]), nullptr, p.data());
  const ceres::Solver::Options so = detail::lm_options(options.max_iterations, {});
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  s.iterations = static_cast<int>(cs.iterations.size());
  s.status =
      cs.termination_type == ceres::CONVERGENCE ? FitStatus::kConverged : FitStatus::kNoConvergence;
  s.solver_message = cs.message;
  s.model = models::AccelModel::from_params(p, options.input_units, options.output_units);
  if (!p.allFinite() || !(s.model.scale.minCoeff() > 0))
    throw DataError("the accelerometer fit diverged; the poses do not determine the model");
  return p;
}

// The "before" model the residuals are compared with: a sphere fit for raw counts, else the
// identity. Sets s.before_model.
models::AccelModel before_model(const std::vector<Eigen::Vector3d>& means, double g,
                                const AccelFitOptions& options, AccelFitSummary& s) {
  models::AccelModel before;
  before.input_units = options.input_units;
  before.output_units = options.output_units;
  if (options.input_units == AccelUnits::kCounts) {
    s.before_model = BeforeModel::kSphereFit;
    if (auto e = fit_sphere(means)) {
      before.bias = e->center;
      before.scale.setConstant(g * std::sqrt(e->shape(0, 0)));
    }
  } else {
    s.before_model = BeforeModel::kIdentity;
    before.scale.setConstant(accel_factor(options.input_units, options.output_units));
  }
  return before;
}

// The weighted Jacobian d(r/σ)/dp of every pose at p, and χ² = Σ (r/σ)².
Eigen::MatrixXd weighted_jacobian(const Params& p, const std::vector<Eigen::Vector3d>& means,
                                  const std::vector<double>& sigma, double g, double& chi2) {
  const std::size_t n = means.size();
  Eigen::MatrixXd J(n, 9);
  chi2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Row9 row;
    const double r = accel_norm_residual(p, means[i], g, &row);
    J.row(static_cast<Eigen::Index>(i)) = row / sigma[i];
    chi2 += (r / sigma[i]) * (r / sigma[i]);
  }
  return J;
}

// Dimensionless parameters q (bias in g, relative scale, angle) and residuals in g:
// p = D·q, so the amplification of pose noise into q is sqrt(diag((Jqᵀ·Jq)⁻¹)). Sets
// s.worst_amplification and s.weak_parameters, refuses an amplification over
// options.max_amplification; returns whether the information is invertible.
bool check_amplification(const Params& p, const std::vector<Eigen::Vector3d>& means, double g,
                         const AccelFitOptions& options, AccelFitSummary& s) {
  const std::size_t n = means.size();
  Eigen::Matrix<double, 9, 1> D;
  for (int k = 0; k < 3; ++k) {
    D[k] = g / p[3 + k];
    D[3 + k] = p[3 + k];
    D[6 + k] = 1.0;
  }
  Eigen::MatrixXd Jq(n, 9);
  for (std::size_t i = 0; i < n; ++i) {
    Row9 row;
    accel_norm_residual(p, means[i], g, &row);
    Jq.row(static_cast<Eigen::Index>(i)) = row.cwiseProduct(D.transpose()) / g;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jq, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  const double smin = sv[8];
  Eigen::Matrix<double, 9, 9> info_q_inv = Eigen::Matrix<double, 9, 9>::Zero();
  if (smin > 1e-12 * sv[0]) {
    const Eigen::MatrixXd V = svd.matrixV();
    info_q_inv = V * sv.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose();
  }
  s.worst_amplification = smin > 1e-12 * sv[0] ? std::sqrt(info_q_inv.diagonal().maxCoeff())
                                               : std::numeric_limits<double>::infinity();
  for (int k = 0; k < 9; ++k) {
    const double amp = smin > 1e-12 * sv[0] ? std::sqrt(info_q_inv(k, k))
                                            : std::numeric_limits<double>::infinity();
    s.amplification[k] = amp;
    if (amp > options.warn_amplification) s.weak_parameters.push_back(kParamNames[k]);
  }
  if (s.weak_parameters.empty() && s.worst_amplification > options.warn_amplification)
    s.weak_parameters.push_back("all");
  if (s.worst_amplification > options.max_amplification) {
    std::string add = s.missing_orientations.empty()
                          ? std::string("poses in more varied orientations")
                          : fmt::format("poses with {}", fmt::join(s.missing_orientations, ", "));
    throw DataError(fmt::format(
        "the {} poses do not pin the accelerometer model down (weakly determined: {}; noise "
        "amplified {:.3g}x); add {}",
        n, fmt::join(s.weak_parameters, ", "), s.worst_amplification, add));
  }
  return smin > 1e-12 * sv[0];
}

// The warnings on the fit: too few poses, orientations missing, weak parameters, no
// convergence.
void warn_accel_fit(std::size_t n, double dof, const AccelFitOptions& options, AccelFitSummary& s) {
  auto warn = [&s](DiagnosticCode code, std::string message,
                   std::vector<std::pair<std::string, double>> values = {}) {
    s.diagnostics.push_back(
        {code, Severity::kWarning, Sensor::kAccel, std::move(message), std::move(values)});
  };
  const double poses = static_cast<double>(n);
  if (dof <= 0)
    warn(DiagnosticCode::kWeakPoseSet,
         fmt::format("{} poses for 9 parameters: the fit passes through every pose and has no "
                     "residual to judge it by; record 15 or more poses",
                     n),
         {{"poses", poses}});
  else if (n < 12)
    warn(DiagnosticCode::kWeakPoseSet,
         fmt::format("only {} poses: the uncertainties rest on {} degrees of freedom; 20-40 poses "
                     "are better",
                     n, n - 9),
         {{"poses", poses}, {"dof", dof}});
  if (!s.missing_orientations.empty())
    warn(DiagnosticCode::kMissingDirection,
         fmt::format("no pose with {}; add some for a firmer fit",
                     fmt::join(s.missing_orientations, ", ")));
  if (s.worst_amplification > options.warn_amplification)
    warn(DiagnosticCode::kWeaklyDetermined,
         fmt::format("weakly determined: {} (noise amplified {:.3g}x)",
                     fmt::join(s.weak_parameters, ", "), s.worst_amplification),
         {{"amplification", s.worst_amplification}});
  if (s.status != FitStatus::kConverged)
    warn(DiagnosticCode::kNoConvergence,
         fmt::format("the fit did not converge: {}", s.solver_message),
         {{"iterations", static_cast<double>(s.iterations)}});
}

}  // namespace

AccelFitSummary fit_accel(const std::vector<detect::StillPose>& poses,
                          const AccelFitOptions& options) {
  require_valid(options, "accelerometer fit options");
  const double g = options.gravity_or_default();
  const std::size_t n = poses.size();
  AccelFitSummary s;
  s.gravity = g;
  if (n < options.min_poses)
    throw DataError(fmt::format(
        "only {} static pose{} found; need at least {}; hold each pose still for 2 s or more "
        "and spread the poses over all directions",
        n, n == 1 ? "" : "s", options.min_poses));

  std::vector<Eigen::Vector3d> means(n);
  for (std::size_t i = 0; i < n; ++i) means[i] = poses[i].accel_mean_raw;

  const models::AccelModel init = closed_form_start(means, g, options, s);
  s.initial = init;
  find_missing_orientations(means, init, s);
  count_distinct_orientations(means, init, options, s);
  const auto [sigma, uniform] = pose_weights(poses, means, init, g);
  const Params p = solve_linear(means, sigma, g, init, options, s);

  // Residuals before and after.
  s.before = before_model(means, g, options, s);
  s.pose_sigma = sigma;
  score_poses(s, poses);

  // Uncertainty: weighted Gauss–Newton information at the solution.
  double chi2 = 0;
  const Eigen::MatrixXd J = weighted_jacobian(p, means, sigma, g, chi2);
  const double dof = static_cast<double>(n) - 9.0;
  s.chi2_per_dof = dof > 0 ? chi2 / dof : 0.0;
  const bool invertible = check_amplification(p, means, g, options, s);
  if (!uniform && invertible) {
    const Eigen::MatrixXd Jw = J;
    const Eigen::Matrix<double, 9, 9> info = Jw.transpose() * Jw;
    s.covariance = info.inverse() * std::max(1.0, s.chi2_per_dof);
    s.sigma = s.covariance.diagonal().cwiseSqrt();
  }
  warn_accel_fit(n, dof, options, s);
  if (options.model != models::AccelModelKind::kLinear) detail::refine_extended(poses, options, s);
  return s;
}

void score_poses(AccelFitSummary& fit, const std::vector<detect::StillPose>& poses) {
  const double g = fit.gravity;
  fit.residual_before.resize(poses.size());
  fit.residual_after.resize(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    fit.residual_before[i] =
        fit.before.apply(poses[i].accel_mean_raw, poses[i].temp_mean_c).norm() - g;
    fit.residual_after[i] =
        fit.model.apply(poses[i].accel_mean_raw, poses[i].temp_mean_c).norm() - g;
  }
  fit.rmse_before = rms(fit.residual_before);
  fit.rmse_after = rms(fit.residual_after);
}

}  // namespace plumb::calib
