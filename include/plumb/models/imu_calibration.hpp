#pragma once
/// @file
/// The calibration of one IMU as a value: for each sensor present its model (accel_model.hpp,
/// gyro_model.hpp, mag_model.hpp), the 1-sigma of the model's parameters and how it was
/// fitted. Produced by calib::calibrate(), written and read by io/calibration_file.hpp, run
/// over a log by io/corrected_log.hpp, exported by formats/.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "plumb/core/units.hpp"
#include "plumb/models/accel_model.hpp"
#include "plumb/models/gyro_model.hpp"
#include "plumb/models/mag_model.hpp"

namespace plumb::models {

struct AccelFitInfo {
  std::size_t poses = 0;
  double rmse_before = 0.0;       ///< RMSE of |a| − g over the pose means before [units]
  double rmse_after = 0.0;        ///< and after
  std::string before_model;       ///< "identity" or "sphere fit"
  double gravity = 0.0;           ///< |g| fitted to [units]
  double threshold_factor = 0.0;  ///< still threshold used (× still-start variance)
  AccelUnits units = AccelUnits::kG;
  /// Leave-one-pose-out RMSE of |a| − g [units], when it was computed.
  std::optional<double> rmse_held_out;
  /// The data fitted: "poses", "tumble" (quasi-static samples of a motion) or "both"; empty
  /// when unknown (files written before it was recorded).
  std::string data;
  std::size_t quasi_static = 0;  ///< quasi-static windows fitted (tumble, both)
};

struct AccelBlock {
  AccelModel model;
  std::optional<AccelModel::Params> sigma;  ///< 1-sigma, AccelModel::Params order
  std::optional<AccelFitInfo> fit;
  /// 1-sigma of the extended model's extra parameters (AccelModel::extra_params() order).
  std::optional<Eigen::VectorXd> extra_sigma;
};

struct GyroFitInfo {
  std::size_t motions = 0;
  double residual_before_deg = 0.0;  ///< RMS gravity-prediction error before [deg]
  double residual_after_deg = 0.0;   ///< and after [deg]
};

struct GyroBlock {
  GyroModel model;
  std::optional<GyroModel::Params> sigma;  ///< 1-sigma, GyroModel::Params order
  std::optional<GyroFitInfo> fit;
  std::optional<Eigen::Matrix3d> g_sensitivity_sigma;  ///< 1-sigma of model.g_sensitivity
  std::optional<Eigen::Vector3d> bias_temp_sigma;      ///< 1-sigma of model.bias_temp
};

/// How the magnetometer block was fitted (`fit:` in the `magnetometer:` block).
struct MagFitInfo {
  std::size_t samples = 0;   ///< magnetometer samples fitted
  std::size_t rejected = 0;  ///< spikes beyond the robust threshold
  double rmse_before = 0.0;  ///< RMS of |m| − r under a sphere fit [% of the field]
  double rmse_after = 0.0;   ///< and under the calibration [% of the field]
  double coverage = 0.0;     ///< fraction of icosphere directions sampled [1]
};

/// The `magnetometer:` block:
///
///     magnetometer:
///       input_units: counts
///       offset: [hx, hy, hz]         # h, input units
///       matrix: [[..],[..],[..]]     # A, or R_a_m·A when aligned
///       field_norm: 1                # |calibrated field| = |matrix (raw - offset)|
///       aligned_to_accelerometer: true
///       dip_deg: 64.1                # when aligned
///       sigma: {offset: [..], matrix: [[..],[..],[..]], rotation_deg: [..], dip_deg: ..}
///       fit: {samples: .., rejected: .., rmse_before: .., rmse_after: .., coverage: ..}
///
/// `sigma` holds 1-sigma values in the parameters' order and units; `rotation_deg` (the
/// alignment's, about the accelerometer frame's x, y, z) and `dip_deg` only when aligned.
struct MagSigma {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< of h [input units]
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Zero();  ///< of matrix, entry by entry
  /// Of the rotation R_a_m = Exp(δθ)·R̂ about the accelerometer frame's axes [deg].
  std::optional<Eigen::Vector3d> rotation_deg;
  std::optional<double> dip_deg;  ///< of dip_deg [deg]
};

struct MagBlock {
  MagModel model;
  std::optional<double> dip_deg;  ///< inclination found by the alignment [deg]
  std::optional<MagFitInfo> fit;
  std::optional<MagSigma> sigma;  ///< 1-sigma of the parameters
};

/// Where an autopilot log's readings of a sensor were read from (the file's `log:` block):
///
///     log:
///       imu: {message: "sensor_accel:0 + sensor_gyro:0", stage: raw, device_id: 2490378}
///       mag: {message: "sensor_mag:0", stage: raw, device_id: 396297}
///
/// `stage` is raw (before the autopilot's calibration) or corrected (after it: the
/// calibration is then relative to the autopilot's own, formats/autopilot_export.hpp).
struct LogSource {
  std::string message;
  bool corrected = false;
  std::uint32_t device_id = 0;  ///< 0: the message names none
};

/// A calibration of an IMU: one block per sensor present, each with its model, the 1-sigma
/// of its parameters and the figures of the fit that produced it (what the calibration file
/// holds, io/calibration_file.hpp; JSON, formats/json.hpp).
struct ImuCalibration {
  std::optional<AccelBlock> accelerometer;
  std::optional<GyroBlock> gyroscope;
  std::optional<MagBlock> magnetometer;
  std::string generator;                ///< "plumb 0.2.0", informational
  std::optional<LogSource> imu_source;  ///< accelerometer and gyroscope, autopilot logs only
  std::optional<LogSource> mag_source;  ///< magnetometer, autopilot logs only
};

}  // namespace plumb::models
