#pragma once
/// @file
/// The accelerometer fit on pose means (seed §3): find T, S, b so that every still pose
/// reads |g|. A closed-form ellipsoid fit of the pose means starts a Levenberg–Marquardt fit
/// (Ceres) of
///
///     min  Σ_i  ( (|T·S·(ā_i − b)| − g) / σ_i )²
///
/// over the pose means ā_i, σ_i being the standard deviation of the pose mean's norm
/// (its sample covariance along the gravity direction, divided by its sample count). An
/// extended model (models::AccelModelKind) refines that solution with its extra terms.

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "plumb/calib/before_model.hpp"
#include "plumb/core/diagnostic.hpp"
#include "plumb/detect/still_pose.hpp"
#include "plumb/models/accel_model.hpp"

namespace plumb::calib {

/// The closed-form start of the accelerometer fit.
enum class AccelStart {
  kEllipsoid,             ///< a general ellipsoid through the pose means
  kAxisAlignedEllipsoid,  ///< an axis-aligned one (the general one was not an ellipsoid)
  kSphere,                ///< a sphere (neither ellipsoid could be fitted)
};
/// "ellipsoid", "axis-aligned ellipsoid", "sphere".
std::string_view to_string(AccelStart s);

/// Options of the fit on pose means.
struct AccelFitOptions {
  /// |g| in the output units; 0 picks the default (1 g, or 9.80665 m/s^2).
  double gravity = 0.0;
  AccelUnits input_units = AccelUnits::kCounts;
  AccelUnits output_units = AccelUnits::kG;
  /// Fewest poses accepted: 9 parameters need 9 poses (and more for a residual).
  std::size_t min_poses = 9;
  /// Refuse when a parameter's error would exceed this many times the pose noise
  /// (dimensionless amplification, see AccelFitSummary::worst_amplification).
  double max_amplification = 20.0;
  /// Warn above this amplification.
  double warn_amplification = 4.0;
  int max_iterations = 200;
  /// Poses whose gravity directions are closer than this count as one orientation [deg].
  double distinct_angle_deg = 10.0;
  /// The model fitted: linear, or linear refined with the extra terms of an extended model.
  models::AccelModelKind model = models::AccelModelKind::kLinear;
  /// The temperature model needs the pose temperatures to span at least this [K].
  double min_temp_span_k = 2.0;

  [[nodiscard]] double gravity_or_default() const;
  bool IsValid(std::string* error) const;
};

/// What the fit found and how far to trust it (Ceres Solver::Summary in spirit).
struct AccelFitSummary {
  FitStatus status = FitStatus::kNotRun;
  std::string solver_message;  ///< the solver's own words on how it stopped
  int iterations = 0;
  models::AccelModel model;    ///< the calibration
  models::AccelModel initial;  ///< the closed-form start
  AccelStart initial_method = AccelStart::kEllipsoid;
  std::vector<double> residual_before;  ///< |a| − g per pose before calibration [out units]
  std::vector<double> residual_after;   ///< |a| − g per pose after calibration [out units]
  double rmse_before = 0.0, rmse_after = 0.0;  ///< over the pose means [out units]
  /// What the residuals before are of: the identity (physical units) or a sphere fit (counts).
  BeforeModel before_model = BeforeModel::kIdentity;
  double gravity = 0.0;       ///< the |g| fitted to [out units]
  double chi2_per_dof = 0.0;  ///< weighted cost per degree of freedom (1 if noise explains it)
  /// 1-sigma of each parameter (order of AccelModel::Params), from the inverse of the
  /// weighted Gauss–Newton information, scaled by max(1, chi2_per_dof).
  models::AccelModel::Params sigma = models::AccelModel::Params::Zero();
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  /// 1-sigma of the extended model's extra parameters (AccelModel::extra_params() order),
  /// from the same covariance; empty for linear.
  Eigen::VectorXd extra_sigma;
  /// The noise each pose's |a| was weighted by [out units] (1 for noiseless input).
  std::vector<double> pose_sigma;
  models::AccelModel before;  ///< the "before" model (see before_model)
  /// Leave-one-pose-out RMSE of |a| − g: each pose predicted by the model fitted without it
  /// [out units]; NaN until cross_validate_accel has run.
  double rmse_held_out = std::numeric_limits<double>::quiet_NaN();
  /// Worst ratio of a parameter's error (bias in g, scale relative, angles in rad) to the
  /// noise of one pose's |a| (in g): 1/sqrt(N) for ideal poses, large when poses do not pin
  /// a parameter. Named parameters in `weak_parameters`.
  double worst_amplification = 0.0;
  std::vector<std::string> weak_parameters;
  /// Each parameter's amplification (AccelModel::Params order); weak above the warn level.
  models::AccelModel::Params amplification = models::AccelModel::Params::Zero();
  std::vector<std::string> missing_orientations;  ///< e.g. "z near -g"
  std::size_t distinct_orientations = 0;          ///< poses at least distinct_angle_deg apart
  /// Few poses, missing orientations, weak parameters, no convergence (Sensor::kAccel).
  Diagnostics diagnostics;
};

/// The name of parameter k of AccelModel::Params ("b_x", ..., "s_z", "t_yx", "t_zx", "t_zy").
std::string_view accel_param_name(int k);

/// One line on a fit: poses, RMSE before -> after, convergence (what a live session shows).
std::string describe(const AccelFitSummary& fit);

/// Fits T, S, b to the poses. Throws DataError when the poses cannot support the fit (too
/// few, or leaving a parameter unpinned), naming the orientations to add.
AccelFitSummary fit_accel(const std::vector<detect::StillPose>& poses,
                          const AccelFitOptions& options);

/// Recomputes residual_before/after and the RMSEs of `fit` over `poses` (each at its own
/// temperature): for a fit made on pieces of the poses (the temperature model's still start).
void score_poses(AccelFitSummary& fit, const std::vector<detect::StillPose>& poses);

/// r = |T·S·(a_raw − b)| − g for parameters p (AccelModel::Params order), with its analytic
/// gradient dr/dp when `jacobian` is not null.
double accel_norm_residual(const models::AccelModel::Params& p, const Eigen::Vector3d& a_raw,
                           double gravity, Eigen::Matrix<double, 1, 9>* jacobian);

}  // namespace plumb::calib
