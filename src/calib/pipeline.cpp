#include "plumb/calib/pipeline.hpp"

#include <fmt/format.h>

#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"

namespace plumb::calib {

bool CalibrationOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!accel.IsValid(error) || !gyro.IsValid(error) || !mag.IsValid(error)) return false;
  if (!(given_model_threshold_factor > 0)) return bad("the given model's threshold must be > 0");
  if (accel_model_given && !calibrate_accel)
    return bad("a given accelerometer model needs the accelerometer calibrated");
  return true;
}

models::AccelBlock accel_block(const AccelCalibration& cal) {
  const auto& fit = cal.fit;
  models::AccelBlock block;
  block.model = fit.model;
  if (fit.sigma.any()) block.sigma = fit.sigma;
  if (fit.sigma.any() && fit.extra_sigma.size() > 0) block.extra_sigma = fit.extra_sigma;
  models::AccelFitInfo info;
  info.poses = cal.poses.size();
  info.rmse_before = fit.rmse_before;
  info.rmse_after = fit.rmse_after;
  info.before_model = std::string(to_string(fit.before_model));
  info.gravity = fit.gravity;
  info.threshold_factor = cal.threshold_factor;
  info.units = fit.model.output_units;
  if (std::isfinite(fit.rmse_held_out)) info.rmse_held_out = fit.rmse_held_out;
  info.data = std::string(to_string(cal.data));
  info.quasi_static = cal.quasi_static.size();
  block.fit = std::move(info);
  return block;
}

models::GyroBlock gyro_block(const GyroCalibration& g) {
  models::GyroBlock b;
  b.model = g.model;
  if (g.sigma.any()) b.sigma = g.sigma;
  if (g.model.g_sensitive()) b.g_sensitivity_sigma = g.g_sensitivity_sigma;
  if (g.model.temperature_compensated()) b.bias_temp_sigma = g.bias_temp_sigma;
  b.fit = models::GyroFitInfo{g.motions_used, g.rms_before_deg, g.rms_after_deg};
  return b;
}

models::MagBlock mag_block(const MagCalibration& cal) {
  models::MagBlock b;
  b.model = cal.model;
  if (cal.alignment) b.dip_deg = cal.alignment->dip_deg;
  b.fit = models::MagFitInfo{cal.samples, cal.rejected, cal.rmse_before_percent,
                             cal.rmse_after_percent, cal.coverage};
  if (cal.offset_sigma.any()) {
    models::MagSigma sg;
    sg.offset = cal.offset_sigma;
    sg.matrix = cal.model_matrix_sigma;
    if (cal.alignment) {
      sg.rotation_deg = cal.alignment->rotation_sigma_rad * kDegPerRad;
      sg.dip_deg = cal.alignment->dip_sigma_deg;
    }
    b.sigma = sg;
  }
  return b;
}

namespace {

void append(Diagnostics& to, const Diagnostics& from) {
  to.insert(to.end(), from.begin(), from.end());
}

void note_gyro_left_out(Diagnostics& d, const char* why) {
  d.push_back({DiagnosticCode::kOther,
               Severity::kNote,
               Sensor::kGyro,
               std::string("gyroscope: not calibrated (") + why + ")",
               {}});
}

// The accelerometer stage: a given model over this log's poses, or the fit. A refusal keeps
// its message; with a magnetometer to calibrate it also says the magnetometer can go alone.
std::optional<AccelCalibration> accel_stage(const io::ImuLog& log, const CalibrationOptions& o,
                                            bool& given) {
  given = false;
  if (!log.has_accel() || !o.calibrate_accel) return std::nullopt;
  if (o.accel_model_given) {
    given = true;
    return accel_with_known_model(log, *o.accel_model_given, o.accel.detector,
                                  o.accel.threshold_factor.value_or(o.given_model_threshold_factor),
                                  o.accel.merge_angle_deg);
  }
  try {
    return calibrate_accel(log, o.accel);
  } catch (const DataError& e) {
    if (!log.has_mag() || !o.calibrate_mag || e.remedy() != Remedy::kNone) throw;
    throw DataError(e.what(), Remedy::kMagnetometerAlone);
  }
}

std::optional<MagCalibration> mag_stage(const io::ImuLog& log, const CalibrationOptions& o,
                                        const AccelCalibration* accel) {
  if (!log.has_mag() || !o.calibrate_mag) return std::nullopt;
  if (!accel || !o.align_mag || !log.has_accel()) return calibrate_mag(log, o.mag);
  MagAlignmentReference ref;
  ref.accel = accel->fit.model;
  ref.gravity = accel->fit.gravity;
  for (const auto& p : accel->poses)
    ref.still.insert(ref.still.end(), p.parts.begin(), p.parts.end());
  return calibrate_mag(log, o.mag, &ref);
}

// Never worse than raw: a gyroscope or magnetometer calibration that does not fit its data
// better than the raw readings stops the run (the accelerometer's own check is in its fit).
void refuse_unless_better(const io::ImuLog& log, const CalibrationResult& r) {
  if (r.gyro && !(r.gyro->rms_after_deg < r.gyro->rms_before_deg))
    throw DataError(fmt::format("{}: the gyroscope calibration would not be better than the raw "
                                "rates: gravity predicted across {} motions to {:.3g} deg RMS raw "
                                "({}), {:.3g} deg calibrated",
                                log.source, r.gyro->motions_used, r.gyro->rms_before_deg,
                                to_string(r.gyro->before_model), r.gyro->rms_after_deg),
                    Remedy::kLeaveGyroOut);
  if (r.mag && !(r.mag->rmse_after_percent < r.mag->rmse_before_percent))
    throw DataError(fmt::format("{}: the magnetometer calibration would not be better than the "
                                "raw readings: field norm RMSE {:.3g} % raw, {:.3g} % calibrated",
                                log.source, r.mag->rmse_before_percent, r.mag->rmse_after_percent),
                    Remedy::kLeaveMagOut);
}

}  // namespace

CalibrationResult calibrate(const io::ImuLog& log, const CalibrationOptions& options) {
  require_valid(options, "calibration options");
  if (!log.has_accel() && !log.has_mag())
    throw InputError(
        fmt::format("{}: no accelerometer or magnetometer columns to calibrate", log.source));
  if (!options.calibrate_accel && (!log.has_mag() || !options.calibrate_mag))
    throw InputError(fmt::format("{}: without the accelerometer nothing is left to calibrate ({})",
                                 log.source,
                                 log.has_mag() ? "the magnetometer is left out too"
                                               : "the log has no magnetometer columns"));

  // Every sensor is fitted before anything is returned: one the data cannot support stops the
  // whole calibration, so no partial result is ever written.
  CalibrationResult r;
  r.accel = accel_stage(log, options, r.accel_given);
  if (r.accel) {
    append(r.diagnostics, r.accel->diagnostics);
    if (!r.accel_given) append(r.diagnostics, r.accel->fit.diagnostics);
  }
  const bool gyro_wanted = log.has_gyro() && options.calibrate_gyro;
  const bool tumble_only = r.accel && r.accel->data == AccelData::kTumble;
  if (gyro_wanted && !options.calibrate_accel)
    note_gyro_left_out(r.diagnostics, "its fit needs the accelerometer's gravity directions");
  if (gyro_wanted && tumble_only)
    note_gyro_left_out(r.diagnostics,
                       "its fit needs still poses; the accelerometer came from a tumble");
  if (gyro_wanted && r.accel && !tumble_only) {
    r.gyro = calibrate_gyro(log, *r.accel, options.gyro);
    append(r.diagnostics, r.gyro->diagnostics);
  }
  r.mag = mag_stage(log, options, r.accel ? &*r.accel : nullptr);
  if (r.mag) append(r.diagnostics, r.mag->diagnostics);
  refuse_unless_better(log, r);

  r.calibration.generator = options.generator;
  // An autopilot log's messages: what a parameter export needs (device ids, and whether the
  // readings were already corrected by the autopilot).
  auto log_source = [](const io::AutopilotSource& s) -> std::optional<models::LogSource> {
    if (s.stage == io::AutopilotStage::kNotAutopilot) return std::nullopt;
    return models::LogSource{s.message, s.stage == io::AutopilotStage::kCorrected, s.device_id};
  };
  if (r.accel || r.gyro) r.calibration.imu_source = log_source(log.imu_source);
  if (r.mag) r.calibration.mag_source = log_source(log.mag_source);
  if (r.accel && r.accel_given) {
    models::AccelBlock given;
    given.model = r.accel->fit.model;
    r.calibration.accelerometer = given;
  } else if (r.accel) {
    r.calibration.accelerometer = accel_block(*r.accel);
  }
  if (r.gyro) r.calibration.gyroscope = gyro_block(*r.gyro);
  if (r.mag) r.calibration.magnetometer = mag_block(*r.mag);
  return r;
}

}  // namespace plumb::calib
