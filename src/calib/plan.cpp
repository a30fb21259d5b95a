#include "plumb/calib/plan.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::calib {
namespace {

using Params = models::AccelModel::Params;
using Row9 = Eigen::Matrix<double, 1, 9>;

double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

bool AccelPlanOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (poses < 1) return bad("poses must be positive");
  if (!(hold_s > 0)) return bad("hold must be positive");
  if (!detector.IsValid(error)) return false;
  if (!(still_start_s >= 0)) return bad("still start must not be negative");
  if (!(rate_hz > 0)) return bad("rate must be positive");
  if (!(accel_noise_density > 0)) return bad("accelerometer noise density must be positive");
  if (!(gravity > 0)) return bad("gravity must be positive");
  if (!(max_amplification > warn_amplification)) return bad("max_amplification must exceed warn");
  for (const auto& d : directions)
    if (!(d.norm() > 0) || !d.allFinite()) return bad("directions must be finite and non-zero");
  return true;
}

const std::vector<std::string>& accel_param_names() {
  static const std::vector<std::string> names = {"b_x", "b_y",  "b_z",  "s_x", "s_y",
                                                 "s_z", "t_yx", "t_zx", "t_zy"};
  return names;
}

std::vector<Eigen::Vector3d> default_plan_directions() {
  std::vector<Eigen::Vector3d> d = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                    {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  // Corners: opposite pairs interleaved, so the first few already mix every pair of axes.
  for (const Eigen::Vector3d& c :
       {Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, -1, -1),
        Eigen::Vector3d(-1, 1, 1), Eigen::Vector3d(-1, 1, -1), Eigen::Vector3d(1, -1, 1),
        Eigen::Vector3d(-1, -1, 1), Eigen::Vector3d(1, 1, -1)})
    d.push_back(c.normalized());
  for (const Eigen::Vector3d& e :
       {Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, 0, 1),
        Eigen::Vector3d(-1, 0, -1), Eigen::Vector3d(0, 1, 1), Eigen::Vector3d(0, -1, -1),
        Eigen::Vector3d(1, -1, 0), Eigen::Vector3d(-1, 1, 0), Eigen::Vector3d(1, 0, -1),
        Eigen::Vector3d(-1, 0, 1), Eigen::Vector3d(0, 1, -1), Eigen::Vector3d(0, -1, 1)})
    d.push_back(e.normalized());
  return d;
}

std::vector<Eigen::Vector3d> parse_plan_directions(const std::string& text,
                                                   const std::string& source) {
  std::vector<Eigen::Vector3d> out;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    Eigen::Vector3d d;
    std::string rest;
    if (!(fields >> rest)) continue;  // blank
    fields.clear();
    fields.str(line);
    if (!(fields >> d[0] >> d[1] >> d[2]) || (fields >> rest) || !d.allFinite() || !(d.norm() > 0))
      throw InputError(fmt::format("{}:{}: expected a non-zero direction 'x y z', got '{}'", source,
                                   number, line));
    out.push_back(d);
  }
  if (out.empty()) throw InputError(fmt::format("{}: no directions", source));
  return out;
}

AccelPlan plan_accel(const AccelPlanOptions& o) {
  std::string why;
  PLUMB_ENSURE(o.IsValid(&why), why);
  const auto& names = accel_param_names();
  const double g = o.gravity;
  const auto n = static_cast<std::size_t>(o.poses);
  const std::vector<Eigen::Vector3d> pool =
      o.directions.empty() ? default_plan_directions() : o.directions;
  AccelPlan plan;
  for (std::size_t i = 0; i < n; ++i) plan.directions.push_back(pool[i % pool.size()].normalized());

  // Coverage and distinct orientations, judged as fit_accel judges them.
  for (int k = 0; k < 3; ++k)
    for (int sgn : {+1, -1}) {
      double best = -1;
      for (const auto& u : plan.directions) best = std::max(best, sgn * u[k]);
      if (best < std::cos(55.0 / kDegPerRad))
        plan.missing_orientations.push_back(
            fmt::format("{} near {}g", "xyz"[k], sgn > 0 ? "+" : "-"));
    }
  const std::string add_missing =
      plan.missing_orientations.empty()
          ? std::string("poses in more varied orientations")
          : fmt::format("poses with {}", fmt::join(plan.missing_orientations, ", "));
  if (n < 9)
    throw DataError(fmt::format(
        "{} poses cannot determine the 9 accelerometer parameters; plan 9 or more (15-40 "
        "give a residual to judge the fit by)",
        n));
  {
    std::vector<Eigen::Vector3d> reps;
    const double cmax = std::cos(o.distinct_angle_deg / kDegPerRad);
    for (const auto& u : plan.directions)
      if (std::none_of(reps.begin(), reps.end(), [&](const auto& r) { return r.dot(u) > cmax; }))
        reps.push_back(u);
    plan.distinct_orientations = reps.size();
    if (reps.size() < 9)
      throw DataError(fmt::format(
          "the {} poses hold only {} distinct orientations ({:g} deg apart); 9 are needed; add {}",
          n, reps.size(), o.distinct_angle_deg, add_missing));
  }

  // Weights as fit_accel sets them: σ_i = (per-sample σ along gravity)/√n_i, the sample count
  // capped at twice the median. At the identity model the direction w is unit, so the
  // per-sample σ along it is density·√rate on every pose.
  // Samples kept: the detector drops its window and the trims from every still interval.
  const double loss_s = o.detector.window_s + 2.0 * o.detector.trim_s;
  plan.kept_s = o.hold_s - loss_s;
  if (plan.kept_s < o.detector.min_pose_s)
    throw DataError(fmt::format(
        "a hold of {:g} s leaves {:.3g} s after the static detector's window and trims ({:g} s); "
        "it keeps poses of {:g} s or more: hold each pose {:g} s or longer (3 s or more is better)",
        o.hold_s, plan.kept_s, loss_s, o.detector.min_pose_s, o.detector.min_pose_s + loss_s));
  const double start_s = o.still_start_s > 0 ? o.still_start_s : o.hold_s;
  std::vector<double> counts(n, plan.kept_s * o.rate_hz);
  counts[0] = std::max(0.0, start_s - loss_s) * o.rate_hz;
  const double cap = 2.0 * median_of(counts);
  const double sigma_sample = o.accel_noise_density * std::sqrt(o.rate_hz);
  plan.sigma_pose = sigma_sample / std::sqrt(plan.kept_s * o.rate_hz);
  plan.recording_s = start_s + static_cast<double>(n - 1) * o.hold_s;

  // Information at the nominal model: identity parameters, pose means g·u.
  Params p = models::AccelModel().params();
  p.segment<3>(3).setOnes();
  Eigen::MatrixXd Jw(n, 9), Jq(n, 9);
  Eigen::Matrix<double, 9, 1> D;  // p = D·q, q dimensionless (as in fit_accel)
  D << g, g, g, 1, 1, 1, 1, 1, 1;
  for (std::size_t i = 0; i < n; ++i) {
    Row9 row;
    accel_norm_residual(p, g * plan.directions[i], g, &row);
    const double sigma_i = sigma_sample / std::sqrt(std::max(1.0, std::min(counts[i], cap)));
    Jw.row(static_cast<Eigen::Index>(i)) = row / sigma_i;
    Jq.row(static_cast<Eigen::Index>(i)) = row.cwiseProduct(D.transpose()) / g;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jq, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  const bool singular = !(sv[8] > 1e-12 * sv[0]);
  plan.condition_number =
      singular ? std::numeric_limits<double>::infinity() : (sv[0] * sv[0]) / (sv[8] * sv[8]);
  Eigen::Matrix<double, 9, 1> amp;
  if (singular) {
    amp.setConstant(std::numeric_limits<double>::infinity());
  } else {
    const Eigen::MatrixXd V = svd.matrixV();
    const Eigen::MatrixXd cq = V * sv.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose();
    amp = cq.diagonal().cwiseSqrt();
  }
  plan.worst_amplification = amp.maxCoeff();
  for (int k = 0; k < 9; ++k)
    if (amp[k] > o.warn_amplification) plan.weak_parameters.push_back(names[k]);
  if (plan.worst_amplification > o.max_amplification)
    throw DataError(fmt::format(
        "the {} planned poses do not determine the accelerometer model (weakly determined: {}; "
        "noise amplified {:.3g}x); add {}",
        n, fmt::join(plan.weak_parameters, ", "), plan.worst_amplification, add_missing));

  const Eigen::Matrix<double, 9, 9> info = Jw.transpose() * Jw;
  plan.covariance = info.inverse();
  plan.sigma = plan.covariance.diagonal().cwiseSqrt();

  if (!plan.weak_parameters.empty())
    plan.advice.push_back(fmt::format("weakly determined: {} (noise amplified {:.3g}x); add {}",
                                      fmt::join(plan.weak_parameters, ", "),
                                      plan.worst_amplification, add_missing));
  else if (!plan.missing_orientations.empty())
    plan.advice.push_back(fmt::format("no pose with {}; add some for a firmer fit",
                                      fmt::join(plan.missing_orientations, ", ")));
  if (n < 12)
    plan.advice.push_back(fmt::format(
        "{} poses leave {} degrees of freedom to judge the fit by; plan 15 or more", n, n - 9));
  plan.advice.push_back(fmt::format(
      "every sigma scales with the noise density and as 1/sqrt(kept hold): holding each pose "
      "{:g} s instead of {:g} s halves them",
      4 * plan.kept_s + loss_s, o.hold_s));
  return plan;
}

}  // namespace plumb::calib
