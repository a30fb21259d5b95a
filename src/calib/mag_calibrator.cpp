#include "plumb/calib/mag_calibrator.hpp"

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
#include "plumb/calib/ellipsoid_fit.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/geometry.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace {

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

// Dot-product residual of the alignment: ĝᵀ·R·m̂ − s, R from a unit quaternion (x, y, z, w).
struct DipResidual {
  Eigen::Vector3d down, field;
  template <typename T>
  bool operator()(const T* q, const T* s, T* r) const {
    const Eigen::Quaternion<T> Q(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> v = Q * field.cast<T>();
    r[0] = down.cast<T>().dot(v) - s[0];
    return true;
  }
};

Eigen::Matrix3d sym_from_upper(const std::array<double, 6>& a) {
  Eigen::Matrix3d m;
  m << a[0], a[1], a[2], a[1], a[3], a[4], a[2], a[4], a[5];
  return m;
}

// The symmetric positive (semi)definite square root of a symmetric matrix.
Eigen::Matrix3d sqrt_spd(const Eigen::Matrix3d& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (m + m.transpose()));
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() *
         es.eigenvectors().transpose();
}

// 1.4826 × the median of |r|: the standard deviation of Gaussian residuals, unmoved by
// a few spikes.
double robust_sigma(const std::vector<double>& r) {
  if (r.empty()) return 0.0;
  std::vector<double> a(r.size());
  std::transform(r.begin(), r.end(), a.begin(), [](double x) { return std::abs(x); });
  return kMadToSigma * median(std::move(a));
}

ceres::LossFunction* make_loss(Options::Loss loss, double scale) {
  switch (loss) {
    case Options::Loss::kHuber:
      return new ceres::HuberLoss(scale);
    case Options::Loss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case Options::Loss::kNone:
      return new ceres::TrivialLoss();
  }
  return new ceres::TrivialLoss();
}

ceres::Solver::Options solver_options(int max_iterations) {
  return detail::lm_options(max_iterations, {1e-15, 1e-15, 1e-14}, ceres::DENSE_NORMAL_CHOLESKY);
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

// Worst sqrt(n·[(JᵀJ)⁻¹]_kk) over the parameters (infinite when JᵀJ is singular), with
// the inverse information for the covariance.
double amplification(const Eigen::MatrixXd& J, Eigen::MatrixXd* info_inv,
                     std::vector<double>* per_param = nullptr) {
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

std::string axis_name(int axis, int sign) {
  return fmt::format("{}{}", sign > 0 ? "+" : "-", "xyz"[axis]);
}

}  // namespace

bool MagCalibrationOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(field_norm > 0) || !std::isfinite(field_norm)) return bad("field_norm must be positive");
  if (min_samples < 10) return bad("min_samples must be at least 10");
  if (!(robust_threshold_sigmas > 0)) return bad("robust_threshold_sigmas must be positive");
  if (!(min_robust_threshold > 0)) return bad("min_robust_threshold must be positive");
  if (!(min_thickness >= 0 && min_thickness < 1)) return bad("min_thickness must be in [0, 1)");
  if (!(max_amplification > warn_amplification)) return bad("max_amplification must exceed warn");
  if (!(warn_coverage >= 0 && warn_coverage <= 1)) return bad("warn_coverage must be in [0, 1]");
  if (coverage_subdivisions < 0 || coverage_subdivisions > 4)
    return bad("coverage_subdivisions must be 0 to 4");
  if (max_iterations < 1) return bad("max_iterations must be positive");
  if (!(align_gravity_tolerance > 0)) return bad("align_gravity_tolerance must be positive");
  if (!(max_accel_gap_s > 0)) return bad("max_accel_gap_s must be positive");
  if (min_align_samples < 4) return bad("min_align_samples must be at least 4");
  if (!(align_robust_sigmas > 0)) return bad("align_robust_sigmas must be positive");
  return true;
}

std::string describe(const MagAlignment& a) {
  return a.selection == MagPairSelection::kStillIntervals
             ? std::string("still intervals")
             : fmt::format("|a| within {:g} % of g", 100 * a.gravity_tolerance);
}

namespace {

void add(MagCalibration& s, DiagnosticCode code, Severity severity, std::string message,
         std::vector<std::pair<std::string, double>> values = {}) {
  s.diagnostics.push_back({code, severity, Sensor::kMag, std::move(message), std::move(values)});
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

MagCalibration calibrate_mag(const io::ImuLog& log, const Options& options,
                             const MagAlignmentReference* reference) {
  if (!log.has_mag()) throw InputError(fmt::format("{}: no magnetometer columns", log.source));
  Options o = options;
  const bool units_assumed = !o.input_units && !log.mag_units;
  if (!o.input_units) o.input_units = log.mag_units ? *log.mag_units : MagUnits::kCounts;
  MagCalibration s;
  try {
    s = fit_mag(log.mag_raw, o);
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
  if (units_assumed)
    add(s, DiagnosticCode::kUnitsNotStated, Severity::kNote,
        "magnetometer units: counts (not stated in the log)");
  if (!reference || !log.has_accel()) return s;

  // Pairs: the calibrated accelerometer interpolated to each magnetometer timestamp.
  std::vector<char> still;
  if (!reference->still.empty()) {
    still.assign(log.size(), 0);
    for (const auto& r : reference->still)
      for (std::size_t i = r.begin; i < std::min(r.end, log.size()); ++i) still[i] = 1;
  }
  std::vector<Eigen::Vector3d> down, field;
  std::vector<std::size_t> paired;  // the magnetometer sample of each pair
  const double g = reference->gravity;
  for (std::size_t j = 0; j < log.mag_raw.size(); ++j) {
    const double t = log.mag_t_s[j];
    auto it = std::lower_bound(log.t_s.begin(), log.t_s.end(), t);
    if (it == log.t_s.end()) continue;
    std::size_t i1 = static_cast<std::size_t>(it - log.t_s.begin());
    std::size_t i0 = i1;
    if (log.t_s[i1] > t) {
      if (i1 == 0) continue;
      i0 = i1 - 1;
    }
    if (log.t_s[i1] - log.t_s[i0] > o.max_accel_gap_s) continue;
    if (!still.empty() && !(still[i0] && still[i1])) continue;
    const double w = i1 == i0 ? 0.0 : (t - log.t_s[i0]) / (log.t_s[i1] - log.t_s[i0]);
    const Eigen::Vector3d a_raw = (1 - w) * log.accel_raw[i0] + w * log.accel_raw[i1];
    const double temp_c =
        log.has_temp() ? (1 - w) * log.temp_c[i0] + w * log.temp_c[i1] : kNoTemperature;
    const Eigen::Vector3d f = reference->accel.apply(a_raw, temp_c);
    if (still.empty() && std::abs(f.norm() - g) > o.align_gravity_tolerance * g) continue;
    down.push_back(-f.normalized());
    field.push_back(s.unaligned.apply(log.mag_raw[j]).normalized());
    paired.push_back(j);
  }
  MagAlignment al;
  try {
    al = align_mag_to_accel(down, field, o);
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
  if (s.covariance.any()) {
    // The soft iron's error moves the field directions the rotation was fitted to:
    // δ(θ, s) = K·δp, K = −(J_θᵀJ_θ)⁻¹·J_θᵀ·J_p (see the header).
    const auto np = static_cast<Eigen::Index>(paired.size());
    Eigen::MatrixXd Jt(np, 4), Jp(np, 9);
    for (Eigen::Index i = 0; i < np; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const auto jr = dip_residual_jacobian(down[k], al.R_a_m, s.unaligned, log.mag_raw[paired[k]]);
      Jt.row(i) = jr.rotation_dip;
      Jp.row(i) = jr.mag;
    }
    const Eigen::Matrix4d info = Jt.transpose() * Jt;
    const Eigen::Matrix<double, 4, 9> K = -info.ldlt().solve(Jt.transpose() * Jp);
    al.covariance += K * s.covariance * K.transpose();
    set_alignment_sigmas(al);
    // Joint covariance of (h, a, δθ) and the aligned matrix' 1-sigma from it.
    Eigen::Matrix<double, 12, 12> C;
    C.topLeftCorner<9, 9>() = s.covariance;
    C.bottomLeftCorner<3, 9>() = K.topRows<3>() * s.covariance;
    C.topRightCorner<9, 3>() = C.bottomLeftCorner<3, 9>().transpose();
    C.bottomRightCorner<3, 3>() = al.covariance.topLeftCorner<3, 3>();
    Eigen::Matrix<double, 9, 12> G = Eigen::Matrix<double, 9, 12>::Zero();
    G.rightCols<9>() = aligned_matrix_jacobian(al.R_a_m, s.unaligned.matrix);
    const Eigen::Matrix<double, 9, 1> var = (G * C * G.transpose()).diagonal();
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c)
        s.model_matrix_sigma(i, c) = std::sqrt(std::max(0.0, var[3 * i + c]));
  }
  al.selection = still.empty() ? MagPairSelection::kNearGravity : MagPairSelection::kStillIntervals;
  al.gravity_tolerance = still.empty() ? o.align_gravity_tolerance : 0.0;
  add(s, DiagnosticCode::kAlignment, Severity::kNote,
      fmt::format("alignment: {} magnetometer samples paired with the accelerometer ({})",
                  al.samples, describe(al)),
      {{"samples", static_cast<double>(al.samples)}});
  s.model.matrix = al.R_a_m * s.unaligned.matrix;
  s.model.aligned_to_accelerometer = true;
  if (al.dip_spread_deg > 5.0)
    add(s, DiagnosticCode::kFieldDisturbed, Severity::kWarning,
        fmt::format("the dip angle varies by {:.1f} deg (1 sigma) over the paired samples: the "
                    "sensor was moving, or the field was disturbed; the alignment is uncertain",
                    al.dip_spread_deg),
        {{"dip_spread_deg", al.dip_spread_deg}});
  s.alignment = al;
  return s;
}

}  // namespace plumb::calib
