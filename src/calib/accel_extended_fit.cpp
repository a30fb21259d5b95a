// The extended accelerometer models' fit on pose means: linear's nine parameters refined
// together with the extra terms (quadratic, asymmetric, temperature), by Ceres with automatic
// derivatives through models::AccelModel::apply; the held-out refits of a cross-validation by a
// small Levenberg–Marquardt of our own on the same functor.

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "calib/accel_fit_detail.hpp"
#include "calib/ceres_support.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib::detail {
namespace {

using models::AccelModel;
using models::AccelModelKind;

class NormFunctor {
 public:
  NormFunctor(AccelModelKind kind, const NormTerm& term, double width, double gravity)
      : kind_(kind), term_(term), width_(width), gravity_(gravity) {}
  template <typename T>
  bool operator()(T const* const* p, T* residual) const {
    const T* extra = models::extra_param_count(kind_) > 0 ? p[1] : nullptr;
    T out[3];
    AccelModel::apply<T>(kind_, p[0], extra, term_.mean.data(), term_.dtemp, width_, out);
    using std::sqrt;
    residual[0] =
        (sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]) - gravity_) / term_.sigma;
    return true;
  }

 private:
  AccelModelKind kind_;
  NormTerm term_;
  double width_, gravity_;
};

// Dimensionless scale of each parameter (as fit_accel's amplification): bias in g, scale
// relative, angles; q·g; α; β over the temperature span in g; κ over the span.
Eigen::VectorXd dimensionless(const AccelModel& m, double g, double span_k) {
  const int k = models::extra_param_count(m.kind);
  Eigen::VectorXd D(9 + k);
  for (int a = 0; a < 3; ++a) {
    D[a] = g / m.scale[a];
    D[3 + a] = m.scale[a];
    D[6 + a] = 1.0;
  }
  for (int a = 0; a < k; ++a) {
    switch (m.kind) {
      case AccelModelKind::kQuadratic:
        D[9 + a] = 1.0 / g;
        break;
      case AccelModelKind::kAsymmetric:
        D[9 + a] = 1.0;
        break;
      case AccelModelKind::kTemperature:
        D[9 + a] = a < 3 ? g / (m.scale[a] * span_k) : 1.0 / span_k;
        break;
      case AccelModelKind::kLinear:
        break;
    }
  }
  return D;
}

std::string separation_advice(AccelModelKind kind) {
  switch (kind) {
    case AccelModelKind::kQuadratic:
    case AccelModelKind::kAsymmetric:
      return "add poses between the axes (the cube's corners and edges), where the axes read "
             "a fraction of g";
    case AccelModelKind::kTemperature:
      return "record poses in many orientations while the temperature changes (start cold, "
             "let the sensor warm up through the poses)";
    case AccelModelKind::kLinear:
      break;
  }
  return "add poses in more varied orientations";
}

}  // namespace

std::vector<NormTerm> norm_terms(const std::vector<detect::StillPose>& poses,
                                 const AccelModel& model, const std::vector<double>& pose_sigma) {
  PLUMB_ENSURE(pose_sigma.size() == poses.size(), "norm_terms: one sigma per pose");
  std::vector<NormTerm> terms(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    terms[i].mean = poses[i].accel_mean_raw;
    terms[i].sigma = pose_sigma[i];
    terms[i].dtemp = model.needs_temperature() ? poses[i].temp_mean_c - model.reference_temp_c : 0;
  }
  return terms;
}

// A held-out refit: Levenberg–Marquardt in N = 9 + k parameters by hand, with forward-mode
// derivatives of the same NormFunctor. A cross-validation makes one refit per pose from the
// full fit's solution, converged in a few steps; building a Ceres problem for each cost more
// than its arithmetic. The same stopping rules as solve_norm's refits: a relative cost change
// under 1e-12, or a step under 1e-10 of the parameters.
template <int N>
NormSolve refit_norm(const std::vector<NormTerm>& terms, const AccelModel& start, double gravity,
                     int max_iterations) {
  using Jet = ceres::Jet<double, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  const AccelModelKind kind = start.kind;
  Vec x;
  x.template head<9>() = start.params();
  if constexpr (N > 9) x.template tail<N - 9>() = start.extra_params();
  std::vector<NormFunctor> f;
  for (const auto& t : terms)
    if (t.included) f.emplace_back(kind, t, start.asymmetry_width(), gravity);
  // The functor reads the extra block only for kinds that have one; the buffers are sized for
  // the largest (the temperature model's 6) so that no instantiation can read past them.
  constexpr int kMax = 15;
  static_assert(N <= kMax);
  auto cost_at = [&](const Vec& v) {
    double buf[kMax] = {};
    for (int i = 0; i < N; ++i) buf[i] = v[i];
    const double* p[2] = {buf, buf + 9};
    double c = 0, r;
    for (const auto& fi : f) {
      fi(p, &r);
      c += 0.5 * r * r;
    }
    return c;
  };
  // The normal equations of the weighted residuals at v: JᵀJ and Jᵀr.
  auto normal_equations = [&](const Vec& v, Eigen::Matrix<double, N, N>& A, Vec& g) {
    Jet vj[kMax];
    for (int i = 0; i < N; ++i) vj[i] = Jet(v[i], i);
    const Jet* pj[2] = {vj, vj + 9};
    A.setZero();
    g.setZero();
    for (const auto& fi : f) {
      Jet r;
      fi(pj, &r);
      A.template selfadjointView<Eigen::Lower>().rankUpdate(r.v);
      g += r.a * r.v;
    }
    A = A.template selfadjointView<Eigen::Lower>();
  };
  NormSolve out;
  double cost = cost_at(x), lambda = 1e-4;
  Eigen::Matrix<double, N, N> A;
  Vec g;
  for (int it = 0; it < max_iterations && !out.converged; ++it) {
    out.iterations = it + 1;
    normal_equations(x, A, g);
    // Raise the damping until a step lowers the cost; none does at the minimum (to rounding).
    bool stepped = false;
    for (; !stepped && lambda < 1e16; lambda *= 4) {
      Eigen::Matrix<double, N, N> D = A;
      D.diagonal() += lambda * A.diagonal();
      const Vec step = D.ldlt().solve(-g);
      const double c = cost_at(x + step);
      if (!(c < cost)) continue;
      stepped = true;
      out.converged = step.norm() <= 1e-10 * (x.norm() + 1e-10) || cost - c <= 1e-12 * cost;
      x += step;
      cost = c;
      lambda = std::max(lambda / 16, 1e-12);  // the loop's *4 follows
    }
    if (!stepped) out.converged = true;
  }
  out.model = start;
  out.model.bias = x.template segment<3>(0);
  out.model.scale = x.template segment<3>(3);
  out.model.nonorthogonality = x.template segment<3>(6);
  if constexpr (N > 9) out.model.set_extra_params(x.template tail<N - 9>());
  out.cost = cost;
  out.message = out.converged ? "converged" : "iteration limit";
  return out;
}

NormSolve solve_norm(const std::vector<NormTerm>& terms, const AccelModel& start, double gravity,
                     int max_iterations, bool want_jacobian, bool refit) {
  if (refit && !want_jacobian) switch (models::extra_param_count(start.kind)) {
      case 0:
        return refit_norm<9>(terms, start, gravity, max_iterations);
      case 3:
        return refit_norm<12>(terms, start, gravity, max_iterations);
      case 6:
        return refit_norm<15>(terms, start, gravity, max_iterations);
      default:
        break;
    }
  const AccelModelKind kind = start.kind;
  const int k = models::extra_param_count(kind);
  AccelModel::Params p = start.params();
  Eigen::VectorXd e = start.extra_params();
  ceres::Problem problem;
  std::vector<double*> blocks = {p.data()};
  if (k > 0) blocks.push_back(e.data());
  for (const auto& t : terms) {
    if (!t.included) continue;
    auto* cost = new ceres::DynamicAutoDiffCostFunction<NormFunctor, 4>(
        new NormFunctor(kind, t, start.asymmetry_width(), gravity));
    cost->AddParameterBlock(9);
    if (k > 0) cost->AddParameterBlock(k);
    cost->SetNumResiduals(1);
    problem.AddResidualBlock(cost, nullptr, blocks);
  }
  // A held-out refit starts at the whole fit's solution: looser tolerances suffice.
  const ceres::Solver::Options so =
      detail::lm_options(max_iterations, {refit ? 1e-12 : 1e-16, 1e-16, refit ? 1e-10 : 1e-14});
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  NormSolve out;
  out.model = start;
  out.model.bias = p.segment<3>(0);
  out.model.scale = p.segment<3>(3);
  out.model.nonorthogonality = p.segment<3>(6);
  out.model.set_extra_params(e);
  out.converged = cs.termination_type == ceres::CONVERGENCE;
  out.iterations = static_cast<int>(cs.iterations.size());
  out.message = cs.message;
  out.cost = cs.final_cost;
  if (want_jacobian) {
    out.jacobian = detail::dense_jacobian(problem, ceres::Problem::EvaluateOptions());
  }
  return out;
}

void refine_extended(const std::vector<detect::StillPose>& poses, const AccelFitOptions& options,
                     AccelFitSummary& s) {
  const AccelModelKind kind = options.model;
  const int k = models::extra_param_count(kind);
  const std::size_t n = poses.size();
  const double g = s.gravity;
  const std::string name(models::to_string(kind));
  AccelModel start = s.model;
  start.kind = kind;
  start.set_extra_params(Eigen::VectorXd::Zero(k));

  double span_k = 1.0;
  if (kind == AccelModelKind::kTemperature) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0;
    for (const auto& pose : poses) {
      if (!std::isfinite(pose.temp_mean_c))
        throw DataError("the temperature model needs a temperature column",
                        Remedy::kGiveTemperature);
      lo = std::min(lo, pose.temp_mean_c);
      hi = std::max(hi, pose.temp_mean_c);
      sum += pose.temp_mean_c;
    }
    span_k = hi - lo;
    if (!(span_k >= options.min_temp_span_k))
      throw DataError(fmt::format(
          "the pose temperatures span only {:.2f} K ({:.2f}-{:.2f} degC); the temperature model "
          "needs {:g} K or more: start recording cold and keep posing while the sensor warms up",
          span_k, lo, hi, options.min_temp_span_k));
    start.reference_temp_c = std::round(sum / static_cast<double>(n) * 10.0) / 10.0;
  }
  const int params = 9 + k;
  if (n < static_cast<std::size_t>(params) + 3)
    throw DataError(fmt::format(
        "{} poses for the {} model's {} parameters; it needs at least {} (record 20-40 poses)", n,
        name, params, params + 3));

  const auto terms = norm_terms(poses, start, s.pose_sigma);
  const NormSolve fit = solve_norm(terms, start, g, options.max_iterations, true);
  if (!fit.model.params().allFinite() || !fit.model.extra_params().allFinite() ||
      !(fit.model.scale.minCoeff() > 0))
    throw DataError(fmt::format("the {} fit diverged; the poses do not determine it", name));

  // Uncertainty and separability of the extra terms.
  const Eigen::MatrixXd& J = fit.jacobian;  // weighted
  Eigen::MatrixXd Jq = J;
  const Eigen::VectorXd D = dimensionless(fit.model, g, span_k);
  for (Eigen::Index r = 0; r < Jq.rows(); ++r)
    Jq.row(r) =
        J.row(r).cwiseProduct(D.transpose()) * (terms[static_cast<std::size_t>(r)].sigma / g);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jq, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  const bool singular = !(sv[params - 1] > 1e-12 * sv[0]);
  Eigen::MatrixXd cov_q = Eigen::MatrixXd::Zero(params, params);
  if (!singular)
    cov_q = svd.matrixV() * sv.cwiseInverse().cwiseAbs2().asDiagonal() * svd.matrixV().transpose();
  std::vector<std::string> weak;
  double worst = 0;
  for (int a = 0; a < k; ++a) {
    const double amp =
        singular ? std::numeric_limits<double>::infinity() : std::sqrt(cov_q(9 + a, 9 + a));
    worst = std::max(worst, amp);
    if (amp > options.warn_amplification) weak.emplace_back(models::extra_param_name(kind, a));
  }
  if (worst > options.max_amplification)
    throw DataError(
        fmt::format("the {} poses cannot separate the {} model's terms from bias and scale (weakly "
                    "determined: {}; noise amplified {:.3g}x); {}",
                    n, name, fmt::join(weak, ", "), worst, separation_advice(kind)));
  if (!weak.empty())
    s.diagnostics.push_back(
        {DiagnosticCode::kWeaklyDetermined,
         Severity::kWarning,
         Sensor::kAccel,
         fmt::format("{} model: weakly determined: {} (noise amplified {:.3g}x)", name,
                     fmt::join(weak, ", "), worst),
         {{"amplification", worst}}});

  const double dof = static_cast<double>(n) - params;
  s.chi2_per_dof = 2.0 * fit.cost / dof;
  const bool uniform =
      std::all_of(s.pose_sigma.begin(), s.pose_sigma.end(), [](double x) { return x == 1.0; });
  if (!uniform && !singular) {
    const Eigen::MatrixXd info = J.transpose() * J;
    const Eigen::MatrixXd cov = info.inverse() * std::max(1.0, s.chi2_per_dof);
    s.covariance = cov.topLeftCorner<9, 9>();
    s.sigma = s.covariance.diagonal().cwiseSqrt();
    s.extra_sigma = cov.diagonal().tail(k).cwiseSqrt();
  } else {
    s.extra_sigma = Eigen::VectorXd::Zero(k);
  }
  s.model = fit.model;
  s.status = fit.converged ? FitStatus::kConverged : FitStatus::kNoConvergence;
  s.iterations += fit.iterations;
  s.solver_message = fit.message;
  score_poses(s, poses);
  if (!fit.converged)
    s.diagnostics.push_back({DiagnosticCode::kNoConvergence,
                             Severity::kWarning,
                             Sensor::kAccel,
                             fmt::format("the {} fit did not converge: {}", name, fit.message),
                             {{"iterations", static_cast<double>(s.iterations)}}});
}

}  // namespace plumb::calib::detail
