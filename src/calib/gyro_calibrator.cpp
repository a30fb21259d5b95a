// The gyroscope calibration's entry: the problem built from the log, then one fit or the model
// choice (plumb/calib/gyro_problem.hpp).

#include "plumb/calib/gyro_calibrator.hpp"

#include <fmt/format.h>

#include "plumb/calib/gyro_problem.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::calib {
namespace {

// A gyroscope whose units no one stated was fitted as counts. When the fitted matrix is within
// a few percent of the identity to rad/s (or to deg/s), the readings were in those units: the
// calibration says so, and the note gives the reason; otherwise the units stay "counts" with
// the scale found.
void name_units_found(GyroCalibration& g) {
  constexpr double kWithin = 0.03;  // of the diagonal: far beyond a MEMS gyro's scale error
  auto near = [&g](double unit_scale) {
    const Eigen::Matrix3d d = g.model.matrix / unit_scale - Eigen::Matrix3d::Identity();
    return d.cwiseAbs().maxCoeff() < kWithin;
  };
  const double to_out_rad = gyro_factor(GyroUnits::kRadPerSecond, g.model.output_units);
  const double to_out_deg = gyro_factor(GyroUnits::kDegPerSecond, g.model.output_units);
  const GyroUnits found = near(to_out_rad)   ? GyroUnits::kRadPerSecond
                          : near(to_out_deg) ? GyroUnits::kDegPerSecond
                                             : GyroUnits::kCounts;
  if (found == GyroUnits::kCounts) return;
  g.model.input_units = g.initial.input_units = found;
  if (g.model_choice)
    for (auto& t : g.model_choice->trials)
      if (t.model) t.model->input_units = found;
  for (auto& d : g.diagnostics)
    if (d.code == DiagnosticCode::kUnitsNotStated) {
      d.code = DiagnosticCode::kUnitsDetected;
      d.message = fmt::format(
          "gyroscope units: {} (not stated; the matrix fitted to the readings as counts is "
          "within {:g} % of the identity to {})",
          to_string(found), 100 * kWithin, to_string(found));
    }
}

bool units_assumed(const GyroCalibration& g) {
  for (const auto& d : g.diagnostics)
    if (d.code == DiagnosticCode::kUnitsNotStated) return true;
  return false;
}

}  // namespace

bool GyroCalibrationOptions::IsValid(std::string* error) const {
  if (choose_model && !choice.IsValid(error)) return false;
  if (output_units == GyroUnits::kCounts) {
    if (error) *error = "gyro output units must be rad/s or deg/s";
    return false;
  }
  if (num_threads < 1) {
    if (error) *error = "gyro num_threads must be at least 1";
    return false;
  }
  if (!(outlier_factor > 1)) {
    if (error) *error = "outlier_factor must exceed 1";
    return false;
  }
  return true;
}

GyroCalibration calibrate_gyro(const io::ImuLog& log, const AccelCalibration& accel,
                               const GyroCalibrationOptions& options) {
  require_valid(options, "gyroscope options");
  // Every refusal names the log (the accelerometer's do already).
  try {
    const GyroProblem problem(log, accel, options);
    GyroCalibration g =
        options.choose_model && (options.choice.vary_g_sensitivity ||
                                 (options.choice.vary_bias && !options.bias_temperature))
            ? choose_gyro_model(problem, options)
            : fit_gyro(problem, GyroModelSpec::of(options), options);
    if (units_assumed(g)) name_units_found(g);
    return g;
  } catch (const DataError& e) {
    throw about(log.source, e);
  }
}

}  // namespace plumb::calib
