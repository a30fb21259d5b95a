#pragma once
/// @file
/// imu_tk's `.calib` text files (CalibratedTriad::save/load): 9 numbers of the misalignment
/// matrix (row-major), 9 of the scale matrix (diagonal), 3 of the bias, whitespace-separated;
/// the triad calibrates as `calibrated = mis · scale · (raw − bias)`.
///
/// imu_tk's accelerometer frame keeps its misalignment upper-triangular, plumb's keeps T
/// lower-triangular: the two frames differ by a small rotation R. from_imu_tk() carries an
/// imu_tk accelerometer + gyroscope pair into plumb's frame exactly (K_imu_tk = R·T·S, the
/// gyroscope's matrix premultiplied by Rᵀ), which leaves every |a| and every
/// gravity-prediction error unchanged, so the two tools can be compared parameter by
/// parameter.

#include <string>

#include "plumb/io/calibration_file.hpp"

namespace plumb::formats {

/// One imu_tk triad as stored.
struct ImuTkTriad {
  Eigen::Matrix3d misalignment = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d scale = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  [[nodiscard]] Eigen::Matrix3d matrix() const { return misalignment * scale; }
};

/// Parses a `.calib` text; `source` names it in errors (InputError on a malformed file).
ImuTkTriad parse_imu_tk_calib(const std::string& text, const std::string& source);
ImuTkTriad read_imu_tk_calib(const std::string& path);
/// The `.calib` text of a triad.
std::string to_imu_tk_calib(const ImuTkTriad& triad);

/// An imu_tk accelerometer (and optionally gyroscope) calibration in plumb's frame and form.
/// imu_tk files carry no units: the caller says them.
models::ImuCalibration from_imu_tk(const ImuTkTriad& accel, const ImuTkTriad* gyro,
                                   AccelUnits accel_in, AccelUnits accel_out, GyroUnits gyro_in,
                                   GyroUnits gyro_out);
/// plumb's accelerometer and gyroscope blocks as imu_tk triads (the misalignment with a unit
/// diagonal, the scales on the diagonal), exact: mis·scale equals plumb's matrix.
ImuTkTriad accel_to_imu_tk(const models::AccelBlock& block);
ImuTkTriad gyro_to_imu_tk(const models::GyroBlock& block);

}  // namespace plumb::formats
