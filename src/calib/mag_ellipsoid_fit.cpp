// The magnetometer's hard and soft iron: an ellipsoid-specific algebraic start, then a robust
// geometric fit with its covariance, coverage and warnings (fit_mag).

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
namespace detail {

// 1.4826 × the median of |r|: the standard deviation of Gaussian residuals, unmoved by
// a few spikes.
double robust_sigma(const std::vector<double>& r) {
  if (r.empty()) return 0.0;
  std::vector<double> a(r.size());
  std::transform(r.begin(), r.end(), a.begin(), [](double x) { return std::abs(x); });
  return kMadToSigma * median(std::move(a));
}

ceres::LossFunction* make_loss(MagCalibrationOptions::Loss loss, double scale) {
  switch (loss) {
    case MagCalibrationOptions::Loss::kHuber:
      return new ceres::HuberLoss(scale);
    case MagCalibrationOptions::Loss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case MagCalibrationOptions::Loss::kNone:
      return new ceres::TrivialLoss();
  }
  return new ceres::TrivialLoss();
}

ceres::Solver::Options solver_options(int max_iterations) {
  return detail::lm_options(max_iterations, {1e-15, 1e-15, 1e-14}, ceres::DENSE_NORMAL_CHOLESKY);
}

// Worst sqrt(n·[(JᵀJ)⁻¹]_kk) over the parameters (infinite when JᵀJ is singular), with
// the inverse information for the covariance.
double amplification(const Eigen::MatrixXd& J, Eigen::MatrixXd* info_inv,
                     std::vector<double>* per_param) {
  const Eigen::MatrixXd info = J.transpose() * J;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(info);
  const Eigen::VectorXd ev = es.eigenvalues();
  const auto p = info.cols();
  if (!(ev[0] > 1e-14 * ev[p - 1])) {
    if (info_inv) info_inv->setZero(p, p);
    if (per_param) per_param->assign(static_cast<std::size_t>(p), HUGE_VAL);
    return HUGE_VAL;
  }
  const Eigen::MatrixXd inv =
      es.eigenvectors() * ev.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  const double n = static_cast<double>(J.rows());
  if (info_inv) *info_inv = inv;
  if (per_param) {
    per_param->resize(static_cast<std::size_t>(p));
    for (Eigen::Index k = 0; k < p; ++k)
      (*per_param)[static_cast<std::size_t>(k)] = std::sqrt(n * inv(k, k));
  }
  return std::sqrt(n * inv.diagonal().maxCoeff());
}

// The rotation's and the dip's 1-sigma from the alignment's covariance.
void set_alignment_sigmas(MagAlignment& a) {
  a.rotation_sigma_rad = a.covariance.diagonal().head<3>().cwiseMax(0.0).cwiseSqrt();
  // dip = asin(s): dσ = σ_s / cos(dip).
  a.dip_sigma_deg = std::sqrt(std::max(0.0, a.covariance(3, 3))) /
                    std::max(1e-12, std::cos(a.dip_deg / kDegPerRad)) * kDegPerRad;
}

// The symmetric basis matrix of the upper-triangle entry k (a_xx, a_xy, a_xz, a_yy, a_yz,
// a_zz): an off-diagonal entry sits in both of its places.
Eigen::Matrix3d sym_basis(int k) {
  std::array<double, 6> a{};
  a[static_cast<std::size_t>(k)] = 1.0;
  return sym_from_upper(a);
}

Eigen::Matrix3d sym_from_upper(const std::array<double, 6>& a) {
  Eigen::Matrix3d m;
  m << a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5];
  return m;
}

void add(MagCalibration& s, DiagnosticCode code, Severity severity, std::string message,
         std::vector<std::pair<std::string, double>> values) {
  s.diagnostics.push_back({code, severity, Sensor::kMag, std::move(message), std::move(values)});
}

}  // namespace detail

namespace {

using detail::add;
using detail::amplification;
using detail::make_loss;
using detail::robust_sigma;
using detail::solver_options;
using detail::sym_from_upper;

using Options = MagCalibrationOptions;

// Geometric residual in normalised coordinates: x = (m_raw − c0)/s0, h' = (h − c0)/s0,
// A' = A·s0/r, so r_i = |A'·(x_i − h')| − 1 is in fractions of the field. A' is symmetric,
// stored as its upper triangle (a00, a01, a02, a11, a12, a22).
struct GeometricResidual {
  Eigen::Vector3d x;
  template <typename T>
  bool operator()(const T* h, const T* a, T* r) const {
    const T d0 = T(x[0]) - h[0], d1 = T(x[1]) - h[1], d2 = T(x[2]) - h[2];
    const T v0 = a[0] * d0 + a[1] * d1 + a[2] * d2;
    const T v1 = a[1] * d0 + a[3] * d1 + a[4] * d2;
    const T v2 = a[2] * d0 + a[4] * d1 + a[5] * d2;
    r[0] = sqrt(v0 * v0 + v1 * v1 + v2 * v2) - T(1.0);
    return true;
  }
};

// The symmetric positive (semi)definite square root of a symmetric matrix.
Eigen::Matrix3d sqrt_spd(const Eigen::Matrix3d& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (m + m.transpose()));
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         es.eigenvectors().transpose();
}

// Residuals (loss not applied) and the dense Jacobian of a problem at its current parameters.
void evaluate(ceres::Problem& problem, std::vector<double>& residuals, Eigen::MatrixXd* J) {
  ceres::Problem::EvaluateOptions eo;
  eo.apply_loss_function = false;
  eo.num_threads = 1;
  if (!J) {
    problem.Evaluate(eo, nullptr, &residuals, nullptr, nullptr);
    return;
  }
  *J = detail::dense_jacobian(problem, eo, nullptr, &residuals);
}

std::string axis_name(int axis, int sign) {
  return fmt::format("{}{}", sign > 0 ? "+" : "-", "xyz"[axis]);
}

}  // namespace

namespace {

// The samples must fill a volume: samples in a plane (a circle: rotation about one axis)
// leave the ellipsoid's extent across that plane free.
void check_fills_volume(const std::vector<Eigen::Vector3d>& mag_raw, const Options& options) {
  const std::size_t n = mag_raw.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& m : mag_raw) mean += m;
  mean /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& m : mag_raw) cov += (m - mean) * (m - mean).transpose();
  cov /= static_cast<double>(n);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  const Eigen::Vector3d ev = pca.eigenvalues().cwiseMax(0.0);
  if (!(ev[2] > 0))
    throw DataError(fmt::format(
        "all {} magnetometer samples are equal; tumble the sensor through all directions", n));
  const double thickness = std::sqrt(ev[0] / ev[2]);
  if (thickness < options.min_thickness) {
    const Eigen::Vector3d normal = pca.eigenvectors().col(0);
    throw DataError(fmt::format(
        "the {} magnetometer samples lie close to a plane (thinnest spread {:.1f} % of the "
        "widest, across ({:.2f}, {:.2f}, {:.2f}) in the sensor frame): the sensor turned about "
        "one axis only; tumble it through all directions",
        n, 100 * thickness, normal[0], normal[1], normal[2]));
  }
}

// Algebraic start: sets s.initial and returns its ellipsoid.
Ellipsoid algebraic_start(const std::vector<Eigen::Vector3d>& mag_raw, double r, MagUnits units,
                          MagCalibration& s) {
  const auto e = fit_ellipsoid_specific(mag_raw);
  if (!e)
    throw DataError(fmt::format(
        "no ellipsoid fits the {} magnetometer samples; tumble the sensor through all directions",
        mag_raw.size()));
  s.initial.offset = e->center;
  s.initial.matrix = sqrt_spd(e->shape) * r;
  s.initial.field_norm = r;
  s.initial.input_units = units;
  return *e;
}

// The geometric fit's parameters (h, A') in normalised coordinates (see GeometricResidual)
// and the residuals r_i at them.
struct NormalisedEllipsoid {
  const std::vector<Eigen::Vector3d>& mag_raw;
  Eigen::Vector3d c0;  // the start's centre
  double s0;           // the samples' RMS distance from c0
  Eigen::Vector3d h;
  std::array<double, 6> a;
  std::vector<double> res;

  void residuals_now() {
    const Eigen::Matrix3d A = sym_from_upper(a);
    for (std::size_t i = 0; i < mag_raw.size(); ++i)
      res[i] = (A * ((mag_raw[i] - c0) / s0 - h)).norm() - 1.0;
  }
};

// Normalised coordinates about the start's centre, in units of its mean radius; the start
// `initial` (its matrix maps onto the sphere of radius r) in them.
NormalisedEllipsoid normalise(const std::vector<Eigen::Vector3d>& mag_raw,
                              const Eigen::Vector3d& c0, const Eigen::Matrix3d& initial, double r) {
  const std::size_t n = mag_raw.size();
  double ss = 0;
  for (const auto& m : mag_raw) ss += (m - c0).squaredNorm();
  const double s0 = std::sqrt(ss / static_cast<double>(n));
  PLUMB_ENSURE(s0 > 0, "zero spread after the ellipsoid fit");
  const Eigen::Matrix3d A0 = initial * (s0 / r);
  return {mag_raw,
          c0,
          s0,
          Eigen::Vector3d::Zero(),
          {A0(0, 0), A0(0, 1), A0(0, 2), A0(1, 1), A0(1, 2), A0(2, 2)},
          std::vector<double>(n)};
}

// Iteratively re-scaled: the threshold from the start's residuals, then from the fit's. Up
// to three solves of `problem` (whose residuals go through `loss`), `delta` the threshold;
// sets the iterations and convergence of `s` and refuses a diverged fit.
void solve_rescaled(ceres::Problem& problem, ceres::LossFunctionWrapper& loss,
                    NormalisedEllipsoid& nz, double& delta, const Options& options,
                    MagCalibration& s) {
  const ceres::Solver::Options so = solver_options(options.max_iterations);
  ceres::Solver::Summary cs;
  for (int pass = 0; pass < 3; ++pass) {
    ceres::Solve(so, &problem, &cs);
    s.iterations += static_cast<int>(cs.iterations.size());
    nz.residuals_now();
    const double next = std::max(options.robust_threshold_sigmas * robust_sigma(nz.res),
                                 options.min_robust_threshold);
    if (options.loss == Options::Loss::kNone || std::abs(next - delta) < 0.05 * delta) break;
    delta = next;
    loss.Reset(make_loss(options.loss, delta), ceres::TAKE_OWNERSHIP);
  }
  s.status =
      cs.termination_type == ceres::CONVERGENCE ? FitStatus::kConverged : FitStatus::kNoConvergence;
  s.solver_message = cs.message;
  if (!nz.h.allFinite() ||
      !std::all_of(nz.a.begin(), nz.a.end(), [](double x) { return std::isfinite(x); }))
    throw DataError("the magnetometer fit diverged; the samples do not determine the ellipsoid");
}

// The fit back in input units: s.unaligned (and s.model, s.condition).
void set_unaligned_model(const NormalisedEllipsoid& nz, double r, MagUnits units,
                         MagCalibration& s) {
  // |A·x| only sees AᵀA: take the positive-definite A with the same AᵀA.
  const Eigen::Matrix3d As = sym_from_upper(nz.a);
  const Eigen::Matrix3d Apd = sqrt_spd(As * As);
  s.unaligned.offset = nz.c0 + nz.s0 * nz.h;
  s.unaligned.matrix = Apd * (r / nz.s0);
  s.unaligned.field_norm = r;
  s.unaligned.input_units = units;
  s.model = s.unaligned;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(s.unaligned.matrix);
  s.condition = svd.singularValues()[0] / svd.singularValues()[2];
}

// Residuals, spikes: the RMS residuals before, after and over the inliers (within `delta`);
// returns the inliers.
std::vector<double> score_residuals(NormalisedEllipsoid& nz, double delta, MagCalibration& s) {
  const std::vector<Eigen::Vector3d>& mag_raw = nz.mag_raw;
  const std::size_t n = mag_raw.size();
  nz.residuals_now();
  s.robust_threshold_percent = 100 * delta;
  std::vector<double> inliers;
  inliers.reserve(n);
  for (double x : nz.res) {
    if (std::abs(x) > delta)
      ++s.rejected;
    else
      inliers.push_back(x);
  }
  s.rmse_after_percent = 100 * rms(nz.res);
  s.rmse_after_inliers_percent = 100 * rms(inliers);
  if (auto sph = fit_sphere(mag_raw)) {
    const double R = 1.0 / std::sqrt(sph->shape(0, 0));
    std::vector<double> before(n);
    for (std::size_t i = 0; i < n; ++i) before[i] = (mag_raw[i] - sph->center).norm() / R - 1.0;
    s.rmse_before_percent = 100 * rms(before);
  }
  return inliers;
}

// Uncertainty and excitation: Gauss–Newton information of the (unweighted) residuals. Sets
// s.worst_amplification, refuses one over options.max_amplification, and returns the inverse
// information.
Eigen::MatrixXd ellipsoid_information_inverse(ceres::Problem& problem, std::size_t n,
                                              const Options& options, MagCalibration& s) {
  Eigen::MatrixXd J;
  std::vector<double> dummy;
  evaluate(problem, dummy, &J);
  Eigen::MatrixXd info_inv;
  std::vector<double> amp;
  s.worst_amplification = amplification(J, &info_inv, &amp);
  if (s.worst_amplification > options.max_amplification) {
    static constexpr const char* kNames[9] = {"h_x",  "h_y",  "h_z",  "A_xx", "A_xy",
                                              "A_xz", "A_yy", "A_yz", "A_zz"};
    std::vector<std::string> weak;
    for (int k = 0; k < 9; ++k)
      if (amp[static_cast<std::size_t>(k)] > options.warn_amplification) weak.push_back(kNames[k]);
    throw DataError(fmt::format(
        "the {} magnetometer samples do not pin the ellipsoid down (weakly determined: {}; noise "
        "amplified {:.3g}x); tumble the sensor through all directions",
        n, fmt::join(weak, ", "), s.worst_amplification));
  }
  return info_inv;
}

// The covariance and 1-sigma of (h, A) in input units, when there are inliers to scale it by
// (more than the 9 parameters); the matrix corrected for the shrinkage noise causes.
void set_ellipsoid_covariance(const std::vector<double>& inliers, const Eigen::MatrixXd& info_inv,
                              double s0, double r, MagCalibration& s) {
  if (inliers.size() <= 9) return;
  // The noise is not known: the inliers' residual variance scales the covariance.
  double ssr = 0;
  for (double x : inliers) ssr += x * x;
  const double var = ssr / static_cast<double>(inliers.size() - 9);
  // Noise makes least squares shrink A (see the header): undo its 1 − 2σ².
  s.unaligned.matrix *= 1.0 + 2.0 * var;
  s.model = s.unaligned;
  // From the normalised parameters back to input units: h = c0 + s0·h', A = A'·r/s0.
  Eigen::Matrix<double, 9, 1> D;
  D << s0, s0, s0, Eigen::Matrix<double, 6, 1>::Constant(r / s0);
  D.tail<6>() *= 1.0 + 2.0 * var;
  s.covariance = D.asDiagonal() * (var * info_inv) * D.asDiagonal();
  const Eigen::Matrix<double, 9, 1> sd = s.covariance.diagonal().cwiseSqrt();
  s.offset_sigma = sd.head<3>();
  std::array<double, 6> sa{};
  for (int k = 0; k < 6; ++k) sa[static_cast<std::size_t>(k)] = sd[3 + k];
  s.matrix_sigma = sym_from_upper(sa);
  s.model_matrix_sigma = s.matrix_sigma;
}

// Coverage of the calibrated field's directions: the share of the icosphere's cells hit, and
// the axis directions no sample comes within 45 deg of.
void set_coverage(const std::vector<Eigen::Vector3d>& mag_raw, const Options& options,
                  MagCalibration& s) {
  const auto grid = icosphere(options.coverage_subdivisions);
  std::vector<char> hit(grid.size(), 0);
  std::array<double, 6> best_axis{-1, -1, -1, -1, -1, -1};
  for (const auto& m : mag_raw) {
    const Eigen::Vector3d u = s.unaligned.apply(m).normalized();
    std::size_t bi = 0;
    double bd = -2;
    for (std::size_t g = 0; g < grid.size(); ++g) {
      const double d = grid[g].dot(u);
      if (d > bd) {
        bd = d;
        bi = g;
      }
    }
    hit[bi] = 1;
    for (int k = 0; k < 3; ++k) {
      best_axis[2 * static_cast<std::size_t>(k)] =
          std::max(best_axis[2 * static_cast<std::size_t>(k)], u[k]);
      best_axis[2 * static_cast<std::size_t>(k) + 1] =
          std::max(best_axis[2 * static_cast<std::size_t>(k) + 1], -u[k]);
    }
  }
  s.coverage_directions = grid.size();
  s.coverage =
      static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / static_cast<double>(grid.size());
  for (int k = 0; k < 3; ++k)
    for (int sign : {+1, -1})
      if (best_axis[2 * static_cast<std::size_t>(k) + (sign > 0 ? 0 : 1)] <
          std::cos(45.0 / kDegPerRad))
        s.missing_directions.push_back(axis_name(k, sign));
}

// Warnings: coverage, weak determination, spikes, convergence.
void warn_mag_fit(std::size_t n, const Options& options, MagCalibration& s) {
  if (s.coverage < options.warn_coverage || !s.missing_directions.empty())
    add(s, DiagnosticCode::kCoverage, Severity::kWarning,
        fmt::format(
            "sphere coverage {:.0f} % of {} directions{}; tumble the sensor through the missing "
            "directions",
            100 * s.coverage, s.coverage_directions,
            s.missing_directions.empty() ? std::string()
                                         : fmt::format(": no samples with {} along the field",
                                                       fmt::join(s.missing_directions, ", "))),
        {{"coverage", s.coverage}});
  if (s.worst_amplification > options.warn_amplification)
    add(s, DiagnosticCode::kWeaklyDetermined, Severity::kWarning,
        fmt::format(
            "the ellipsoid is weakly determined (noise amplified {:.3g}x); cover more directions",
            s.worst_amplification),
        {{"amplification", s.worst_amplification}});
  if (s.rejected > n / 20)
    add(s, DiagnosticCode::kFieldDisturbed, Severity::kWarning,
        fmt::format("{} of {} samples ({:.1f} %) lie beyond the robust threshold: interference, or "
                    "a field that changed during the recording",
                    s.rejected, n,
                    100.0 * static_cast<double>(s.rejected) / static_cast<double>(n)),
        {{"rejected", static_cast<double>(s.rejected)}, {"samples", static_cast<double>(n)}});
  if (s.status != FitStatus::kConverged)
    add(s, DiagnosticCode::kNoConvergence, Severity::kWarning,
        fmt::format("the fit did not converge: {}", s.solver_message));
}

}  // namespace

MagCalibration fit_mag(const std::vector<Eigen::Vector3d>& mag_raw, const Options& options) {
  require_valid(options, "magnetometer options");
  const std::size_t n = mag_raw.size();
  const double r = options.field_norm;
  const MagUnits units = options.input_units.value_or(MagUnits::kCounts);
  MagCalibration s;
  s.samples = n;
  if (n < options.min_samples)
    throw DataError(fmt::format(
        "only {} magnetometer samples; need at least {}; log while tumbling the sensor through "
        "all directions",
        n, options.min_samples));
  check_fills_volume(mag_raw, options);
  const Ellipsoid e = algebraic_start(mag_raw, r, units, s);
  NormalisedEllipsoid nz = normalise(mag_raw, e.center, s.initial.matrix, r);
  nz.residuals_now();
  s.rmse_initial_percent = 100 * rms(nz.res);

  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  double delta = std::max(options.robust_threshold_sigmas * robust_sigma(nz.res),
                          options.min_robust_threshold);
  ceres::LossFunctionWrapper loss(make_loss(options.loss, delta), ceres::TAKE_OWNERSHIP);
  for (std::size_t i = 0; i < n; ++i)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<GeometricResidual, 1, 3, 6>(
                                 new GeometricResidual{(mag_raw[i] - nz.c0) / nz.s0}),
                             &loss, nz.h.data(), nz.a.data());
  solve_rescaled(problem, loss, nz, delta, options, s);
  set_unaligned_model(nz, r, units, s);
  const std::vector<double> inliers = score_residuals(nz, delta, s);
  const Eigen::MatrixXd info_inv = ellipsoid_information_inverse(problem, n, options, s);
  set_ellipsoid_covariance(inliers, info_inv, nz.s0, r, s);
  set_coverage(mag_raw, options, s);
  warn_mag_fit(n, options, s);
  return s;
}

}  // namespace plumb::calib
