#pragma once
/// @file
/// Accelerometer multi-position calibration (seed §3): find T, S, b so that every still pose
/// reads |g|. A closed-form ellipsoid fit of the pose means starts a Levenberg–Marquardt fit
/// (Ceres) of
///
///     min  Σ_i  ( (|T·S·(ā_i − b)| − g) / σ_i )²
///
/// over the pose means ā_i, σ_i being the standard deviation of the pose mean's norm
/// (its sample covariance along the gravity direction, divided by its sample count).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/still_pose.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/models/accel_model.hpp"
#include "plumb/signal/static_detector.hpp"

namespace plumb::calib {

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

  [[nodiscard]] double gravity_or_default() const;
  bool IsValid(std::string* error) const;
};

/// What the fit found and how far to trust it (Ceres Solver::Summary in spirit).
struct AccelFitSummary {
  std::string message = "not run";
  bool converged = false;
  int iterations = 0;
  models::AccelModel model;             ///< the calibration
  models::AccelModel initial;           ///< the closed-form start
  std::string initial_method;           ///< "ellipsoid", "axis-aligned ellipsoid" or "sphere"
  std::vector<double> residual_before;  ///< |a| − g per pose before calibration [out units]
  std::vector<double> residual_after;   ///< |a| − g per pose after calibration [out units]
  double rmse_before = 0.0, rmse_after = 0.0;  ///< over the pose means [out units]
  /// "identity" (raw already in physical units) or "sphere fit" (raw counts: offset and one
  /// scale, the least a calibration must do to make counts physical).
  std::string before_model;
  double gravity = 0.0;       ///< the |g| fitted to [out units]
  double chi2_per_dof = 0.0;  ///< weighted cost per degree of freedom (1 if noise explains it)
  /// 1-sigma of each parameter (order of AccelModel::Params), from the inverse of the
  /// weighted Gauss–Newton information, scaled by max(1, chi2_per_dof).
  models::AccelModel::Params sigma = models::AccelModel::Params::Zero();
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  /// Worst ratio of a parameter's error (bias in g, scale relative, angles in rad) to the
  /// noise of one pose's |a| (in g): 1/sqrt(N) for ideal poses, large when poses do not pin
  /// a parameter. Named parameters in `weak_parameters`.
  double worst_amplification = 0.0;
  std::vector<std::string> weak_parameters;
  std::vector<std::string> missing_orientations;  ///< e.g. "z near -g"
  std::size_t distinct_orientations = 0;          ///< poses at least distinct_angle_deg apart
  std::vector<std::string> warnings;

  /// One paragraph: poses, RMSE before -> after, convergence.
  [[nodiscard]] std::string BriefReport() const;
};

/// Fits T, S, b to the poses. Throws DataError when the poses cannot support the fit (too
/// few, or leaving a parameter unpinned), naming the orientations to add.
AccelFitSummary fit_accel(const std::vector<StillPose>& poses, const AccelFitOptions& options);

/// r = |T·S·(a_raw − b)| − g for parameters p (AccelModel::Params order), with its analytic
/// gradient dr/dp when `jacobian` is not null.
double accel_norm_residual(const models::AccelModel::Params& p, const Eigen::Vector3d& a_raw,
                           double gravity, Eigen::Matrix<double, 1, 9>* jacobian);

/// Options of the whole accelerometer calibration from a log.
struct AccelCalibrationOptions {
  signal::StaticDetectorOptions detector;
  /// Fixed still threshold (× the still start's variance); unset: chosen from sweep_factors.
  std::optional<double> threshold_factor;
  std::vector<double> sweep_factors = {2, 3, 4, 5, 6, 8, 10, 13, 16, 20, 30, 50};
  /// Consecutive still intervals closer than this in direction are one pose [deg].
  double merge_angle_deg = 2.0;
  /// Units of the raw readings; unset: the log's, else detected from the still start.
  std::optional<AccelUnits> input_units;
  /// Output units; unset: the input units if physical, else g.
  std::optional<AccelUnits> output_units;
  /// |g| in output units; 0: 1 g or 9.80665 m/s^2.
  double gravity = 0.0;
  AccelFitOptions fit;  ///< units and gravity are filled from the fields above
};

/// One threshold tried by the sweep.
struct ThresholdTrial {
  double factor = 0.0;
  std::size_t poses = 0;
  double rmse_after = 0.0;  ///< over pose means [out units]
  /// sqrt(Σr² / (N − 9)): the residual standard deviation per pose, unbiased for the pose
  /// count, so thresholds that keep fewer poses are not favoured (imu_tk compares raw
  /// costs, which are).
  double sigma_hat = 0.0;
  std::string failure;  ///< why this threshold could not be used, if it could not
};

struct AccelCalibration {
  signal::StillStart still_start;
  double threshold_factor = 0.0;
  bool threshold_auto = false;
  std::vector<ThresholdTrial> sweep;
  std::vector<StillPose> poses;
  AccelFitSummary fit;
  std::vector<std::string> notes;  ///< decisions (units detected, threshold chosen)
};

/// Units of an accelerometer whose still reading has norm `norm`: about 1 is g, about 9.8
/// is m/s^2, anything else raw counts.
AccelUnits detect_accel_units(double norm);

/// The still start and poses of `log` (at `threshold_factor`) with a given, not fitted,
/// accelerometer model: for calibrating the gyroscope against a known accelerometer (one from
/// an earlier session, or a vendor's) when this log's poses cannot pin the accelerometer.
AccelCalibration accel_with_known_model(const io::ImuLog& log, const models::AccelModel& model,
                                        const signal::StaticDetectorOptions& detector,
                                        double threshold_factor, double merge_angle_deg = 2.0);

/// Detects the still start and the poses, chooses the threshold, fits. Throws DataError
/// (no still start, too few poses, unpinned parameters) with what to record differently.
AccelCalibration calibrate_accel(const io::ImuLog& log, const AccelCalibrationOptions& options);

}  // namespace plumb::calib
