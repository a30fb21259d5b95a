#pragma once
/// @file
/// The gyroscope error model (seed equation 3.2), expressed in the calibrated accelerometer
/// frame:
///
///     w = M · (w_raw − b_g)  [ − G · a ]
///
/// `w_raw` is the reading in the input units (counts, rad/s or deg/s), `b_g` the bias in the
/// same units, and M (3×3, output units per input unit) the product T_g·S_g of the seed:
/// the scale factors, the non-orthogonality of the gyro triad and its misalignment to the
/// accelerometer frame together (9 numbers). decompose() splits M back into a rotation (the
/// misalignment), a unit lower-triangular non-orthogonality and the diagonal scales.
///
/// The optional g-sensitivity G (`--gyro-model g-sensitive`; zero otherwise) takes out the
/// part of the reading that follows the specific force: `a` is the calibrated accelerometer
/// reading in m/s² (of the same instant) and G is in output units per m/s².
///
/// Parameter vector order: [b_x, b_y, b_z, M_xx, M_xy, M_xz, M_yx, ..., M_zz] (row-major).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "plumb/core/units.hpp"

namespace plumb::models {

struct GyroModel {
  static constexpr int kNumParams = 12;
  using Params = Eigen::Matrix<double, kNumParams, 1>;

  Eigen::Vector3d bias = Eigen::Vector3d::Zero();        ///< b_g [input units]
  Eigen::Matrix3d matrix = Eigen::Matrix3d::Identity();  ///< M [output/input units]
  /// G [output units per m/s²]; zero unless the gyroscope was calibrated as g-sensitive.
  Eigen::Matrix3d g_sensitivity = Eigen::Matrix3d::Zero();
  GyroUnits input_units = GyroUnits::kRadPerSecond;
  GyroUnits output_units = GyroUnits::kRadPerSecond;
  /// Bias drift with temperature (`--gyro-bias temperature`; zero otherwise): the bias at
  /// temperature T is bias + bias_temp·(T − reference_temp_c) [input units/K].
  Eigen::Vector3d bias_temp = Eigen::Vector3d::Zero();
  double reference_temp_c = 0.0;  ///< [degC]

  [[nodiscard]] bool g_sensitive() const { return !g_sensitivity.isZero(0.0); }
  [[nodiscard]] bool temperature_compensated() const { return !bias_temp.isZero(0.0); }
  /// The bias at `temp_c` [degC]; NaN (no temperature): the bias at the reference.
  [[nodiscard]] Eigen::Vector3d bias_at(double temp_c) const {
    return temperature_compensated() && temp_c == temp_c
               ? Eigen::Vector3d(bias + bias_temp * (temp_c - reference_temp_c))
               : bias;
  }
  /// The calibrated rate w = M·(raw − b(T)) − G·a, every term of the model: `accel_mps2` the
  /// calibrated specific force of the same instant [m/s²] (what G multiplies), `temp_c` the
  /// sensor's temperature [degC] (kNoTemperature without one: the bias at the reference).
  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& raw, const Eigen::Vector3d& accel_mps2,
                                      double temp_c) const {
    return matrix * (raw - bias_at(temp_c)) - g_sensitivity * accel_mps2;
  }
  /// The raw reading that calibrates to `calibrated` under the same inputs.
  [[nodiscard]] Eigen::Vector3d invert(const Eigen::Vector3d& calibrated,
                                       const Eigen::Vector3d& accel_mps2, double temp_c) const {
    return matrix.inverse() * (calibrated + g_sensitivity * accel_mps2) + bias_at(temp_c);
  }

  [[nodiscard]] Params params() const {
    Params p;
    p.head<3>() = bias;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p[3 + 3 * r + c] = matrix(r, c);
    return p;
  }
  static GyroModel from_params(const Params& p, GyroUnits in, GyroUnits out) {
    GyroModel m;
    m.bias = p.head<3>();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.matrix(r, c) = p[3 + 3 * r + c];
    m.input_units = in;
    m.output_units = out;
    return m;
  }

  /// M = R · T_g · S_g: R a rotation (misalignment of the gyro triad to the accelerometer
  /// frame), T_g unit lower-triangular (non-orthogonality), S_g diagonal positive (scales).
  struct Decomposition {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d euler_zyx_rad;     ///< misalignment as yaw (z), pitch (y), roll (x) [rad]
    Eigen::Vector3d nonorthogonality;  ///< T_g below the diagonal: t_yx, t_zx, t_zy
    Eigen::Vector3d scale;             ///< diag(S_g)
  };
  [[nodiscard]] Decomposition decompose() const;
};

}  // namespace plumb::models
