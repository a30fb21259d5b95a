// The gyroscope problem: what every candidate model's fit needs from the log and the
// accelerometer calibration, found once.

#include <fmt/format.h>

#include <future>

#include "calib/gyro_problem_data.hpp"
#include "calib/gyro_start.hpp"
#include "plumb/core/error.hpp"

namespace plumb::calib {
namespace {

using detail::BiasEstimate;
using detail::GyroRates;
using detail::RateCorrection;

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

// Whether a model of each g-sensitivity may be fitted with `options`.
bool may_fit(const GyroCalibrationOptions& options, bool g_sensitive) {
  return (options.choose_model && options.choice.vary_g_sensitivity) ||
         options.g_sensitive == g_sensitive;
}

// The rates of the model with g-sensitivity `g`: H·a out of them (from the still poses' rates;
// left unprepared when the poses leave H undetermined, which the fit refuses), the bias line
// with H·a out of its points, and with a bias linear in temperature its slope out too, the bias
// the line's at its reference.
GyroRates rates_of(const io::ImuLog& log, const AccelCalibration& accel, const GyroProblem::Data& d,
                   bool g, bool bias_temperature) {
  const models::AccelModel& am = accel.fit.model;
  const AccelToFrameAt to_frame = [&am](const Eigen::Vector3d& raw, double temp_c) {
    return am.apply(raw, temp_c);
  };
  const double frame_to_mps2 = accel_factor(am.output_units, AccelUnits::kMetersPerSecond2);
  // Copied by the correction, which outlives this call: the model by value.
  const AccelToFrameAt mps2 = [am, frame_to_mps2](const Eigen::Vector3d& raw, double temp_c) {
    return Eigen::Vector3d(am.apply(raw, temp_c) * frame_to_mps2);
  };
  GyroRates r;
  r.bias = d.still_bias;
  if (g) {
    if (!d.pose_rates.determined) return r;
    r.correction = RateCorrection{d.pose_rates.H, mps2};
    r.bias = {d.pose_rates.b, d.pose_rates.b_sigma};
  }
  r.prepared = true;
  const auto& ss = accel.still_start.range;
  r.line =
      detail::bias_temperature_line(log, ss, accel.poses, r.correction ? &*r.correction : nullptr);
  if (bias_temperature && r.line) {
    if (!r.correction) r.correction = RateCorrection{Eigen::Matrix3d::Zero(), mps2};
    r.correction->beta = r.line->slope;
    r.correction->ref_temp_c = r.line->ref_temp_c;
    r.bias = {r.line->bias_at_ref, r.line->bias_sigma};
  }
  if (r.correction) r.motions = detail::make_motions(log, accel.poses, to_frame, &*r.correction);
  // A bias that follows the temperature moves the rates by more than a start should ignore.
  if (bias_temperature && r.line && detail::used_count(r.motions) >= 4)
    r.start = detail::initial_matrix(r.motions, r.bias.value);
  return r;
}

}  // namespace

GyroProblem::GyroProblem(const io::ImuLog& log, const AccelCalibration& accel,
                         const GyroCalibrationOptions& options) {
  if (!log.has_gyro()) throw InputError(fmt::format("{}: no gyroscope columns", log.source));
  auto d = std::make_shared<Data>();
  d->source = log.source;
  d->input_units = options.input_units ? *options.input_units
                   : log.gyro_units    ? *log.gyro_units
                                       : GyroUnits::kCounts;
  d->units_assumed = !options.input_units && !log.gyro_units;
  d->has_temp = log.has_temp();
  d->bias_temperature = options.bias_temperature;
  d->poses = accel.poses.size();
  d->still_bias = still_start_bias(log, accel.still_start.range);
  const models::AccelModel& am = accel.fit.model;
  const AccelToFrameAt to_frame = [&am](const Eigen::Vector3d& raw, double temp_c) {
    return am.apply(raw, temp_c);
  };
  const double frame_to_mps2 = accel_factor(am.output_units, AccelUnits::kMetersPerSecond2);
  d->pose_rates = detail::fit_pose_rates(
      accel.poses, [&am, frame_to_mps2](const Eigen::Vector3d& raw, double temp_c) {
        return Eigen::Vector3d(am.apply(raw, temp_c) * frame_to_mps2);
      });
  // The g-sensitive rates (H·a out of every sample) on a second thread while the rates as read
  // and their start are found here: they need only the bias and the pose rates found above.
  std::future<GyroRates> g_rates;
  if (may_fit(options, true))
    g_rates = std::async(std::launch::async, [&log, &accel, &d, &options] {
      return rates_of(log, accel, *d, true, options.bias_temperature);
    });
  d->motions = detail::make_motions(log, accel.poses, to_frame);
  // Fewer usable motions are refused by every fit.
  if (detail::used_count(d->motions) >= 4)
    d->start = detail::initial_matrix(d->motions, d->still_bias.value);
  if (may_fit(options, false))
    d->rates[0] = rates_of(log, accel, *d, false, options.bias_temperature);
  if (g_rates.valid()) d->rates[1] = g_rates.get();
  data_ = std::move(d);
}

const std::string& GyroProblem::source() const { return data_->source; }

std::size_t GyroProblem::motions() const { return data_->motions.size(); }

GyroModelSpec GyroModelSpec::of(const GyroCalibrationOptions& options) {
  return {options.g_sensitive, options.fit_bias, options.bias_temperature};
}

std::string GyroModelSpec::name() const {
  return fmt::format("{}{}", g_sensitive ? "g-sensitive" : "matrix",
                     fit_bias ? " + fitted bias" : "");
}

}  // namespace plumb::calib
