#pragma once
// Internal to the gyroscope calibration: the Levenberg–Marquardt fit of M (and b) to the
// motions, its covariance, the motions it leaves out as outliers, and each motion's error
// predicted by the fit made without it (docs/gyro_fit.md, docs/gyro_model_choice.md).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "calib/gyro_motions.hpp"

namespace plumb::calib::detail {

/// A gyro model in the output units from M in rad/s per input unit and the bias.
struct ModelOf {
  double unit;  ///< output units per rad/s
  GyroUnits input_units, output_units;
  models::GyroModel operator()(const Matrix9& Mrad, const Eigen::Vector3d& b) const {
    models::GyroModel m;
    m.bias = b;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m.matrix(r, c) = Mrad[3 * r + c] * unit;
    m.input_units = input_units;
    m.output_units = output_units;
    return m;
  }
  /// M in rad/s per input unit, row-major, of a model in the output units.
  [[nodiscard]] Matrix9 params(const models::GyroModel& m) const {
    Matrix9 M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M[3 * r + c] = m.matrix(r, c) / unit;
    return M;
  }
};

/// The Levenberg–Marquardt fit of M (and b) to the used motions, and its covariance: the state
/// the fit carries from its first solve to its second, once outlying motions are left out.
struct MotionFit {
  MotionFit(const std::vector<Motion>& motions, const GyroCalibrationOptions& options,
            const Eigen::Vector3d& bias_sigma, double unit, const Matrix9& M_start,
            const Eigen::Vector3d& b_start, int threads)
      : motions(motions),
        options(options),
        bias_sigma(bias_sigma),
        unit(unit),
        threads(threads),
        M(M_start),
        b(b_start) {}

  /// Solves from the current M and b; adds the iterations and sets the 1-sigma in `out`.
  void solve(GyroCalibration& out);
  /// Gauss–Newton covariance at (M, b) into out.sigma; sets `jacobian` and `residuals`.
  void set_sigma(GyroCalibration& out);

  const std::vector<Motion>& motions;
  const GyroCalibrationOptions& options;
  const Eigen::Vector3d& bias_sigma;  ///< [raw units]
  const double unit;                  ///< output units per rad/s
  const int threads;                  ///< for each solve's evaluations
  Matrix9 M;
  Eigen::Vector3d b;           ///< [raw units]
  bool converged = false;      ///< the last solve met its tolerance
  std::string solver_message;  ///< the last solve's own words
  /// At the last solve's M and b (bias columns last), 3 rows per used motion; and the residuals.
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd residuals;
};

/// Leaves out the motions whose error at the fit (`residuals`: 3 rows per used motion) exceeds
/// outlier_factor times the median (and 2 deg), while more than 6 remain, each with a warning;
/// returns how many.
std::size_t drop_outlying_motions(std::vector<Motion>& motions, const Eigen::VectorXd& residuals,
                                  const GyroCalibrationOptions& options, Diagnostics& diagnostics);

/// Each used motion's error predicted by the fit without it, indexed like `motions` (NaN for
/// the others).
std::vector<double> held_out_errors(const std::vector<Motion>& motions, const MotionFit& fit,
                                    const ModelOf& model_of);

}  // namespace plumb::calib::detail
