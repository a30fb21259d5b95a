#pragma once
/// @file
/// Planning a recording before making it: the expected 1-sigma of each accelerometer
/// parameter for a protocol (pose count, hold time, rate, noise density), from the same
/// weighted Gauss–Newton information JᵀWJ that fit_accel inverts for its uncertainty, evaluated
/// at the nominal model (identity: raw readings already in the output units, |a| = g).
///
/// Noise convention (as in sim::ProtocolOptions): white noise of continuous density σ_c
/// [unit/√Hz] is σ_c·√rate per sample, so a pose mean over n = hold·rate samples has
/// σ_pose = σ_c·√rate/√n = σ_c/√hold along gravity, exactly the weight fit_accel gives it.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "plumb/models/accel_model.hpp"
#include "plumb/signal/static_detector.hpp"

namespace plumb::calib {

/// A protocol to plan for. Units: `accel_noise_density` and `gravity` share one unit (g or
/// m/s^2), which is then the unit of the predicted bias sigmas.
struct AccelPlanOptions {
  int poses = 24;              ///< still poses, the still start included
  double hold_s = 3.0;         ///< time each pose is held still [s]
  double still_start_s = 0.0;  ///< still start (the first pose) [s]; 0: like the others
  /// The detector that will find the poses: each loses its variance window and the trim at
  /// both ends (window_s + 2·trim_s, 1.2 s by default) and must keep min_pose_s.
  signal::StaticDetectorOptions detector;
  double rate_hz = 100.0;            ///< sample rate [Hz]
  double accel_noise_density = 0.0;  ///< white noise [unit/√Hz]; > 0
  double gravity = 1.0;              ///< |g| in the same unit (1 for g, 9.80665 for m/s^2)
  /// Gravity directions in the sensor frame (need not be unit), cycled to `poses`; empty:
  /// default_plan_directions().
  std::vector<Eigen::Vector3d> directions;
  /// Refuse above this noise amplification, warn above the other (fit_accel's defaults).
  double max_amplification = 20.0;
  double warn_amplification = 4.0;
  /// Directions closer than this count as one orientation [deg] (as in fit_accel).
  double distinct_angle_deg = 10.0;

  bool IsValid(std::string* error) const;
};

/// The expected precision of the protocol.
struct AccelPlan {
  std::vector<Eigen::Vector3d> directions;  ///< unit gravity direction of each pose used
  double kept_s = 0.0;      ///< still time the detector keeps of each (non-start) pose [s]
  double sigma_pose = 0.0;  ///< noise of one (non-start) pose mean's |a| [unit]
  /// Expected 1-sigma of each parameter (AccelModel::Params order: bias [unit], scale
  /// [relative, 1 = 100 %], nonorthogonality [rad]).
  models::AccelModel::Params sigma = models::AccelModel::Params::Zero();
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();  ///< (JᵀWJ)⁻¹
  /// Condition number of the information in dimensionless parameters (bias in g, relative
  /// scale, angle): the ratio of its largest to its smallest eigenvalue.
  double condition_number = 0.0;
  /// Worst ratio of a dimensionless parameter's sigma to one pose's noise (in g), as
  /// AccelFitSummary::worst_amplification; 1/√N for ideal poses.
  double worst_amplification = 0.0;
  std::vector<std::string> weak_parameters;       ///< amplification above the warn level
  std::vector<std::string> missing_orientations;  ///< e.g. "z near -g"
  std::size_t distinct_orientations = 0;
  double recording_s = 0.0;         ///< total still time held [s] (moves between poses not counted)
  std::vector<std::string> advice;  ///< what to change, if anything
};

/// Names of the accelerometer parameters in AccelModel::Params order ("b_x" .. "t_zy").
const std::vector<std::string>& accel_param_names();

/// The orientations the README recommends: the 6 faces, then the 8 corners, then the 12
/// edges of a cube (26 unit directions), ordered so that any prefix of 9 or more is spread.
std::vector<Eigen::Vector3d> default_plan_directions();

/// Gravity directions from text: one `x y z` (spaces or commas) a line; blank lines and
/// `#` comments skipped. Throws InputError naming `source` and the line that is not three
/// numbers or is zero.
std::vector<Eigen::Vector3d> parse_plan_directions(const std::string& text,
                                                   const std::string& source);

/// Expected 1-sigma of the 9 accelerometer parameters for `options`: σ scales as
/// density/√(hold − window − 2·trim). Throws DataError when the protocol cannot determine
/// them (fewer than 9 poses or distinct orientations, holds the detector would drop, or a
/// parameter amplified beyond max_amplification), naming what to add.
AccelPlan plan_accel(const AccelPlanOptions& options);

}  // namespace plumb::calib
