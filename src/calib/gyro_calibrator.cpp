#include "plumb/calib/gyro_calibrator.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "calib/ceres_support.hpp"
#include "calib/gyro_choice_detail.hpp"
#include "plumb/calib/motion_integration.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/gaps.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace {

using models::GyroModel;

// What a g-sensitive gyroscope reads because of the specific force: H·a, with H = M⁻¹·G in raw
// units per m/s² and a the calibrated accelerometer reading of the same sample.
// A bias linear in temperature adds beta·(T − ref) [raw units], taken out the same way.
// The log's temperature at sample `i` [degC], kNoTemperature without a temperature column.
double temp_at(const io::ImuLog& log, std::size_t i) {
  return log.has_temp() ? log.temp_c[i] : kNoTemperature;
}

struct RateCorrection {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  // raw accel at its temperature [degC] -> m/s²
  std::function<Eigen::Vector3d(const Eigen::Vector3d&, double)> accel_mps2;
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();  // raw units per K
  double ref_temp_c = 0.0;

  // The correction for the model's g-sensitivity and temperature drift; unset when it has
  // neither.
  static std::optional<RateCorrection> of(
      const models::GyroModel& model,
      std::function<Eigen::Vector3d(const Eigen::Vector3d&, double)> a) {
    if (!model.g_sensitive() && !model.temperature_compensated()) return std::nullopt;
    RateCorrection c;
    if (model.g_sensitive()) c.H = model.matrix.inverse() * model.g_sensitivity;
    c.accel_mps2 = std::move(a);
    c.beta = model.bias_temp;
    c.ref_temp_c = model.reference_temp_c;
    return c;
  }
};

MotionRates prepare(const io::ImuLog& log, std::size_t begin, std::size_t end,
                    const RateCorrection* correction) {
  const auto& t = log.t_s;
  const std::size_t n = log.size();
  // The rates this motion's steps and their cubics touch, with the g-sensitive part removed.
  const std::size_t lo = begin >= 1 ? begin - 1 : 0, hi = std::min(n, end + 2);
  std::vector<Eigen::Vector3d> w(log.gyro_raw.begin() + static_cast<std::ptrdiff_t>(lo),
                                 log.gyro_raw.begin() + static_cast<std::ptrdiff_t>(hi));
  if (correction && !correction->H.isZero(0.0))
    for (std::size_t i = lo; i < hi; ++i)
      w[i - lo] -= correction->H * correction->accel_mps2(log.accel_raw[i], temp_at(log, i));
  if (correction && !correction->beta.isZero(0.0)) {
    PLUMB_ENSURE(log.has_temp(), "a temperature-compensated gyro bias needs the temperature");
    for (std::size_t i = lo; i < hi; ++i)
      w[i - lo] -= correction->beta * (log.temp_c[i] - correction->ref_temp_c);
  }
  const std::vector<double> tt(t.begin() + static_cast<std::ptrdiff_t>(lo),
                               t.begin() + static_cast<std::ptrdiff_t>(hi));
  return motion_rates(tt, w, begin - lo, end - lo);
}

// One motion's residual and its Jacobians (plumb/calib/motion_integration.hpp).
struct MotionResidual3 {
  const MotionRates* rates;
  Eigen::Vector3d g_from, g_to;  // unit gravity directions in the accelerometer frame

  void operator()(const double* M9, const double* b, double* r, double* J_M, double* J_b) const {
    gravity_residual(*rates, M9, b, g_from, g_to, r, J_M, J_b);
  }
};

// A motion's residual and its Jacobian in M and b at one point (M, b): the last the fit
// evaluated with both. A fit that starts where its sibling ended (the same M, the same held
// bias) finds its first Jacobian here, and the covariance at the end of a fit its last.
struct MotionJacobian {
  bool valid = false;
  double M[9], b[3], r[3], J_M[27], J_b[9];

  [[nodiscard]] bool at(const double* M9, const double* b3) const {
    return valid && std::equal(M9, M9 + 9, M) && std::equal(b3, b3 + 3, b);
  }
  void evaluate(const MotionResidual3& eval, const double* M9, const double* b3) {
    eval(M9, b3, r, J_M, J_b);
    std::copy(M9, M9 + 9, M);
    std::copy(b3, b3 + 3, b);
    valid = true;
  }
};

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

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

struct Motion {
  MotionResidual info;
  MotionRates data;
  Eigen::Vector3d g_from, g_to;
  // Written while a fit evaluates (each motion's by its own residual block only).
  mutable MotionJacobian jacobian;
};

// The model's M in rad/s per raw unit (the cost works in rad/s; a deg/s model is converted).
Eigen::Matrix3d rad_matrix(const GyroModel& model) {
  return model.output_units == GyroUnits::kDegPerSecond ? Eigen::Matrix3d(model.matrix / kDegPerRad)
                                                        : model.matrix;
}

double predict_error_deg(const Motion& m, const GyroModel& model) {
  const Eigen::Vector3d pred =
      integrate_motion(m.data, rad_matrix(model), model.bias).conjugate() * m.g_from;
  return angle_deg(pred, m.g_to);
}

double total_cost(const std::vector<Motion>& motions, const Eigen::Matrix<double, 9, 1>& M,
                  const Eigen::Vector3d& b) {
  double c = 0;
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    double r[3];
    MotionResidual3{&m.data, m.g_from, m.g_to}(M.data(), b.data(), r, nullptr, nullptr);
    c += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  }
  return c;
}

// Runs of 3 or more samples pinned at an axis's extreme value: the sensor's range was hit. Two
// passes over the log: the extremes of every axis, then the runs at them.
std::vector<bool> saturated_samples(const std::vector<Eigen::Vector3d>& w) {
  const std::size_t n = w.size();
  std::vector<bool> sat(n, false);
  if (n < 3) return sat;
  Eigen::Vector3d lo = w[0], hi = w[0];
  for (const auto& v : w) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // Per axis and extreme (low, high): where the current run at it began, or n for none.
  std::size_t run_begin[3][2] = {{n, n}, {n, n}, {n, n}};
  auto close = [&sat](std::size_t begin, std::size_t end) {
    if (end - begin >= 3)
      for (std::size_t a = begin; a < end; ++a) sat[a] = true;
  };
  for (std::size_t i = 0; i <= n; ++i)
    for (int k = 0; k < 3; ++k)
      for (int x = 0; x < 2; ++x) {
        const bool at = i < n && w[i][k] == (x == 0 ? lo[k] : hi[k]);
        std::size_t& b = run_begin[k][x];
        if (at && b == n) b = i;
        if (!at && b != n) {
          close(b, i);
          b = n;
        }
      }
  return sat;
}

}  // namespace

bool GyroCalibrationOptions::IsValid(std::string* error) const {
  if (choose_model && !choice.IsValid(error)) return false;
  if (output_units == GyroUnits::kCounts) {
    if (error) *error = "gyro output units must be rad/s or deg/s";
    return false;
  }
  if (!(outlier_factor > 1)) {
    if (error) *error = "outlier_factor must exceed 1";
    return false;
  }
  return true;
}

Eigen::Quaterniond integrate_rotation(const io::ImuLog& log, std::size_t begin, std::size_t end,
                                      const models::GyroModel& model,
                                      const AccelToFrameAt& accel_mps2) {
  PLUMB_ENSURE(end < log.size() && begin <= end, "integrate_rotation: range out of the log");
  PLUMB_ENSURE(!model.g_sensitive() || (accel_mps2 && log.has_accel()),
               "integrate_rotation: a g-sensitive model needs the calibrated accelerometer");
  if (model.temperature_compensated() && !log.has_temp())
    throw InputError(fmt::format(
        "{}: the gyroscope's bias follows the temperature: the log needs its temperature column",
        log.source));
  const auto corr = RateCorrection::of(model, accel_mps2);
  return integrate_motion(prepare(log, begin, end, corr ? &*corr : nullptr), rad_matrix(model),
                          model.bias);
}

namespace {

// The calibrated mean accelerometer reading over [a, e), at the mean temperature of those
// samples (NaN without a temperature column).
Eigen::Vector3d accel_mean(const io::ImuLog& log, std::size_t a, std::size_t e,
                           const AccelToFrameAt& to_frame) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  double temp = 0;
  for (std::size_t i = a; i < e; ++i) {
    m += log.accel_raw[i];
    if (log.has_temp()) temp += log.temp_c[i];
  }
  const auto n = static_cast<double>(e - a);
  return to_frame(m / n, log.has_temp() ? temp / n : std::nan(""));
}

std::vector<Motion> make_motions(const io::ImuLog& log, const std::vector<detect::StillPose>& poses,
                                 const AccelToFrameAt& to_frame,
                                 const RateCorrection* correction = nullptr) {
  std::vector<Motion> motions;
  const auto second = static_cast<std::size_t>(std::max(1.0, log.rate_hz));
  const auto sat = saturated_samples(log.gyro_raw);
  // Median step, to spot gaps inside a motion.
  const double median_step = median_step_s(log.t_s, 5000);
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) {
    Motion m;
    const std::size_t b = poses[i].range.end - 1, e = poses[i + 1].range.begin;
    m.info.from_pose = i;
    m.info.to_pose = i + 1;
    m.info.t_begin_s = log.t_s[b];
    m.info.t_end_s = log.t_s[e];
    // Gravity where the motion leaves pose i and where it reaches pose i+1.
    const auto& last = poses[i].parts.back();
    const auto& first = poses[i + 1].parts.front();
    m.g_from =
        accel_mean(log, last.end - std::min(second, last.size()), last.end, to_frame).normalized();
    m.g_to = accel_mean(log, first.begin, first.begin + std::min(second, first.size()), to_frame)
                 .normalized();
    double worst_gap = 0;
    std::size_t nsat = 0;
    for (std::size_t k = b; k < e; ++k) {
      worst_gap = std::max(worst_gap, log.t_s[k + 1] - log.t_s[k]);
      nsat += sat[k] ? 1 : 0;
    }
    if (nsat > 0) {
      m.info.used = false;
      m.info.left_out_because = fmt::format("{} saturated gyro samples", nsat);
    } else if (kMotionGap.is_gap(worst_gap, median_step)) {
      m.info.used = false;
      m.info.left_out_because = fmt::format("a {:.3f} s gap in the timestamps", worst_gap);
    }
    m.data = prepare(log, b, e, correction);
    motions.push_back(std::move(m));
  }
  return motions;
}

// The still poses' mean raw rates against their calibrated specific force, rate_p = b + H·a_p,
// by least squares (every pose counts once: the pose means scatter by the bias instability
// more than by white noise, which the sample counts would suggest). Earth's rotation
// (7.3e-5 rad/s) rides on every pose; it is far below what MEMS g-sensitivity reaches.
struct PoseRateFit {
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();        // raw units per m/s²
  Eigen::Matrix3d H_sigma = Eigen::Matrix3d::Zero();  // 1-sigma of H
  Eigen::Vector3d b_sigma = Eigen::Vector3d::Zero();
  double ss_constant = 0.0, ss_linear = 0.0;  // raw units², over all axes
  std::size_t poses = 0;
  bool determined = false;  // gravity spread over all three axes
};

PoseRateFit fit_pose_rates(
    const std::vector<detect::StillPose>& poses,
    const std::function<Eigen::Vector3d(const Eigen::Vector3d&, double)>& mps2) {
  PoseRateFit f;
  f.poses = poses.size();
  if (poses.size() < 5) return f;
  Eigen::MatrixXd X(static_cast<Eigen::Index>(poses.size()), 4);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(poses.size()), 3);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    X(r, 0) = 1.0;
    X.block<1, 3>(r, 1) = mps2(poses[i].accel_mean_raw, poses[i].temp_mean_c).transpose();
    Y.row(r) = poses[i].gyro_mean_raw.transpose();
  }
  const Eigen::Matrix4d XtX = X.transpose() * X;
  // Poses with gravity along one or two axes only leave H's other columns free.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(
      XtX.block<3, 3>(1, 1) - XtX.block<3, 1>(1, 0) * XtX.block<1, 3>(0, 1) / XtX(0, 0));
  f.determined = es.eigenvalues().minCoeff() > 1e-3 * es.eigenvalues().maxCoeff();
  const Eigen::RowVector3d mean = Y.colwise().mean();
  f.ss_constant = (Y.rowwise() - mean).squaredNorm();
  if (!f.determined) return f;
  const Eigen::Matrix4d inv = XtX.inverse();
  const Eigen::Matrix<double, 4, 3> C = inv * X.transpose() * Y;  // rows: b, then Hᵀ
  f.b = C.row(0).transpose();
  f.H = C.bottomRows<3>().transpose();
  const Eigen::MatrixXd R = Y - X * C;
  f.ss_linear = R.squaredNorm();
  const double dof = static_cast<double>(poses.size()) - 4.0;
  for (int axis = 0; axis < 3; ++axis) {
    const double s2 = R.col(axis).squaredNorm() / std::max(1.0, dof);
    f.b_sigma[axis] = std::sqrt(s2 * inv(0, 0));
    for (int c = 0; c < 3; ++c) f.H_sigma(axis, c) = std::sqrt(s2 * inv(1 + c, 1 + c));
  }
  return f;
}

// Bias against temperature, from the still intervals: the still start in 5 s pieces and
// every later pose, each a point (mean temperature, mean rate − H·a, the g-sensitive part out
// when H is known), fitted by a line per axis. Unset without a temperature column, with fewer
// than 3 points or a span under 0.5 K.
std::optional<BiasTemperatureLine> bias_temperature_line(
    const io::ImuLog& log, const detect::SampleRange& ss,
    const std::vector<detect::StillPose>& poses, const RateCorrection* correction) {
  if (!log.has_temp()) return std::nullopt;
  std::vector<std::pair<double, Eigen::Vector3d>> pts;
  auto add_range = [&](std::size_t a, std::size_t e) {
    if (e <= a) return;
    double tc = 0;
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    for (std::size_t i = a; i < e; ++i) {
      tc += log.temp_c[i];
      w += log.gyro_raw[i];
      if (correction && !correction->H.isZero(0.0))
        w -= correction->H * correction->accel_mps2(log.accel_raw[i], log.temp_c[i]);
    }
    pts.emplace_back(tc / static_cast<double>(e - a), w / static_cast<double>(e - a));
  };
  const auto piece = static_cast<std::size_t>(std::max(1.0, 5.0 * log.rate_hz));
  for (std::size_t a = ss.begin; a + piece <= ss.end; a += piece) add_range(a, a + piece);
  for (std::size_t i = 1; i < poses.size(); ++i)
    for (const auto& r : poses[i].parts) add_range(r.begin, r.end);
  double lo = 1e300, hi = -1e300, mean_t = 0;
  for (const auto& p : pts) {
    lo = std::min(lo, p.first);
    hi = std::max(hi, p.first);
    mean_t += p.first;
  }
  if (pts.size() < 3 || hi - lo < 0.5) return std::nullopt;
  mean_t /= static_cast<double>(pts.size());
  BiasTemperatureLine line;
  line.ref_temp_c = std::round(mean_t * 10.0) / 10.0;
  line.span_c = hi - lo;
  line.points = pts.size();
  double sxx = 0, sx = 0;
  Eigen::Vector3d sxy = Eigen::Vector3d::Zero(), sy = Eigen::Vector3d::Zero();
  for (const auto& [tc, w] : pts) {
    sx += tc - line.ref_temp_c;
    sxx += (tc - line.ref_temp_c) * (tc - line.ref_temp_c);
    sxy += (tc - line.ref_temp_c) * w;
    sy += w;
  }
  const double n = static_cast<double>(pts.size());
  const double det = n * sxx - sx * sx;
  line.slope = (n * sxy - sx * sy) / det;
  line.bias_at_ref = (sxx * sy - sx * sxy) / det;
  // 1-sigma from the scatter about the line (the points scatter by bias instability more than
  // by white noise, so the residual, not the sample counts, sets it).
  Eigen::Vector3d ss_res = Eigen::Vector3d::Zero();
  for (const auto& [tc, w] : pts)
    ss_res += (w - line.bias_at_ref - line.slope * (tc - line.ref_temp_c)).cwiseAbs2();
  const Eigen::Vector3d s2 = ss_res / std::max(1.0, n - 2.0);
  line.slope_sigma = (s2 * n / det).cwiseSqrt();
  line.bias_sigma = (s2 * sxx / det).cwiseSqrt();
  return line;
}

}  // namespace

std::vector<double> gravity_prediction_errors_deg(const io::ImuLog& log,
                                                  const std::vector<detect::StillPose>& poses,
                                                  const AccelToFrame& to_frame,
                                                  const models::GyroModel& model,
                                                  double frame_to_mps2) {
  return gravity_prediction_errors_deg(
      log, poses,
      AccelToFrameAt([&to_frame](const Eigen::Vector3d& raw, double) { return to_frame(raw); }),
      model, frame_to_mps2);
}

std::vector<double> gravity_prediction_errors_deg(const io::ImuLog& log,
                                                  const std::vector<detect::StillPose>& poses,
                                                  const AccelToFrameAt& to_frame,
                                                  const models::GyroModel& model,
                                                  double frame_to_mps2) {
  if (model.g_sensitive() && !log.has_accel())
    throw InputError(fmt::format(
        "{}: the gyroscope calibration is g-sensitive and needs the accelerometer columns",
        log.source));
  if (model.temperature_compensated() && !log.has_temp())
    throw InputError(fmt::format(
        "{}: the gyroscope's bias follows the temperature: the log needs its temperature column",
        log.source));
  const auto corr = RateCorrection::of(
      model, [&to_frame, frame_to_mps2](const Eigen::Vector3d& raw, double temp_c) {
        return Eigen::Vector3d(to_frame(raw, temp_c) * frame_to_mps2);
      });
  std::vector<double> out;
  for (const auto& m : make_motions(log, poses, to_frame, corr ? &*corr : nullptr))
    out.push_back(predict_error_deg(m, model));
  return out;
}

GyroCalibration calibrate_gyro(const io::ImuLog& log, const AccelCalibration& accel,
                               const GyroCalibrationOptions& options) {
  require_valid(options, "gyroscope options");
  // Every refusal names the log (the accelerometer's do already).
  try {
    if (options.choose_model && (options.choice.vary_g_sensitivity ||
                                 (options.choice.vary_bias && !options.bias_temperature)))
      return detail::choose_gyro_model(log, accel, options);
    return detail::calibrate_gyro_one(log, accel, options, nullptr);
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
}

namespace {

using Matrix9 = Eigen::Matrix<double, 9, 1>;

// The units of the raw rates: the options', else the log's, else counts (noted: the scale is
// then found from the data).
GyroUnits gyro_input_units(const io::ImuLog& log, const GyroCalibrationOptions& options,
                           std::vector<std::string>& notes) {
  const GyroUnits in_units = options.input_units ? *options.input_units
                             : log.gyro_units    ? *log.gyro_units
                                                 : GyroUnits::kCounts;
  if (!options.input_units && !log.gyro_units)
    notes.push_back("gyroscope units: treated as counts (scale found from the data)");
  return in_units;
}

// The gyro bias [raw units] and its 1-sigma, as the fit holds them (unless it refines them).
struct BiasEstimate {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
};

// Bias: the mean of the still start.
BiasEstimate still_start_bias(const io::ImuLog& log, const detect::SampleRange& ss) {
  BiasEstimate bias;
  for (std::size_t i = ss.begin; i < ss.end; ++i) bias.value += log.gyro_raw[i];
  bias.value /= static_cast<double>(ss.size());
  for (std::size_t i = ss.begin; i < ss.end; ++i)
    bias.sigma += (log.gyro_raw[i] - bias.value).cwiseAbs2();
  bias.sigma = (bias.sigma / static_cast<double>(ss.size() * ss.size())).cwiseSqrt();
  return bias;
}

// The g-sensitive model: the bias and H from the still poses' rates, and the correction that
// takes H·a out of every rate. Refused when the poses leave H undetermined.
void model_g_sensitivity(const PoseRateFit& pr, std::size_t poses, const AccelToFrameAt& mps2,
                         BiasEstimate& bias, std::optional<RateCorrection>& correction) {
  if (!pr.determined)
    throw DataError(fmt::format(
        "the g-sensitive gyroscope model needs still poses with gravity along every axis "
        "({} poses, {}): hold each axis up and down at least once",
        poses, pr.poses < 5 ? "fewer than 5" : "gravity spans fewer than 3 axes"));
  bias.value = pr.b;
  bias.sigma = pr.b_sigma;
  correction = RateCorrection{pr.H, mps2};
}

// The bias linear in temperature: the line's slope joins the correction (every rate is
// corrected at its own temperature) and the bias is the line's at its reference. Refused
// without a temperature column or when the still intervals span too little temperature.
void model_bias_temperature(const io::ImuLog& log, const std::optional<BiasTemperatureLine>& line,
                            const GyroCalibrationOptions& options, const AccelToFrameAt& mps2,
                            BiasEstimate& bias, std::optional<RateCorrection>& correction) {
  if (!log.has_temp())
    throw about(log.source,
                DataError("a gyroscope bias that follows the temperature needs a temperature "
                          "column",
                          Remedy::kGiveTemperature));
  if (!line || line->span_c < options.min_temp_span_k)
    throw about(log.source,
                DataError(fmt::format(
                    "the still intervals span only {:.2f} K; a gyroscope bias that follows the "
                    "temperature needs {:g} K or more: start recording cold and let the sensor "
                    "warm up",
                    line ? line->span_c : 0.0, options.min_temp_span_k)));
  if (!correction) correction = RateCorrection{Eigen::Matrix3d::Zero(), mps2};
  correction->beta = line->slope;
  correction->ref_temp_c = line->ref_temp_c;
  // The bias at the reference: the line's, the g-sensitive part already out of its points.
  bias.value = line->bias_at_ref;
  bias.sigma = line->bias_sigma;
}

// How many motions the fit uses.
std::size_t used_count(const std::vector<Motion>& motions) {
  return static_cast<std::size_t>(
      std::count_if(motions.begin(), motions.end(), [](const Motion& m) { return m.info.used; }));
}

// The warning for a motion left out, before the fit or as an outlier.
std::string left_out_warning(const MotionResidual& info) {
  return fmt::format("motion {} -> {} ({:.1f}-{:.1f} s) left out: {}", info.from_pose + 1,
                     info.to_pose + 1, info.t_begin_s, info.t_end_s, info.left_out_because);
}

// A warning for every motion left out before the fit; refused with fewer than 4 usable.
void check_usable_motions(const std::vector<Motion>& motions, std::size_t poses,
                          std::vector<std::string>& warnings) {
  for (const auto& m : motions)
    if (!m.info.used) warnings.push_back(left_out_warning(m.info));
  if (used_count(motions) < 4) {
    std::string why;
    for (const auto& m : motions)
      if (!m.info.used)
        why += fmt::format("; motion {} -> {} left out: {}", m.info.from_pose + 1,
                           m.info.to_pose + 1, m.info.left_out_because);
    throw DataError(fmt::format(
        "only {} usable motions between {} still poses; need at least 4 (12 or more for a firm "
        "gyroscope fit): rotate the sensor between every pose, within the gyro's range{}",
        used_count(motions), poses, why));
  }
}

// M = s·diag(signs), in rad/s per input unit.
Matrix9 scaled_signs(double s, const Eigen::Vector3d& sg) {
  Matrix9 M = Matrix9::Zero();
  M[0] = s * sg[0];
  M[4] = s * sg[1];
  M[8] = s * sg[2];
  return M;
}

// The rotation angle [rad] that turns g_from into g_to about the unit axis n, in the sense of
// the motion cost (g_to = Rᵀ·g_from, R turning by the angle about n), in [0, 2π), and the
// weight of that angle: the product of the two directions' components across n (an axis near
// gravity leaves the angle undetermined). A fixed-axis view of the motion.
std::pair<double, double> angle_about(const Eigen::Vector3d& n, const Eigen::Vector3d& g_from,
                                      const Eigen::Vector3d& g_to) {
  const Eigen::Vector3d pf = g_from - g_from.dot(n) * n, pt = g_to - g_to.dot(n) * n;
  const double turned = -std::atan2(n.dot(pf.cross(pt)), pf.dot(pt));
  return {turned < 0 ? turned + 2 * M_PI : turned, pf.norm() * pt.norm()};
}

// The scale for the signs `sg` in closed form: each motion's raw rates, integrated, point
// along the axis it turned about (signs applied) and their length times the scale is the angle
// it turned; the angle is read off the two gravity directions about that axis. The weighted
// median of the per-motion ratios, robust to motions that did not turn about one axis.
// Unset when no motion turns about an axis away from gravity.
std::optional<double> closed_form_scale(const std::vector<Motion>& motions,
                                        const Eigen::Vector3d& bias, const Eigen::Vector3d& sg) {
  std::vector<std::pair<double, double>> ratios;  // (rad per raw unit·s, weight)
  double total = 0;
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    const Eigen::Vector3d v = sg.cwiseProduct(m.data.w_integral - m.data.duration_s * bias);
    if (!(v.norm() > 0)) continue;
    const auto [angle, weight] = angle_about(v.normalized(), m.g_from, m.g_to);
    if (!(weight > 1e-3)) continue;
    ratios.emplace_back(angle / v.norm(), weight);
    total += weight;
  }
  if (ratios.empty()) return std::nullopt;
  std::sort(ratios.begin(), ratios.end());
  double acc = 0;
  for (const auto& [r, w] : ratios)
    if ((acc += w) >= 0.5 * total) return r > 0 ? std::optional<double>(r) : std::nullopt;
  return std::nullopt;
}

// The scale-only model's cost over the used motions at scale `s`, with its first derivative
// and Gauss–Newton curvature in s, from one integration per motion.
struct ScalePass {
  double cost = 0, jtj = 0, jtr = 0;
};
ScalePass scale_pass(const std::vector<Motion>& motions, const Eigen::Vector3d& bias,
                     const Eigen::Vector3d& sg, double s) {
  ScalePass p;
  const Eigen::Matrix3d dM = sg.asDiagonal();  // dM/ds
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    const MotionTurn t = integrate_motion_along(m.data, s * dM, bias, dM);
    const Eigen::Vector3d pred = t.q.conjugate() * m.g_from, r = m.g_to - pred;
    const Eigen::Vector3d ds = -pred.cross(t.turn);  // −[p]×·δθ
    p.cost += r.squaredNorm();
    p.jtj += ds.squaredNorm();
    p.jtr += ds.dot(r);
  }
  return p;
}

// The scale that minimises the scale-only model's cost over all used motions, from `s`:
// Gauss–Newton in s, a step that raises the cost halved; the same minimum the golden-section
// search of earlier versions found (to 1e-10 in s rather than its 7e-6).
double refine_scale(const std::vector<Motion>& motions, const Eigen::Vector3d& bias,
                    const Eigen::Vector3d& sg, double s) {
  double best_s = s, best_cost = std::numeric_limits<double>::infinity(), step = 0;
  for (int it = 0; it < 60; ++it) {
    const ScalePass p = scale_pass(motions, bias, sg, s);
    if (!(p.cost <= best_cost)) {  // the last step went too far
      step *= 0.5;
      if (std::abs(step) <= 1e-10 * best_s) break;
      s = best_s + step;
      continue;
    }
    best_s = s;
    best_cost = p.cost;
    if (!(p.jtj > 0)) break;
    // Steps of more than half the scale are cut: the cost is far from quadratic there.
    step = std::clamp(-p.jtr / p.jtj, -0.5 * s, 0.5 * s);
    if (std::abs(step) <= 1e-10 * s) break;
    // A step this small is taken without a pass to confirm it: the cost is quadratic in s
    // there, and the next step would be below 1e-14 of s.
    if (std::abs(step) <= 1e-7 * s) return s + step;
    s += step;
  }
  return best_s;
}

// The scale-only start's coarse search over all eight sign sets, each with the scales `of` it
// gives, on a dozen motions: the best (signs, scale); scale 0 when none is finite.
template <typename ScalesOf>
std::pair<Eigen::Vector3d, double> best_signs_and_scale(const std::vector<Motion>& probe,
                                                        const Eigen::Vector3d& bias, ScalesOf of) {
  double best_cost = std::numeric_limits<double>::infinity();
  std::pair<Eigen::Vector3d, double> best{Eigen::Vector3d::Ones(), 0.0};
  for (int code = 0; code < 8; ++code) {
    const Eigen::Vector3d sg((code & 1) ? -1 : 1, (code & 2) ? -1 : 1, (code & 4) ? -1 : 1);
    for (const double s : of(sg)) {
      const double c = total_cost(probe, scaled_signs(s, sg), bias);
      if (c < best_cost) {
        best_cost = c;
        best = {sg, s};
      }
    }
  }
  return best;
}

// Start: M = s·diag(signs) in rad/s per input unit. The signs are the set (of eight) whose
// closed-form scale predicts a dozen motions best; the scale is then refined on all of them.
// When no sign set gives a closed-form scale (no motion turns away from gravity's axis), the
// coarse search of old picks them: s over ten decades in quarter decades.
Matrix9 initial_matrix(const std::vector<Motion>& motions, const Eigen::Vector3d& bias) {
  std::vector<Motion> probe;
  for (const auto& m : motions)
    if (m.info.used && probe.size() < 12) probe.push_back(m);
  auto [signs, s] = best_signs_and_scale(probe, bias, [&](const Eigen::Vector3d& sg) {
    const auto cf = closed_form_scale(motions, bias, sg);
    return cf ? std::vector<double>{*cf} : std::vector<double>{};
  });
  if (!(s > 0))
    std::tie(signs, s) = best_signs_and_scale(probe, bias, [](const Eigen::Vector3d&) {
      std::vector<double> grid;
      for (double e = -7; e <= 3; e += 0.25) grid.push_back(std::pow(10.0, e));
      return grid;
    });
  return scaled_signs(refine_scale(motions, bias, signs, s), signs);
}

// A gyro model in the output units from M in rad/s per input unit and the bias.
struct ModelOf {
  double unit;  // output units per rad/s
  GyroUnits input_units, output_units;
  GyroModel operator()(const Matrix9& Mrad, const Eigen::Vector3d& b) const {
    GyroModel m;
    m.bias = b;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.matrix(r, c) = Mrad[3 * r + c] * unit;
    m.input_units = input_units;
    m.output_units = output_units;
    return m;
  }
  // M in rad/s per input unit, row-major, of a model in the output units.
  [[nodiscard]] Matrix9 params(const GyroModel& m) const {
    Matrix9 M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M[3 * r + c] = m.matrix(r, c) / unit;
    return M;
  }
};

// Sets out.initial (the scale-and-signs start) and returns the "before" model: the start, or
// the identity when the raw rates are in physical units.
GyroModel start_models(const ModelOf& model_of, const Matrix9& best_M, const Eigen::Vector3d& bias,
                       GyroCalibration& out) {
  out.initial = model_of(best_M, bias);
  GyroModel before = out.initial;
  out.before_model = "scale only";
  if (model_of.input_units != GyroUnits::kCounts) {
    const double f = gyro_factor(model_of.input_units, GyroUnits::kRadPerSecond);
    before = model_of(scaled_signs(f, Eigen::Vector3d::Ones()), bias);
    out.before_model = "identity";
  }
  return before;
}

// Excitation: how much the motions turn about each axis.
void warn_weak_excitation(const std::vector<Motion>& motions, const Matrix9& best_M,
                          const Eigen::Vector3d& bias, std::vector<std::string>& warnings) {
  Eigen::Vector3d turned = Eigen::Vector3d::Zero();
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    const Eigen::AngleAxisd turn(integrate_motion(m.data, matrix_of(best_M.data()), bias));
    turned += (turn.angle() * turn.axis()).cwiseAbs();
  }
  for (int k = 0; k < 3; ++k)
    if (turned[k] < 0.15 * turned.maxCoeff())
      warnings.push_back(fmt::format(
          "the motions turn little about the {} axis ({:.0f} deg in all, against {:.0f} deg about "
          "the most turned axis): the gyroscope's {} column is weakly determined; add rotations "
          "about {}",
          "xyz"[k], turned[k] * kDegPerRad, turned.maxCoeff() * kDegPerRad, "xyz"[k], "xyz"[k]));
}

// The Levenberg–Marquardt fit of M (and b) to the used motions, and its covariance: the
// state the fit carries from its first solve to its second, once outlying motions are left
// out.
struct MotionFit {
  MotionFit(const std::vector<Motion>& motions, const GyroCalibrationOptions& options,
            const Eigen::Vector3d& bias_sigma, double unit, const Matrix9& M_start,
            const Eigen::Vector3d& b_start, int threads)
      : motions(motions),
        options(options),
        bias_sigma(bias_sigma),
        unit(unit),
        threads(threads),
        M(M_start),
        b(b_start) {}

  // Solves from the current M and b; adds the iterations and sets the 1-sigma in `out`.
  void solve(GyroCalibration& out) {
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
        detail::lm_options(options.max_iterations, {1e-10, 1e-10, 1e-10}, ceres::DENSE_QR, threads);
    ceres::Solve(so, &problem, &summary);
    out.iterations += static_cast<int>(summary.iterations.size());
    set_sigma(out);
  }

  // Gauss–Newton covariance, scaled by the residual variance. Each motion's residual is
  // the difference of two unit vectors, nearly perpendicular to gravity: two degrees of
  // freedom of its three. A bias held at the still start's mean carries its own error into
  // M: (JᵀJ)⁻¹Jᵀ·J_b·Σ_b·J_bᵀ·J(JᵀJ)⁻¹ is added (checked by GyroUncertainty.*).
  void set_sigma(GyroCalibration& out) {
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
        if (options.fit_bias)
          for (int k = 0; k < 3; ++k) out.sigma[k] = std::sqrt(std::max(0.0, cov(9 + k, 9 + k)));
      }
    }
  }

  const std::vector<Motion>& motions;
  const GyroCalibrationOptions& options;
  const Eigen::Vector3d& bias_sigma;
  const double unit;  // output units per rad/s
  const int threads;  // for each solve's evaluations
  Matrix9 M;
  Eigen::Vector3d b;
  ceres::Solver::Summary summary;
  // At the last solve's M and b (bias columns last), 3 rows per used motion; and the residuals.
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd residuals;
};

// Leaves out the motions whose error at the fit (`residuals`: 3 rows per used motion) exceeds
// outlier_factor times the median (and 2 deg), while more than 6 remain, each with a warning;
// returns how many.
std::size_t drop_outlying_motions(std::vector<Motion>& motions, const Eigen::VectorXd& residuals,
                                  const GyroCalibrationOptions& options,
                                  std::vector<std::string>& warnings) {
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
      m.info.left_out_because = fmt::format(
          "residual {:.2f} deg, over {:.2f} deg (bumped, or too fast?)", errs[k - 1], limit);
      warnings.push_back(left_out_warning(m.info));
      ++dropped;
    }
  }
  return dropped;
}

// The fitted model, with what was found outside the motion fit: the bias line's slope (and
// its bias sigma when the bias was not refined) and the g-sensitivity G = M·H.
void set_fitted_model(const MotionFit& fit, const ModelOf& model_of,
                      const std::optional<BiasTemperatureLine>& line, const PoseRateFit& pr,
                      bool corrected, const GyroCalibrationOptions& options, GyroCalibration& out) {
  out.converged = fit.summary.termination_type == ceres::CONVERGENCE;
  out.message = fit.summary.message;
  if (!fit.M.allFinite())
    throw DataError("the gyroscope fit diverged; the motions do not determine it");
  out.model = model_of(fit.M, fit.b);
  out.bias_fitted = options.fit_bias;
  if (options.bias_temperature) {
    out.model.bias_temp = line->slope;
    out.model.reference_temp_c = line->ref_temp_c;
    out.bias_temp_sigma = line->slope_sigma;
    if (!options.fit_bias) out.sigma.head<3>() = line->bias_sigma;
  }
  if (corrected && options.g_sensitive) {
    out.model.g_sensitivity = out.model.matrix * pr.H;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        out.g_sensitivity_sigma(r, c) =
            out.model.matrix.row(r).cwiseAbs2().dot(pr.H_sigma.col(c).cwiseAbs2());
    out.g_sensitivity_sigma = out.g_sensitivity_sigma.cwiseSqrt();
  }
}

// The evidence on g-sensitivity, in output units (the scale is known now).
void report_pose_rates(const PoseRateFit& pr, const GyroCalibrationOptions& options,
                       GyroCalibration& out) {
  const double to_out = out.model.matrix.diagonal().cwiseAbs().mean();
  const double n = static_cast<double>(pr.poses);
  GyroCalibration::PoseRates p;
  p.poses = pr.poses;
  p.spread_constant = std::sqrt(pr.ss_constant / std::max(1.0, 3 * n)) * to_out;
  if (pr.determined) {
    p.spread_linear = std::sqrt(pr.ss_linear / std::max(1.0, 3 * n)) * to_out;
    const double dof = 3 * n - 12;
    if (dof > 0 && pr.ss_linear > 0)
      p.f_statistic = ((pr.ss_constant - pr.ss_linear) / 9) / (pr.ss_linear / dof);
  }
  out.pose_rates = p;
  // F(9, 3n−12) beyond 10 is far past chance (its 99.9 % point is below 4 for 30 poses);
  // flag it when g explains most of the spread, so the effect is worth modelling.
  if (!options.g_sensitive && pr.determined && p.f_statistic > 10 &&
      p.spread_linear < 0.5 * p.spread_constant)
    out.warnings.push_back(fmt::format(
        "the gyroscope's still-pose means vary with orientation ({:.3g} {} RMS across {} poses, "
        "{:.3g} {} once a g-sensitivity is taken out): the gyro looks g-sensitive; the "
        "g-sensitive model takes it out",
        p.spread_constant, to_string(options.output_units), p.poses, p.spread_linear,
        to_string(options.output_units)));
}

// Each used motion's error predicted by the fit without it, indexed like `motions` (NaN for
// the others). The fit without motion j is one Gauss–Newton step from the full fit θ:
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

// Every motion's gravity-prediction error before and after and its rotation into out.motions,
// and the RMS errors over the used motions.
void score_motions(const io::ImuLog& log, const std::vector<detect::StillPose>& poses,
                   const AccelToFrameAt& to_frame, bool corrected, const GyroModel& before,
                   const GyroCalibration* sibling, const std::vector<Motion>* as_read,
                   std::vector<Motion>& motions, GyroCalibration& out) {
  // The "before" figure is of the plain scale-only model on the rates as read (`as_read`, or
  // made here): a sibling's (the same start on the same motions) when there is one.
  const std::vector<Motion> made_here = corrected && !sibling && !as_read
                                            ? make_motions(log, poses, to_frame)
                                            : std::vector<Motion>{};
  const std::vector<Motion>& plain = as_read ? *as_read : made_here;
  std::vector<double> before_err, after_err;
  const Eigen::Matrix3d M = rad_matrix(out.model);
  for (std::size_t i = 0; i < motions.size(); ++i) {
    auto& m = motions[i];
    m.info.residual_before_deg = sibling ? sibling->motions[i].residual_before_deg
                                         : predict_error_deg(corrected ? plain[i] : m, before);
    const Eigen::Quaterniond q = integrate_motion(m.data, M, out.model.bias);
    m.info.residual_after_deg = angle_deg(q.conjugate() * m.g_from, m.g_to);
    m.info.rotation_deg = Eigen::AngleAxisd(q).angle() * kDegPerRad;
    if (m.info.used) {
      before_err.push_back(m.info.residual_before_deg);
      after_err.push_back(m.info.residual_after_deg);
    }
    out.motions.push_back(m.info);
  }
  out.motions_used = after_err.size();
  out.rms_before_deg = rms(before_err);
  out.rms_after_deg = rms(after_err);
}

}  // namespace

struct detail::GyroFitMotions {
  std::vector<Motion> motions;  // as made and checked, before the fit left any out
  Matrix9 M;                    // where the fit ended
};

struct detail::GyroStart {
  std::vector<Motion> motions;  // of the rates as read, as made and checked
  Matrix9 M;                    // the scale-only start on them
};

namespace {

// Gives the start another fit waits for, or null if this fit ends (fails) before it has one.
struct StartGiver {
  explicit StartGiver(std::promise<std::shared_ptr<const detail::GyroStart>>* p) : promise(p) {}
  std::promise<std::shared_ptr<const detail::GyroStart>>* promise;
  void give(std::shared_ptr<const detail::GyroStart> start) {
    if (promise) promise->set_value(std::move(start));
    promise = nullptr;
  }
  StartGiver(const StartGiver&) = delete;
  StartGiver& operator=(const StartGiver&) = delete;
  ~StartGiver() { give(nullptr); }
};

}  // namespace

GyroCalibration detail::calibrate_gyro_one(const io::ImuLog& log, const AccelCalibration& accel,
                                           const GyroCalibrationOptions& options,
                                           std::vector<double>* held_out_deg,
                                           const GyroShare& share) {
  StartGiver giver{share.start_out};
  const GyroCalibration* const sibling = share.sibling;
  const GyroFitMotions* const sibling_motions = share.sibling_motions;
  if (!log.has_gyro()) throw InputError(fmt::format("{}: no gyroscope columns", log.source));
  GyroCalibration out;
  const GyroUnits in_units = gyro_input_units(log, options, out.notes);
  const auto& ss = accel.still_start.range;
  BiasEstimate bias = still_start_bias(log, ss);

  const models::AccelModel& am = accel.fit.model;
  // Gravity directions at the accelerometer's temperature (a temperature model's bias drift
  // turns them by milliradians over a warm-up).
  const AccelToFrameAt to_frame = [&am](const Eigen::Vector3d& raw, double temp_c) {
    return am.apply(raw, temp_c);
  };
  const double frame_to_mps2 = accel_factor(am.output_units, AccelUnits::kMetersPerSecond2);
  const auto mps2 = [&am, frame_to_mps2](const Eigen::Vector3d& raw, double temp_c) {
    return Eigen::Vector3d(am.apply(raw, temp_c) * frame_to_mps2);
  };

  // g-sensitivity: the still poses' mean rates against gravity. Always looked at (a gyro that
  // reads differently in every orientation is worth a warning); modelled on request.
  const PoseRateFit pr = fit_pose_rates(accel.poses, mps2);
  std::optional<RateCorrection> correction;
  if (options.g_sensitive) model_g_sensitivity(pr, accel.poses.size(), mps2, bias, correction);
  const auto line =
      bias_temperature_line(log, ss, accel.poses, correction ? &*correction : nullptr);
  if (options.bias_temperature) model_bias_temperature(log, line, options, mps2, bias, correction);
  std::vector<Motion> motions = sibling_motions ? sibling_motions->motions
                                                : make_motions(log, accel.poses, to_frame,
                                                               correction ? &*correction : nullptr);
  check_usable_motions(motions, accel.poses.size(), out.warnings);
  std::vector<Motion> as_made = share.made ? motions : std::vector<Motion>{};

  const ModelOf model_of{options.output_units == GyroUnits::kDegPerSecond ? kDegPerRad : 1.0,
                         in_units, options.output_units};
  // The start: a sibling's, another fit's on the rates as read, or found here.
  const std::shared_ptr<const GyroStart> given =
      share.start_in.valid() && !sibling ? share.start_in.get() : nullptr;
  const Matrix9 best_M = sibling ? model_of.params(sibling->initial)
                         : given ? given->M
                                 : initial_matrix(motions, bias.value);
  if (!correction && !sibling)
    giver.give(std::make_shared<const GyroStart>(GyroStart{motions, best_M}));
  const GyroModel before = start_models(model_of, best_M, bias.value, out);
  warn_weak_excitation(motions, best_M, bias.value, out.warnings);

  // Levenberg–Marquardt (from the sibling's M when given), then once more without outlying
  // motions.
  const Matrix9 M0 = sibling_motions ? sibling_motions->M
                     : sibling       ? model_of.params(sibling->model)
                                     : best_M;
  MotionFit fit(motions, options, bias.sigma, model_of.unit, M0, bias.value, share.solver_threads);
  fit.solve(out);
  if (drop_outlying_motions(motions, fit.residuals, options, out.warnings) > 0) fit.solve(out);
  set_fitted_model(fit, model_of, line, pr, correction.has_value(), options, out);
  report_pose_rates(pr, options, out);
  score_motions(log, accel.poses, to_frame, correction.has_value(), before, sibling,
                given ? &given->motions : nullptr, motions, out);
  if (held_out_deg) *held_out_deg = held_out_errors(motions, fit, model_of);
  if (!out.converged)
    out.warnings.push_back("the gyroscope fit did not converge: " + fit.summary.message);
  if (out.motions_used < 12)
    out.warnings.push_back(fmt::format(
        "only {} motions for 9 parameters; 20 or more rotations about varied axes are better",
        out.motions_used));

  if (line) out.bias_vs_temperature = *line;
  if (share.made) {
    for (std::size_t i = 0; i < motions.size(); ++i) as_made[i].jacobian = motions[i].jacobian;
    *share.made = std::make_shared<const GyroFitMotions>(GyroFitMotions{std::move(as_made), fit.M});
  }
  return out;
}

}  // namespace plumb::calib
