#pragma once
/// @file
/// The whole calibration of one log, as `plumb calibrate` runs it: the accelerometer from its
/// still poses (or a given accelerometer model), then the gyroscope against it, then the
/// magnetometer (aligned to the accelerometer frame over the same still poses). A sensor the
/// data cannot support stops the run with a DataError before anything is returned, so a
/// result always holds every sensor asked for.
///
///     io::ImuLog log = io::read_log("session.csv");
///     calib::CalibrationResult r = calib::calibrate(log);       // CalibrationOptions optional
///     io::write_calibration(r.calibration, "calib.yaml");

#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/mag_calibrator.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::calib {

/// What to calibrate and how; every field has the default `plumb calibrate` uses.
struct CalibrationOptions {
  AccelCalibrationOptions accel;
  GyroCalibrationOptions gyro;
  MagCalibrationOptions mag;
  /// Calibrate the accelerometer. Off: the magnetometer alone, in its own frame (the
  /// gyroscope's fit needs the accelerometer's gravity directions, so it is left out too).
  bool calibrate_accel = true;
  bool calibrate_gyro = true;  ///< when the log has a gyroscope
  bool calibrate_mag = true;   ///< when the log has a magnetometer
  /// Align the magnetometer to the calibrated accelerometer frame (when both are calibrated).
  bool align_mag = true;
  /// Take this accelerometer model instead of fitting one (its still start and poses are
  /// still found, for the gyroscope's fit): one from an earlier session, or a vendor's.
  std::optional<models::AccelModel> accel_model_given;
  /// Still threshold for the poses of a given accelerometer model (× the still start's
  /// variance), when accel.threshold_factor is unset [1].
  double given_model_threshold_factor = 6.0;
  /// Written into the calibration (ImuCalibration::generator).
  std::string generator = std::string("plumb ") + PLUMB_VERSION;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// Everything a calibration found: the calibration itself, and each sensor's summary (poses,
/// motions, residuals, warnings, decisions) for printing, reports and checks.
struct CalibrationResult {
  models::ImuCalibration calibration;
  /// The accelerometer's still start, poses, threshold sweep, fit and model choice; with a
  /// given model (CalibrationOptions::accel_model_given) its poses and residual only.
  std::optional<AccelCalibration> accel;
  bool accel_given = false;  ///< accel holds a given model, not a fitted one
  std::optional<GyroCalibration> gyro;
  std::optional<MagCalibration> mag;
  /// Every sensor's decisions (Severity::kNote: units detected, threshold chosen) and what
  /// the user should know about the fits (kWarning), accelerometer first, then gyroscope,
  /// then magnetometer, in the order they were found.
  Diagnostics diagnostics;
};

/// Calibrates every sensor of `log` that `options` asks for. Throws InputError when the log
/// has nothing to calibrate or the options are out of range, DataError when the data cannot
/// support a fit (its remedy says what would).
CalibrationResult calibrate(const io::ImuLog& log, const CalibrationOptions& options = {});

/// The calibration file's blocks from each sensor's fit (what calibrate() puts in
/// CalibrationResult::calibration): the model, its 1-sigma and the fit's figures.
models::AccelBlock accel_block(const AccelCalibration& accel);
models::GyroBlock gyro_block(const GyroCalibration& gyro);
models::MagBlock mag_block(const MagCalibration& mag);

}  // namespace plumb::calib
