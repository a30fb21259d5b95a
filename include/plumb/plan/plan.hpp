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
///
/// The gyroscope part (plan_gyro) predicts the scatter of calibrate_gyro's M (and b_g) the
/// same way: its residual r_i = ĝ_{i+1} − R_i(M, b)ᵀ·ĝ_i for every motion, unweighted, at
/// the nominal model (M = I, raw rates in rad/s), over the planned rotations, each about a
/// fixed axis (minimum-jerk by default, or at a constant rate). Least squares gives δθ =
/// −(JᵀJ)⁻¹Jᵀ·δr, so the covariance is the sandwich (JᵀJ)⁻¹·Jᵀ·Σ·J·(JᵀJ)⁻¹ with Σ the residuals'
/// noise: the angle random walk over each integration (σ_c,gyro·√T, T the move plus the detector's
/// losses at both pose ends), the noise of the gravity directions (the accelerometer's mean over a
/// second at each pose end, σ_c,accel/(g·√1 s) per tangential axis, correlated when the two ends of
/// one pose overlap), and, with the bias held at the still start's mean, that mean's error
/// (σ_c,gyro/√T_start) carried through every motion.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "plumb/detect/static_detector.hpp"
#include "plumb/models/accel_model.hpp"
#include "plumb/models/gyro_model.hpp"

namespace plumb::plan {

/// A protocol to plan for. Units: `accel_noise_density` and `gravity` share one unit (g or
/// m/s^2), which is then the unit of the predicted bias sigmas.
struct AccelPlanOptions {
  int poses = 24;              ///< still poses, the still start included
  double hold_s = 3.0;         ///< time each pose is held still [s]
  double still_start_s = 0.0;  ///< still start (the first pose) [s]; 0: like the others
  /// The detector that will find the poses: each loses its variance window and the trim at
  /// both ends (window_s + 2·trim_s, 1.2 s by default) and must keep min_pose_s.
  detect::StaticDetectorOptions detector;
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
  /// An extended model to plan for (quadratic or asymmetric; the temperature model's
  /// precision depends on the warm-up, which a protocol does not say): its extra terms'
  /// 1-sigma, and the nine's with those terms free.
  models::AccelModelKind model = models::AccelModelKind::kLinear;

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
  /// With an extended model: 1-sigma of its extra terms (AccelModel::extra_params() order;
  /// q in 1/unit, α in 1), and `sigma` is then the nine's with the extra terms fitted too.
  Eigen::VectorXd extra_sigma;
  double extra_amplification = 0.0;  ///< worst dimensionless amplification of an extra term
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

/// How a planned rotation's rate runs over its move. The profile does not change how the
/// fit sees M (a rotation about a fixed axis is Exp(M·φ) whatever its rate), only how a bias
/// error accumulates during the move.
enum class MoveProfile {
  /// The angle turned goes as 10τ³ − 15τ⁴ + 6τ⁵ of the whole (τ the fraction of the move):
  /// a hand's smooth start and stop, and sim::simulate_protocol's moves.
  kMinimumJerk,
  kConstantRate,  ///< the same rate throughout the move
};

/// The gyroscope part of a plan: the accelerometer protocol plus the gyro's noise and moves.
struct GyroPlanOptions {
  /// Poses, holds, rate, detector, gravity directions, and the accelerometer's noise (it
  /// sets the noise of the gravity directions the motions are compared with).
  AccelPlanOptions protocol;
  double gyro_noise_density = 0.0;  ///< white noise [rad/s/√Hz] (angle random walk); > 0
  double move_s = 2.0;              ///< each rotation between consecutive poses [s]
  MoveProfile profile = MoveProfile::kMinimumJerk;  ///< how the rate runs over a move
  /// Fit the bias with the motions (calibrate --gyro-bias fit); else the still start's mean.
  bool fit_bias = false;
  /// Body rotation of each motion i -> i+1, a rotation vector [rad] in the body frame at
  /// its start (R_i maps vectors of the body at pose i+1 into the body at pose i), one per
  /// motion; empty: the shortest rotation between consecutive gravity directions.
  std::vector<Eigen::Vector3d> rotations;
  /// The gyro fit takes each pose end's gravity direction from this much data [s]
  /// (calibrate_gyro: one second).
  double direction_window_s = 1.0;
  /// An M entry whose sigma exceeds this many times the median M entry's is weak [1].
  double warn_factor = 3.0;
  /// An axis the rotations turn about less than this fraction of the most turned axis is
  /// weakly excited (calibrate_gyro warns at the same fraction) [1].
  double min_turn_fraction = 0.15;

  bool IsValid(std::string* error) const;
};

/// The expected precision of the gyroscope fit.
struct GyroPlan {
  std::vector<Eigen::Vector3d> rotations;  ///< each motion's rotation vector [rad]
  std::size_t motions = 0;
  double integrated_s = 0.0;         ///< time each motion is integrated over [s]: move + losses
  double sigma_angle_rad = 0.0;      ///< angle random walk over one motion [rad]
  double sigma_direction_rad = 0.0;  ///< noise of one pose end's gravity direction [rad]
  /// Expected 1-sigma (GyroModel::Params order: bias [rad/s], M row-major [1]); the bias's
  /// is the still start mean's unless fit_bias.
  models::GyroModel::Params sigma = models::GyroModel::Params::Zero();
  /// Covariance of M (row-major) and, with fit_bias, b: 9 × 9 or 12 × 12.
  Eigen::MatrixXd covariance;
  Eigen::Vector3d turned_rad = Eigen::Vector3d::Zero();  ///< Σ |rotation component| per axis
  std::vector<std::string> weak_parameters;              ///< M entries above the warn level
  std::vector<std::string> advice;                       ///< what to change, if anything
};

/// Names of the gyroscope parameters in GyroModel::Params order ("b_gx" .. "M_zz").
const std::vector<std::string>& gyro_param_names();

/// The shortest rotation (vector [rad], body frame at pose i) carrying gravity direction
/// `from` (pose i) onto `to` (pose i+1): R·to = from. Opposite directions: a half turn
/// about the axis perpendicular to `from` nearest to the sensor's x, y or z in turn.
Eigen::Vector3d shortest_rotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

/// d r / d(M row-major, b) of one motion's residual r = ĝ_to − R(M, b)ᵀ·ĝ_from at M = I,
/// b = 0: the body turns by `rotation` [rad] about a fixed axis over `move_s` as `profile`
/// says, still for `before_s` and `after_s` of the integration either side (3 × 12).
Eigen::Matrix<double, 3, 12> gyro_motion_jacobian(const Eigen::Vector3d& g_from,
                                                  const Eigen::Vector3d& rotation, double move_s,
                                                  double before_s, double after_s,
                                                  MoveProfile profile = MoveProfile::kConstantRate);

/// Expected 1-sigma of the gyroscope parameters calibrate_gyro fits for `options`. Throws
/// DataError when the motions cannot determine them (fewer than 4, or rotations that never
/// turn about an axis), naming what to add.
GyroPlan plan_gyro(const GyroPlanOptions& options);

}  // namespace plumb::plan
