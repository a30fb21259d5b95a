#pragma once
/// @file
/// The accelerometer error model (seed equations 3.1 and 3.3):
///
///     a = T · S · (a_raw − b)
///
///         | 1     0     0 |        | s_x  0    0  |
///     T = | t_yx  1     0 |    S = | 0    s_y  0  |
///         | t_zx  t_zy  1 |        | 0    0    s_z|
///
/// `a_raw` is the reading in the input units (counts, g or m/s^2), `b` the bias in the same
/// units, `S` the scale factors (output units per input unit), `T` the non-orthogonality of
/// the sensitive axes: the calibrated frame has its x axis on the sensor's x axis and its y
/// axis in the sensor's x–y plane, so three angles remain. All zeros in `bias` and
/// `nonorthogonality` and ones in `scale` is the identity.
///
/// Parameter vector order (used by the fit, the covariance and the YAML `sigma` block):
/// [b_x, b_y, b_z, s_x, s_y, s_z, t_yx, t_zx, t_zy].

#include <Eigen/Core>
#include <Eigen/LU>

#include "plumb/core/units.hpp"

namespace plumb::models {

struct AccelModel {
  static constexpr int kNumParams = 9;
  using Params = Eigen::Matrix<double, kNumParams, 1>;

  Eigen::Vector3d bias = Eigen::Vector3d::Zero();              ///< b [input units]
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();             ///< diag(S) [output/input units]
  Eigen::Vector3d nonorthogonality = Eigen::Vector3d::Zero();  ///< t_yx, t_zx, t_zy [1]
  AccelUnits input_units = AccelUnits::kG;
  AccelUnits output_units = AccelUnits::kG;

  /// T, the unit lower-triangular non-orthogonality matrix.
  [[nodiscard]] Eigen::Matrix3d T() const { return T_of(nonorthogonality); }
  /// S, the diagonal scale matrix.
  [[nodiscard]] Eigen::Matrix3d S() const { return scale.asDiagonal(); }
  /// T·S: calibrated = matrix() · (raw − bias).
  [[nodiscard]] Eigen::Matrix3d matrix() const { return T() * S(); }

  /// Calibrated specific force from a raw reading.
  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& raw) const {
    return matrix() * (raw - bias);
  }
  /// The raw reading that calibrates to `calibrated` (the model run backwards).
  [[nodiscard]] Eigen::Vector3d invert(const Eigen::Vector3d& calibrated) const {
    return matrix().inverse() * calibrated + bias;
  }

  [[nodiscard]] Params params() const {
    Params p;
    p << bias, scale, nonorthogonality;
    return p;
  }
  /// The model with parameters `p` (order as above) and the given units.
  static AccelModel from_params(const Params& p, AccelUnits in, AccelUnits out) {
    AccelModel m;
    m.bias = p.segment<3>(0);
    m.scale = p.segment<3>(3);
    m.nonorthogonality = p.segment<3>(6);
    m.input_units = in;
    m.output_units = out;
    return m;
  }

  /// The model for any scalar (ceres::Jet in the fit): writes T·S·(raw − b) to `out`.
  template <typename Scalar, typename RawScalar>
  static void apply(const Scalar* p, const RawScalar* raw, Scalar* out) {
    const Scalar ux = Scalar(raw[0]) - p[0];
    const Scalar uy = Scalar(raw[1]) - p[1];
    const Scalar uz = Scalar(raw[2]) - p[2];
    const Scalar vx = p[3] * ux, vy = p[4] * uy, vz = p[5] * uz;
    out[0] = vx;
    out[1] = p[6] * vx + vy;
    out[2] = p[7] * vx + p[8] * vy + vz;
  }

  static Eigen::Matrix3d T_of(const Eigen::Vector3d& t) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    m(1, 0) = t[0];
    m(2, 0) = t[1];
    m(2, 1) = t[2];
    return m;
  }
};

}  // namespace plumb::models
