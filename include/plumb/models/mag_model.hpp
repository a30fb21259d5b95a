#pragma once
/// @file
/// The magnetometer error model: hard iron (an offset) and soft iron (a matrix),
///
///     m = A · (m_raw − h)
///
/// `m_raw` is the reading in the input units (counts, gauss, uT, ...), `h` the hard-iron
/// offset in the same units, and `A` the soft-iron correction that maps the ellipsoid the
/// raw readings lie on onto the sphere |m| = field_norm. The calibrated field `m` is in the
/// units of `field_norm` (1 by default: a unit sphere; the local field strength from a world
/// magnetic model gives uT or nT).
///
/// Frames: when `aligned_to_accelerometer` is false, `A` is the symmetric positive-definite
/// root of the ellipsoid's shape and `m` is in the magnetometer's own (corrected) frame.
/// When it is true, `matrix = R_a_m · A`, R_a_m rotating magnetometer-frame vectors into
/// the calibrated accelerometer frame, so `m` is expressed in the accelerometer frame.
///
/// Identity: zero offset, identity matrix.

#include <Eigen/Core>
#include <Eigen/LU>

#include "plumb/core/units.hpp"

namespace plumb::models {

struct MagModel {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();      ///< h [input units]
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  ///< A or R_a_m·A [field units/input]
  double field_norm = 1.0;                               ///< |m| after calibration [field units]
  MagUnits input_units = MagUnits::kCounts;              ///< units of m_raw and h
  bool aligned_to_accelerometer = false;                 ///< matrix includes R_a_m

  /// Calibrated field from a raw reading: matrix · (raw − offset).
  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& raw) const {
    return matrix * (raw - offset);
  }
  /// The raw reading that calibrates to `calibrated` (the model run backwards).
  [[nodiscard]] Eigen::Vector3d invert(const Eigen::Vector3d& calibrated) const {
    return matrix.inverse() * calibrated + offset;
  }
};

}  // namespace plumb::models
