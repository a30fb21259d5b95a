#pragma once
// Internal to the gyroscope calibration: the motions between consecutive still poses, the rates
// integrated over each (with what a model takes out of them first), and a motion's
// gravity-prediction residual (docs/gyro_fit.md).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/gyro_calibrator.hpp"
#include "plumb/calib/motion_integration.hpp"

namespace plumb::calib::detail {

/// M in rad/s per raw unit, row-major (the layout of the motion cost's parameters).
using Matrix9 = Eigen::Matrix<double, 9, 1>;

/// What a g-sensitive gyroscope reads because of the specific force, H·a (H = M⁻¹·G in raw units
/// per m/s², a the calibrated accelerometer reading of the same sample), and what a bias linear
/// in temperature adds, beta·(T − ref): both taken out of every rate before it is integrated.
struct RateCorrection {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  AccelToFrameAt accel_mps2;                       ///< raw accel at its temperature -> m/s²
  Eigen::Vector3d beta = Eigen::Vector3d::Zero();  ///< [raw units per K]
  double ref_temp_c = 0.0;                         ///< [degC]

  /// The correction for the model's g-sensitivity and temperature drift; unset when it has
  /// neither.
  static std::optional<RateCorrection> of(const models::GyroModel& model, AccelToFrameAt a);
};

/// One motion's residual and its Jacobians (plumb/calib/motion_integration.hpp).
struct MotionResidual3 {
  const MotionRates* rates;
  Eigen::Vector3d g_from, g_to;  ///< unit gravity directions in the accelerometer frame

  void operator()(const double* M9, const double* b, double* r, double* J_M, double* J_b) const {
    gravity_residual(*rates, M9, b, g_from, g_to, r, J_M, J_b);
  }
};

/// A motion's residual and its Jacobian in M and b at one point (M, b): the last a fit
/// evaluated with both. A fit that refines the bias from where the held-bias fit ended finds its
/// first Jacobian here, and the covariance at the end of a fit its last.
struct MotionJacobian {
  bool valid = false;
  double M[9], b[3], r[3], J_M[27], J_b[9];

  [[nodiscard]] bool at(const double* M9, const double* b3) const {
    return valid && std::equal(M9, M9 + 9, M) && std::equal(b3, b3 + 3, b);
  }
  void evaluate(const MotionResidual3& eval, const double* M9, const double* b3) {
    eval(M9, b3, r, J_M, J_b);
    std::copy(M9, M9 + 9, M);
    std::copy(b3, b3 + 3, b);
    valid = true;
  }
};

/// One motion between consecutive still poses: what is reported of it, its rates and the
/// gravity directions at its ends.
struct Motion {
  MotionResidual info;
  MotionRates data;
  Eigen::Vector3d g_from, g_to;
  /// Written while a fit evaluates (each motion's by its own residual block only); every fit
  /// works on its own copy of the motions.
  mutable MotionJacobian jacobian;
};

/// The rates of samples [begin, end] of `log` ready for integration, `correction` (if any)
/// taken out of them first.
MotionRates prepare_rates(const io::ImuLog& log, std::size_t begin, std::size_t end,
                          const RateCorrection* correction);

/// The angle between two directions [deg].
double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// The model's M in rad/s per raw unit (the cost works in rad/s; a deg/s model is converted).
Eigen::Matrix3d rad_matrix(const models::GyroModel& model);

/// The gravity-prediction error [deg] of `model` over motion `m`.
double predict_error_deg(const Motion& m, const models::GyroModel& model);

/// The motion cost (half the squared residuals' sum, times two) over the used motions.
double total_cost(const std::vector<Motion>& motions, const Matrix9& M, const Eigen::Vector3d& b);

/// How many motions a fit uses.
std::size_t used_count(const std::vector<Motion>& motions);

/// The warning for a motion left out, before the fit or as an outlier.
Diagnostic left_out_warning(const MotionResidual& info);

/// A gyroscope diagnostic.
Diagnostic gyro_diagnostic(DiagnosticCode code, Severity severity, std::string message,
                           std::vector<std::pair<std::string, double>> values = {});

/// The motions between consecutive `poses`, gravity through `to_frame`, the rates with
/// `correction` taken out (none: as read); those with saturated samples or a timestamp gap are
/// marked unused, with the reason.
std::vector<Motion> make_motions(const io::ImuLog& log, const std::vector<detect::StillPose>& poses,
                                 const AccelToFrameAt& to_frame,
                                 const RateCorrection* correction = nullptr);

}  // namespace plumb::calib::detail
