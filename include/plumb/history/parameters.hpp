#pragma once
/// @file
/// A calibration's parameters in groups the history compares across sessions: each group a
/// vector of values with its covariance. The groups and their order:
///
///     accel.bias   b_x b_y b_z              [accelerometer input units]
///     accel.scale  s_x s_y s_z              [output per input unit]
///     accel.T      t_yx t_zx t_zy           [1]
///     gyro.bias    b_x b_y b_z              [gyroscope input units]
///     gyro.matrix  m_xx m_xy .. m_zz        [output per input unit], row-major
///     mag.offset   h_x h_y h_z              [magnetometer input units]
///     mag.matrix   a_xx a_xy .. a_zz        [field units per input unit], row-major when
///                  aligned to the accelerometer; unaligned (symmetric) its upper triangle
///                  a_xx a_xy a_xz a_yy a_yz a_zz
///
/// A group is present when its sensor was calibrated with a 1-sigma (a given accelerometer
/// model has none). Covariances come from the fits where they keep one (the accelerometer's
/// nine, the gyroscope's matrix, the magnetometer's offset and unaligned matrix), scaled to the
/// sigmas the calibration file holds; elsewhere they are the sigmas squared on the diagonal.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "plumb/calib/pipeline.hpp"
#include "plumb/models/imu_calibration.hpp"

namespace plumb::history {

/// One group of parameters of one session.
struct ParameterGroup {
  std::string name;                ///< "accel.bias", .. (the file comment's list)
  std::string unit;                ///< of every value in the group, e.g. "g", "1", "rad/s"
  std::vector<std::string> names;  ///< one per value, e.g. "b_x"
  Eigen::VectorXd value;           ///< [unit]
  Eigen::MatrixXd covariance;      ///< of value [unit²]

  /// The 1-sigma of each value: the covariance's diagonal, square-rooted [unit].
  [[nodiscard]] Eigen::VectorXd sigma() const { return covariance.diagonal().cwiseSqrt(); }
};

/// The groups of a calibration alone: covariances diagonal, from its sigmas.
std::vector<ParameterGroup> parameter_groups(const models::ImuCalibration& calibration);
/// The groups of a calibration run, with the fits' correlations where they keep them.
std::vector<ParameterGroup> parameter_groups(const calib::CalibrationResult& result);

}  // namespace plumb::history
