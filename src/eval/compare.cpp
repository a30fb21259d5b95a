#include "plumb/eval/compare.hpp"

#include <fmt/format.h>

#include <cmath>

#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/core/error.hpp"

namespace plumb::eval {
namespace {

double gravity_of(const models::AccelBlock& a) {
  if (a.fit && a.fit->gravity > 0) return a.fit->gravity;
  return a.model.output_units == AccelUnits::kMetersPerSecond2 ? kStandardGravity : 1.0;
}

// |g| is A's for both (what A was fitted to), in A's output units.
SensorScore score(const models::ImuCalibration& c, const std::vector<detect::StillPose>& poses,
                  const io::ImuLog& log, AccelUnits report_units, double g_report) {
  SensorScore s;
  const auto& a = *c.accelerometer;
  const double to_report = accel_factor(a.model.output_units, report_units);
  if (a.model.needs_temperature() && !log.has_temp())
    throw InputError(fmt::format(
        "{}: the accelerometer calibration is the temperature model; the log has no temperature "
        "column to evaluate it at",
        log.source));
  double ss = 0;
  for (const auto& p : poses) {
    const double r = a.model.apply(p.accel_mean_raw, p.temp_mean_c).norm() * to_report - g_report;
    ss += r * r;
  }
  s.accel_rmse = std::sqrt(ss / static_cast<double>(poses.size()));
  if (c.gyroscope && log.has_gyro()) {
    const auto& am = a.model;
    const auto e = calib::gravity_prediction_errors_deg(
        log, poses, calib::AccelToFrameAt([&am](const Eigen::Vector3d& raw, double t) {
          return am.apply(raw, t);
        }),
        c.gyroscope->model, accel_factor(am.output_units, AccelUnits::kMetersPerSecond2));
    double sg = 0;
    for (double x : e) sg += x * x;
    if (!e.empty()) s.gyro_rms_deg = std::sqrt(sg / static_cast<double>(e.size()));
  }
  return s;
}

}  // namespace

Comparison compare_calibrations(const models::ImuCalibration& a, const models::ImuCalibration& b,
                                const io::ImuLog& log, const CompareOptions& options) {
  if (!a.accelerometer || !b.accelerometer)
    throw InputError("compare: both calibrations need an accelerometer block");
  if (a.accelerometer->model.input_units != b.accelerometer->model.input_units)
    throw InputError(fmt::format(
        "compare: the accelerometer input units differ ({} and {}): they cannot apply to one log",
        to_string(a.accelerometer->model.input_units),
        to_string(b.accelerometer->model.input_units)));
  if (a.gyroscope && b.gyroscope &&
      a.gyroscope->model.input_units != b.gyroscope->model.input_units)
    throw InputError("compare: the gyroscope input units differ: they cannot apply to one log");
  require_valid(options, "compare options");
  if (!log.has_accel()) throw InputError(fmt::format("{}: no accelerometer columns", log.source));
  const auto poses = detect::detect_poses(log, options.detection).poses;
  if (poses.size() < 2) throw DataError(fmt::format("{}: fewer than 2 still poses", log.source));
  Comparison out;
  out.poses = poses.size();
  out.motions = log.has_gyro() ? poses.size() - 1 : 0;
  const AccelUnits units = a.accelerometer->model.output_units;
  const double g = gravity_of(*a.accelerometer);
  out.a = score(a, poses, log, units, g);
  out.b = score(b, poses, log, units, g);
  return out;
}

}  // namespace plumb::eval
