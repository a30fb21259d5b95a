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
///
/// Extended models (`--acc-model`) keep those nine and add a per-axis term between
/// the scale and T. With u = raw − b and y_k = s_k·u_k (the scaled reading of axis k, in output
/// units), calibrated = T·y' where
///
///     linear        y'_k = y_k
///     quadratic    y'_k = y_k + q_k·y_k²                  q [1/output unit]
///     asymmetric   y'_k = y_k·(1 + α_k·tanh(y_k/δ))       α [1]; δ = 0.02 g
///     temperature  b(T) = b + β·(T − T₀),  s_k(T) = s_k·(1 + κ_k·(T − T₀))
///                                                         β [input units/K], κ [1/K]
///
/// The asymmetric model's scale is s_k·(1 + α_k) for readings well above zero and
/// s_k·(1 − α_k) well below it; tanh makes the change smooth over ±δ so the fit stays
/// differentiable. Extra parameter vector (after the nine, the YAML `sigma` order too):
/// quadratic [q_x, q_y, q_z], asymmetric [α_x, α_y, α_z], temperature [β_x, β_y, β_z,
/// κ_x, κ_y, κ_z].

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <optional>
#include <string_view>

#include "plumb/core/units.hpp"

namespace plumb::models {

enum class AccelModelKind { kLinear, kQuadratic, kAsymmetric, kTemperature };

/// "linear", "quadratic", "asymmetric", "temperature" (parse also reads "seed9", the linear
/// model's name in files written before 0.2).
std::string_view to_string(AccelModelKind kind);
std::optional<AccelModelKind> parse_accel_model_kind(std::string_view text);
/// Extra parameters of `kind` beyond the nine: 0, 3, 3 or 6.
int extra_param_count(AccelModelKind kind);
/// Names of the extra parameters ("q_x", .., "alpha_x", .., "beta_x", .., "kappa_x", ..).
const char* extra_param_name(AccelModelKind kind, int i);

struct AccelModel {
  static constexpr int kNumParams = 9;
  using Params = Eigen::Matrix<double, kNumParams, 1>;

  AccelModelKind kind = AccelModelKind::kLinear;

  Eigen::Vector3d bias = Eigen::Vector3d::Zero();              ///< b [input units]
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();             ///< diag(S) [output/input units]
  Eigen::Vector3d nonorthogonality = Eigen::Vector3d::Zero();  ///< t_yx, t_zx, t_zy [1]
  AccelUnits input_units = AccelUnits::kG;
  AccelUnits output_units = AccelUnits::kG;
  Eigen::Vector3d quadratic = Eigen::Vector3d::Zero();   ///< q [1/output unit] (quadratic)
  Eigen::Vector3d asymmetry = Eigen::Vector3d::Zero();   ///< α [1] (asymmetric)
  double reference_temp_c = 0.0;                         ///< T₀ [degC] (temperature)
  Eigen::Vector3d bias_temp = Eigen::Vector3d::Zero();   ///< β [input units/K] (temperature)
  Eigen::Vector3d scale_temp = Eigen::Vector3d::Zero();  ///< κ [1/K] (temperature)

  /// T·S·(raw − b) exactly: no term beyond the nine.
  [[nodiscard]] bool linear() const { return kind == AccelModelKind::kLinear; }
  [[nodiscard]] bool needs_temperature() const { return kind == AccelModelKind::kTemperature; }
  /// δ of the asymmetric model: 0.02 g in the output units.
  [[nodiscard]] double asymmetry_width() const {
    return output_units == AccelUnits::kMetersPerSecond2 ? 0.02 * kStandardGravity : 0.02;
  }
  /// The extra parameters of `kind` (see the file comment for the order).
  [[nodiscard]] Eigen::VectorXd extra_params() const;
  void set_extra_params(const Eigen::VectorXd& e);

  /// T, the unit lower-triangular non-orthogonality matrix.
  [[nodiscard]] Eigen::Matrix3d T() const { return T_of(nonorthogonality); }
  /// S, the diagonal scale matrix.
  [[nodiscard]] Eigen::Matrix3d S() const { return scale.asDiagonal(); }
  /// T·S: calibrated = matrix() · (raw − bias).
  [[nodiscard]] Eigen::Matrix3d matrix() const { return T() * S(); }

  /// Calibrated specific force from a raw reading at the sensor's temperature `temp_c` [degC]
  /// (kNoTemperature without one: a temperature model is then evaluated at its reference).
  /// Every model takes the temperature, so no caller can leave a term out unseen.
  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& raw, double temp_c) const;
  /// The raw reading that calibrates to `calibrated` (the model run backwards; the per-axis
  /// terms of the extended models by Newton's method).
  [[nodiscard]] Eigen::Vector3d invert(const Eigen::Vector3d& calibrated, double temp_c) const;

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

  /// Any model for any scalar: `p` the nine, `e` the extra parameters of `kind`, `dtemp` the
  /// temperature minus the reference [K], `width` δ of the asymmetric model.
  template <typename Scalar>
  static void apply(AccelModelKind kind, const Scalar* p, const Scalar* e, const double* raw,
                    double dtemp, double width, Scalar* out) {
    using std::tanh;
    Scalar y[3];
    for (int k = 0; k < 3; ++k) {
      if (kind == AccelModelKind::kTemperature) {
        const Scalar u = Scalar(raw[k]) - (p[k] + e[k] * dtemp);
        y[k] = p[3 + k] * (Scalar(1.0) + e[3 + k] * dtemp) * u;
      } else {
        y[k] = p[3 + k] * (Scalar(raw[k]) - p[k]);
        if (kind == AccelModelKind::kQuadratic) y[k] = y[k] + e[k] * y[k] * y[k];
        if (kind == AccelModelKind::kAsymmetric)
          y[k] = y[k] * (Scalar(1.0) + e[k] * tanh(y[k] / width));
      }
    }
    out[0] = y[0];
    out[1] = p[6] * y[0] + y[1];
    out[2] = p[7] * y[0] + p[8] * y[1] + y[2];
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
