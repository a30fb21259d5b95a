#include "calib/gyro_motions.hpp"

#include <fmt/format.h>

#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/core/gaps.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace detail {
namespace {

using models::GyroModel;

// The log's temperature at sample `i` [degC], kNoTemperature without a temperature column.
double temp_at(const io::ImuLog& log, std::size_t i) {
  return log.has_temp() ? log.temp_c[i] : kNoTemperature;
}

// The rates of samples [begin, end] ready for integration, `correction` taken out.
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

std::optional<RateCorrection> RateCorrection::of(const models::GyroModel& model, AccelToFrameAt a) {
  if (!model.g_sensitive() && !model.temperature_compensated()) return std::nullopt;
  RateCorrection c;
  if (model.g_sensitive()) c.H = model.matrix.inverse() * model.g_sensitivity;
  c.accel_mps2 = std::move(a);
  c.beta = model.bias_temp;
  c.ref_temp_c = model.reference_temp_c;
  return c;
}

MotionRates prepare_rates(const io::ImuLog& log, std::size_t begin, std::size_t end,
                          const RateCorrection* correction) {
  return prepare(log, begin, end, correction);
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

Eigen::Matrix3d rad_matrix(const GyroModel& model) {
  return model.output_units == GyroUnits::kDegPerSecond ? Eigen::Matrix3d(model.matrix / kDegPerRad)
                                                        : model.matrix;
}

double predict_error_deg(const Motion& m, const GyroModel& model) {
  const Eigen::Vector3d pred =
      integrate_motion(m.data, rad_matrix(model), model.bias).conjugate() * m.g_from;
  return angle_deg(pred, m.g_to);
}

double total_cost(const std::vector<Motion>& motions, const Matrix9& M, const Eigen::Vector3d& b) {
  double c = 0;
  for (const auto& m : motions) {
    if (!m.info.used) continue;
    double r[3];
    MotionResidual3{&m.data, m.g_from, m.g_to}(M.data(), b.data(), r, nullptr, nullptr);
    c += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  }
  return c;
}

std::size_t used_count(const std::vector<Motion>& motions) {
  return static_cast<std::size_t>(
      std::count_if(motions.begin(), motions.end(), [](const Motion& m) { return m.info.used; }));
}

Diagnostic gyro_diagnostic(DiagnosticCode code, Severity severity, std::string message,
                           std::vector<std::pair<std::string, double>> values) {
  return {code, severity, Sensor::kGyro, std::move(message), std::move(values)};
}

Diagnostic left_out_warning(const MotionResidual& info) {
  std::vector<std::pair<std::string, double>> values{
      {"from_pose", static_cast<double>(info.from_pose + 1)},
      {"to_pose", static_cast<double>(info.to_pose + 1)},
      {"t_begin_s", info.t_begin_s},
      {"t_end_s", info.t_end_s}};
  switch (info.left_out) {
    case MotionLeftOut::kSaturated:
      values.emplace_back("saturated_samples", info.left_out_figure);
      break;
    case MotionLeftOut::kTimestampGap:
      values.emplace_back("gap_s", info.left_out_figure);
      break;
    case MotionLeftOut::kOutlier:
      values.emplace_back("residual_deg", info.left_out_figure);
      values.emplace_back("limit_deg", info.outlier_limit_deg);
      break;
    case MotionLeftOut::kNone:
      break;
  }
  return gyro_diagnostic(
      DiagnosticCode::kMotionLeftOut, Severity::kWarning,
      fmt::format("motion {} -> {} ({:.1f}-{:.1f} s) left out: {}", info.from_pose + 1,
                  info.to_pose + 1, info.t_begin_s, info.t_end_s, left_out_reason(info)),
      std::move(values));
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

}  // namespace

std::vector<Motion> make_motions(const io::ImuLog& log, const std::vector<detect::StillPose>& poses,
                                 const AccelToFrameAt& to_frame, const RateCorrection* correction) {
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
      m.info.left_out = MotionLeftOut::kSaturated;
      m.info.left_out_figure = static_cast<double>(nsat);
    } else if (kMotionGap.is_gap(worst_gap, median_step)) {
      m.info.used = false;
      m.info.left_out = MotionLeftOut::kTimestampGap;
      m.info.left_out_figure = worst_gap;
    }
    m.data = prepare(log, b, e, correction);
    motions.push_back(std::move(m));
  }
  return motions;
}

}  // namespace detail

std::string left_out_reason(const MotionResidual& m) {
  switch (m.left_out) {
    case MotionLeftOut::kNone:
      return {};
    case MotionLeftOut::kSaturated:
      return fmt::format("{} saturated gyro samples", static_cast<std::size_t>(m.left_out_figure));
    case MotionLeftOut::kTimestampGap:
      return fmt::format("a {:.3f} s gap in the timestamps", m.left_out_figure);
    case MotionLeftOut::kOutlier:
      return fmt::format("residual {:.2f} deg, over {:.2f} deg (bumped, or too fast?)",
                         m.left_out_figure, m.outlier_limit_deg);
  }
  return {};
}

using detail::make_motions;
using detail::predict_error_deg;
using detail::prepare_rates;
using detail::rad_matrix;
using detail::RateCorrection;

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
  return integrate_motion(prepare_rates(log, begin, end, corr ? &*corr : nullptr),
                          rad_matrix(model), model.bias);
}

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

}  // namespace plumb::calib
