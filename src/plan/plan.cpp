#include "plumb/plan/plan.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "calib/accel_fit_detail.hpp"
#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/rotation.hpp"
#include "plumb/core/stats.hpp"
#include "plumb/core/units.hpp"

namespace plumb::plan {
namespace {

using Params = models::AccelModel::Params;
using Row9 = Eigen::Matrix<double, 1, 9>;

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

namespace {

// The extended model's information at the nominal model, from the fit's own Jacobian
// (detail::solve_norm at a noise-free start, which is its solution).
void plan_extended(const AccelPlanOptions& o, const std::vector<double>& counts, double cap,
                   double sigma_sample, AccelPlan& plan) {
  using models::AccelModelKind;
  if (o.model == AccelModelKind::kTemperature)
    throw InputError(
        "the temperature model cannot be planned: its precision rests on the warm-up (how far and "
        "when the "
        "temperature moves), which the protocol does not give; plan the linear model and record "
        "from cold");
  const int k = models::extra_param_count(o.model);
  models::AccelModel m;
  m.kind = o.model;
  m.input_units = m.output_units =
      o.gravity == 1.0 ? AccelUnits::kG : AccelUnits::kMetersPerSecond2;
  std::vector<calib::detail::NormTerm> terms(plan.directions.size());
  for (std::size_t i = 0; i < terms.size(); ++i) {
    terms[i].mean = o.gravity * plan.directions[i];
    terms[i].sigma = sigma_sample / std::sqrt(std::max(1.0, std::min(counts[i], cap)));
  }
  const auto solve = calib::detail::solve_norm(terms, m, o.gravity, 1, true);
  const Eigen::MatrixXd& J = solve.jacobian;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  if (!(sv[sv.size() - 1] > 1e-12 * sv[0]))
    throw DataError(fmt::format(
        "the planned poses cannot separate the {} model's terms from bias and scale: add poses "
        "between the axes (the cube's corners and edges)",
        models::to_string(o.model)));
  const Eigen::MatrixXd cov =
      svd.matrixV() * sv.cwiseInverse().cwiseAbs2().asDiagonal() * svd.matrixV().transpose();
  plan.sigma = cov.diagonal().head<9>().cwiseSqrt();
  plan.covariance = cov.topLeftCorner<9, 9>();
  plan.extra_sigma = cov.diagonal().tail(k).cwiseSqrt();
  // Dimensionless, as fit_accel: q·g and α per unit of one pose's noise in g.
  const double scale = o.model == AccelModelKind::kQuadratic ? o.gravity : 1.0;
  plan.extra_amplification = plan.extra_sigma.maxCoeff() * scale / (plan.sigma_pose / o.gravity);
  if (plan.extra_amplification > o.max_amplification)
    throw DataError(fmt::format(
        "the planned poses hardly separate the {} model's terms (noise amplified {:.3g}x): add "
        "poses between the axes (the cube's corners and edges)",
        models::to_string(o.model), plan.extra_amplification));
  if (plan.extra_amplification > o.warn_amplification)
    plan.advice.push_back(fmt::format(
        "the {} terms are weakly determined (noise amplified {:.3g}x): add poses between the axes",
        models::to_string(o.model), plan.extra_amplification));
}

}  // namespace

AccelPlan plan_accel(const AccelPlanOptions& o) {
  require_valid(o, "plan options");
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
  const double cap = 2.0 * median(counts);
  const double sigma_sample = o.accel_noise_density * std::sqrt(o.rate_hz);
  plan.sigma_pose = sigma_sample / std::sqrt(plan.kept_s * o.rate_hz);
  plan.recording_s = start_s + static_cast<double>(n - 1) * o.hold_s;

  // Information at the nominal model: identity parameters, pose means g·u.
  Params p = models::AccelModel().params();
  p.segment<3>(3).setOnes();
  Eigen::MatrixXd Jw(n, 9), Jq(n, 9);
  Eigen::Matrix<double, 9, 1> D;  // p = D·q, q dimensionless (as in calib::fit_accel)
  D << g, g, g, 1, 1, 1, 1, 1, 1;
  for (std::size_t i = 0; i < n; ++i) {
    Row9 row;
    calib::accel_norm_residual(p, g * plan.directions[i], g, &row);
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
  if (o.model != models::AccelModelKind::kLinear) plan_extended(o, counts, cap, sigma_sample, plan);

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

bool GyroPlanOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!protocol.IsValid(error)) return false;
  if (!(gyro_noise_density > 0) || !std::isfinite(gyro_noise_density))
    return bad("gyroscope noise density must be positive");
  if (!(move_s > 0) || !std::isfinite(move_s)) return bad("move must be positive");
  if (!(direction_window_s > 0)) return bad("direction window must be positive");
  if (!(warn_factor > 1)) return bad("warn_factor must exceed 1");
  if (!(min_turn_fraction >= 0 && min_turn_fraction < 1))
    return bad("min_turn_fraction must be in [0, 1)");
  for (const auto& r : rotations)
    if (!r.allFinite()) return bad("rotations must be finite");
  return true;
}

const std::vector<std::string>& gyro_param_names() {
  static const std::vector<std::string> names = {"b_gx", "b_gy", "b_gz", "M_xx", "M_xy", "M_xz",
                                                 "M_yx", "M_yy", "M_yz", "M_zx", "M_zy", "M_zz"};
  return names;
}

Eigen::Vector3d shortest_rotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d a = from.normalized(), b = to.normalized();
  // R·b = a: about b × a by the angle between them.
  const Eigen::Vector3d axis = b.cross(a);
  const double s = axis.norm(), c = b.dot(a);
  if (s > 1e-9) return std::atan2(s, c) * axis / s;
  if (c > 0) return Eigen::Vector3d::Zero();
  // A half turn: about the sensor axis least along them, made perpendicular.
  Eigen::Index k = 0;
  a.cwiseAbs().minCoeff(&k);
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
  return kPi * (e - e.dot(a) * a).normalized();
}

Eigen::Matrix<double, 3, 12> gyro_motion_jacobian(const Eigen::Vector3d& g_from,
                                                  const Eigen::Vector3d& rotation, double move_s,
                                                  double before_s, double after_s,
                                                  MoveProfile profile) {
  const Eigen::Matrix3d R = exp_so3(rotation);
  const Eigen::Vector3d p = R.transpose() * g_from;  // the predicted gravity direction
  const Eigen::Matrix3d Jr = right_jacobian_so3(rotation);
  const Eigen::Matrix3d P = skew(p);
  // A rate error δω(t) turns the end pose by δθ = ∫ R(t, end)ᵀ·δω dt (on the right), and
  // r = ĝ_to − Exp(δθ)ᵀ·p changes by −[p]×·δθ. M: δω = δM·rotation/move during the move,
  // so δθ = J_r·δM·rotation. b: δω = −δb throughout, δθ = −(before·Rᵀ + move·J_r + after)·δb.
  Eigen::Matrix<double, 3, 12> J;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) J.col(3 * r + c) = -P * Jr.col(r) * rotation[c];
  // ∫ over the move of R(t, end)ᵀ = Exp(−(1 − s(τ))·rotation): J_r at a constant rate, else
  // composite Simpson over τ (the integrand is smooth; 64 intervals are exact to ~1e-9).
  Eigen::Matrix3d during = Jr;
  if (profile == MoveProfile::kMinimumJerk) {
    constexpr int kIntervals = 64;
    during.setZero();
    for (int k = 0; k <= kIntervals; ++k) {
      const double tau = static_cast<double>(k) / kIntervals;
      const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
      const double w = (k == 0 || k == kIntervals) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      during += w * exp_so3(-(1 - s) * rotation);
    }
    during /= 3.0 * kIntervals;
  }
  J.rightCols<3>() =
      P * (before_s * R.transpose() + move_s * during + after_s * Eigen::Matrix3d::Identity());
  return J;
}

namespace {

// The gravity direction ("up") of each of the n poses: the protocol's directions, else the
// default ones, cycled.
std::vector<Eigen::Vector3d> pose_directions(const AccelPlanOptions& pr, std::size_t n) {
  const std::vector<Eigen::Vector3d> pool =
      pr.directions.empty() ? default_plan_directions() : pr.directions;
  std::vector<Eigen::Vector3d> up(n);
  for (std::size_t i = 0; i < n; ++i) up[i] = pool[i % pool.size()].normalized();
  return up;
}

// Each motion's rotation: the shortest between consecutive gravity directions, or the ones
// given (one per motion).
std::vector<Eigen::Vector3d> motion_rotations(const GyroPlanOptions& o,
                                              const std::vector<Eigen::Vector3d>& up) {
  const std::size_t n = up.size(), m = n - 1;
  if (!o.rotations.empty()) {
    if (o.rotations.size() != m)
      throw DataError(fmt::format("{} rotations given for {} motions between {} poses",
                                  o.rotations.size(), m, n));
    return o.rotations;
  }
  std::vector<Eigen::Vector3d> rotations;
  for (std::size_t i = 0; i < m; ++i) rotations.push_back(shortest_rotation(up[i], up[i + 1]));
  return rotations;
}

// Times as the detector and the fit see them, and the noise of the gravity directions.
struct MotionTimes {
  double loss_s;             // the detector's window and trims, lost at each pose
  double kept_s;             // of each hold, once the detector has taken its losses
  double start_kept_s;       // of the still start
  double before_s, after_s;  // integrated before and after each move
  double dir_density;        // of a gravity direction [rad/√Hz] per axis
  double direction_window_s;

  // The data a pose end's gravity direction is taken from [s].
  double window_of(std::size_t pose) const {
    return std::min(direction_window_s, pose == 0 ? start_kept_s : kept_s);
  }
};

// Refuses holds the detector leaves too little of.
MotionTimes motion_times(const GyroPlanOptions& o) {
  const AccelPlanOptions& pr = o.protocol;
  const double loss_s = pr.detector.window_s + 2.0 * pr.detector.trim_s;
  const double kept_s = pr.hold_s - loss_s;
  const double start_s = pr.still_start_s > 0 ? pr.still_start_s : pr.hold_s;
  const double start_kept_s = start_s - loss_s;
  if (kept_s < pr.detector.min_pose_s || start_kept_s < pr.detector.min_pose_s)
    throw DataError(fmt::format(
        "a hold of {:g} s leaves {:.3g} s after the static detector's window and trims ({:g} s); "
        "hold each pose {:g} s or longer",
        std::min(pr.hold_s, start_s), std::min(kept_s, start_kept_s), loss_s,
        pr.detector.min_pose_s + loss_s));
  const double before_s = 0.5 * loss_s, after_s = 0.5 * loss_s;
  // Gravity directions: the accelerometer's mean over a window at each pose end.
  const double dir_density = pr.accel_noise_density / pr.gravity;  // [rad/√Hz] per axis
  return {loss_s, kept_s, start_kept_s, before_s, after_s, dir_density, o.direction_window_s};
}

// The stacked motions' Jacobian (3 rows a motion, 12 columns) and their residuals' noise
// covariance Sigma, the still start's bias error included unless the bias is fitted.
struct MotionSystem {
  Eigen::MatrixXd J, Sigma;
};

MotionSystem motion_system(const GyroPlanOptions& o, const std::vector<Eigen::Vector3d>& up,
                           const MotionTimes& t, double var_bias, GyroPlan& plan) {
  const std::size_t m = plan.motions;
  const double D = o.gyro_noise_density;
  const double dir_density = t.dir_density;
  const auto rows = static_cast<Eigen::Index>(3 * m);
  Eigen::MatrixXd J(rows, 12);
  Eigen::MatrixXd Sigma = Eigen::MatrixXd::Zero(rows, rows);
  std::vector<Eigen::Matrix3d> Pp(m), R(m);
  for (std::size_t i = 0; i < m; ++i) {
    const auto r0 = static_cast<Eigen::Index>(3 * i);
    J.middleRows<3>(r0) =
        gyro_motion_jacobian(up[i], plan.rotations[i], o.move_s, t.before_s, t.after_s, o.profile);
    R[i] = exp_so3(plan.rotations[i]);
    const Eigen::Vector3d p = R[i].transpose() * up[i];
    Pp[i] = Eigen::Matrix3d::Identity() - p * p.transpose();
    const double var_from = dir_density * dir_density / t.window_of(i);
    const double var_to = dir_density * dir_density / t.window_of(i + 1);
    Sigma.block<3, 3>(r0, r0) = (D * D * plan.integrated_s + var_from + var_to) * Pp[i];
    plan.turned_rad += plan.rotations[i].cwiseAbs();
  }
  // The two ends of pose i+1 share samples when it keeps less than two windows: the end of
  // motion i and the start of motion i+1 see the same noise, with opposite signs.
  for (std::size_t i = 0; i + 1 < m; ++i) {
    const double w = t.window_of(i + 1);
    const double overlap = std::max(0.0, 2 * w - t.kept_s);
    if (overlap <= 0) continue;
    const double c = dir_density * dir_density * overlap / (w * w);
    const auto r0 = static_cast<Eigen::Index>(3 * i);
    const Eigen::Matrix3d block = -c * Pp[i] * R[i + 1];
    Sigma.block<3, 3>(r0, r0 + 3) = block;
    Sigma.block<3, 3>(r0 + 3, r0) = block.transpose();
  }
  if (!o.fit_bias) Sigma += var_bias * J.rightCols<3>() * J.rightCols<3>().transpose();
  return {std::move(J), std::move(Sigma)};
}

// Identifiable? In comparable units: M dimensionless, b times the integration time. Refuses
// motions that leave a combination of the parameters `Jp` (the Jacobian's first np columns)
// free, naming the entries and the axes to rotate about.
void check_identifiable(const Eigen::MatrixXd& Jp, int np, const GyroPlanOptions& o,
                        const GyroPlan& plan) {
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(np);
  if (o.fit_bias) scale.tail<3>().setConstant(1.0 / plan.integrated_s);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jp * scale.asDiagonal(), Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const auto& names = gyro_param_names();
  const double tmax = plan.turned_rad.maxCoeff();
  if (sv[np - 1] > 1e-8 * sv[0]) return;
  const Eigen::VectorXd v = svd.matrixV().col(np - 1);
  std::vector<std::string> free;
  Eigen::Vector3d column_weight = Eigen::Vector3d::Zero();
  for (int k = 0; k < np; ++k) {
    if (std::abs(v[k]) > 0.2)
      free.push_back(names[static_cast<std::size_t>(k < 9 ? 3 + k : k - 9)]);
    if (k < 9) column_weight[k % 3] += v[k] * v[k];
  }
  Eigen::Index col = 0;
  column_weight.maxCoeff(&col);
  std::string what;
  for (int k = 0; k < 3; ++k)
    if (plan.turned_rad[k] < 1e-6 * std::max(tmax, 1e-12))
      what += fmt::format("{}rotate about {} at least once: the {} column of M is not pinned",
                          what.empty() ? "" : "; ", "xyz"[k], "xyz"[k]);
  if (what.empty())
    what = fmt::format("rotate about varied axes (the {} column of M is the least pinned)",
                       "xyz"[col]);
  throw DataError(
      fmt::format("the {} planned motions do not determine the gyroscope model (free: {}); {}",
                  plan.motions, fmt::join(free, ", "), what));
}

// Weak entries and advice.
void advise(const GyroPlanOptions& o, const MotionTimes& t, GyroPlan& plan) {
  const std::size_t m = plan.motions;
  const auto& names = gyro_param_names();
  const double tmax = plan.turned_rad.maxCoeff();
  std::vector<double> ms(plan.sigma.data() + 3, plan.sigma.data() + 12);
  const double med = median(ms);
  for (int k = 0; k < 9; ++k)
    if (plan.sigma[3 + k] > o.warn_factor * med)
      plan.weak_parameters.push_back(names[static_cast<std::size_t>(3 + k)]);
  for (int k = 0; k < 3; ++k)
    if (plan.turned_rad[k] < o.min_turn_fraction * tmax)
      plan.advice.push_back(fmt::format(
          "the planned rotations turn little about {} ({:.0f} deg in all, against {:.0f} deg "
          "about the most turned axis): the {} column of M is weakly pinned; rotate about {} "
          "more",
          "xyz"[k], plan.turned_rad[k] * kDegPerRad, tmax * kDegPerRad, "xyz"[k], "xyz"[k]));
  if (!plan.weak_parameters.empty())
    plan.advice.push_back(fmt::format(
        "weakly determined: {} (1-sigma over {:g}x the median entry's); add rotations that "
        "turn about the axes of their columns",
        fmt::join(plan.weak_parameters, ", "), o.warn_factor));
  if (m < 12)
    plan.advice.push_back(fmt::format(
        "only {} motions for 9 parameters; 20 or more rotations about varied axes are better", m));
  const double dir_pair = std::sqrt(2.0) * plan.sigma_direction_rad;
  plan.advice.push_back(
      plan.sigma_angle_rad >= dir_pair
          ? fmt::format(
                "per motion the gyro's angle random walk ({:.3g} mrad over {:.3g} s) outweighs the "
                "gravity directions' noise ({:.3g} mrad): quicker moves or more motions shrink "
                "the M sigmas (as sqrt(move + {:g} s) and 1/sqrt(motions))",
                1e3 * plan.sigma_angle_rad, plan.integrated_s, 1e3 * dir_pair, t.loss_s)
          : fmt::format(
                "per motion the gravity directions' noise ({:.3g} mrad) outweighs the gyro's "
                "angle random walk ({:.3g} mrad over {:.3g} s): more motions shrink the M sigmas "
                "(as 1/sqrt(motions)); longer holds do not (the fit takes one second at each "
                "pose end)",
                1e3 * dir_pair, 1e3 * plan.sigma_angle_rad, plan.integrated_s));
  if (!o.fit_bias)
    plan.advice.push_back(fmt::format(
        "the bias is the still start's mean over {:.3g} s kept: a longer still start shrinks "
        "its sigma as 1/sqrt(still start), and its share of the M sigmas",
        t.start_kept_s));
}

}  // namespace

GyroPlan plan_gyro(const GyroPlanOptions& o) {
  require_valid(o, "plan options");
  const AccelPlanOptions& pr = o.protocol;
  const auto n = static_cast<std::size_t>(pr.poses);
  if (n < 5)
    throw DataError(fmt::format(
        "{} poses give {} motions; the gyroscope fit needs 4 or more (20 or more rotations "
        "about varied axes are better)",
        n, n > 0 ? n - 1 : 0));
  const std::vector<Eigen::Vector3d> up = pose_directions(pr, n);
  GyroPlan plan;
  plan.motions = n - 1;
  plan.rotations = motion_rotations(o, up);

  const MotionTimes t = motion_times(o);
  plan.integrated_s = o.move_s + t.before_s + t.after_s;
  const double D = o.gyro_noise_density;
  plan.sigma_angle_rad = D * std::sqrt(plan.integrated_s);
  plan.sigma_direction_rad = t.dir_density / std::sqrt(t.window_of(1));
  const double var_bias = D * D / t.start_kept_s;  // the still start's mean, per axis
  const MotionSystem sys = motion_system(o, up, t, var_bias, plan);

  const int np = o.fit_bias ? 12 : 9;
  const Eigen::MatrixXd Jp = sys.J.leftCols(np);
  check_identifiable(Jp, np, o, plan);
  const Eigen::MatrixXd A = (Jp.transpose() * Jp).inverse();
  plan.covariance = A * Jp.transpose() * sys.Sigma * Jp * A;
  for (int k = 0; k < 9; ++k) plan.sigma[3 + k] = std::sqrt(plan.covariance(k, k));
  for (int k = 0; k < 3; ++k)
    plan.sigma[k] = o.fit_bias ? std::sqrt(plan.covariance(9 + k, 9 + k)) : std::sqrt(var_bias);
  advise(o, t, plan);
  return plan;
}

}  // namespace plumb::plan
