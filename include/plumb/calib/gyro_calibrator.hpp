#pragma once
/// @file
/// Gyroscope calibration without a turntable (seed §3, imu_tk's method): the accelerometer's
/// still poses give the gravity direction before and after every hand rotation; integrating
/// the calibrated rate over the rotation must carry the first direction onto the second.
///
///     min over M (and b_g)   Σ_motions | ĝ_{i+1} − R(∫ M·(w_raw − b_g) dt)ᵀ · ĝ_i |²
///
/// ĝ are the gravity directions over the last second of pose i and the first second of pose
/// i+1 (a hand-held pose tilts a little while it is held), and
/// R(·) is the body rotation from the end of pose i to the start of pose i+1, integrated with
/// a 4th-order Magnus step per sample interval, the rate between samples taken from a cubic
/// through the four nearest samples at their real timestamps (jitter and uneven steps are
/// fine); its Jacobian in closed form (plumb/calib/motion_integration.hpp, docs/gyro_fit.md).
///
/// Initialisation needs no nominal scale: M = s·diag(±1, ±1, ±1), signs and s in closed form
/// from the angle each motion turns about its integrated raw rates' axis (docs/gyro_start.md;
/// raw counts or 131 LSB per deg/s alike), then Levenberg–Marquardt on all 9 (or 12) parameters.

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "plumb/calib/accel_calibrator.hpp"
#include "plumb/calib/before_model.hpp"
#include "plumb/core/diagnostic.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/models/gyro_model.hpp"

namespace plumb::calib {

/// Choosing the gyroscope model by held-out motions (`--gyro-model auto`,
/// docs/gyro_model_choice.md): every candidate is fitted, each used motion predicted by the
/// fit made without it, and a richer model replaces the simplest only when its held-out
/// errors are lower by more than `min_t` standard errors of the paired differences of squared
/// errors and by `min_gain` of the RMS (the accelerometer's rule, accel_model_choice.hpp).
struct GyroModelChoiceOptions {
  bool vary_g_sensitivity = true;  ///< try plain and g-sensitive (else `g_sensitive` as given)
  /// Try the still start's bias and a fitted one (else `fit_bias` as given); never with
  /// `bias_temperature`.
  bool vary_bias = true;
  double min_t = 2.0;      ///< standard errors the held-out gain must exceed
  double min_gain = 0.05;  ///< fraction the held-out RMS must fall by
  /// Leave each motion out by an exact refit instead of the one Gauss–Newton step from the
  /// full fit (for checking the step; some ten times slower).
  bool exact_refits = false;
  bool IsValid(std::string* error) const;
};

struct GyroCalibrationOptions {
  /// Units of the raw rates; unset: the log's, else counts unless the still start looks
  /// physical (|bias| below 0.5 rad/s is read as rad/s only when given).
  std::optional<GyroUnits> input_units;
  GyroUnits output_units = GyroUnits::kRadPerSecond;
  /// Refine the bias in the fit; otherwise it is the mean of the still start (imu_tk).
  bool fit_bias = false;
  /// Also estimate the g-sensitivity G (the rate a gyro reads in proportion to the specific
  /// force): w = M·(raw − b) − G·a. G and b then come from the still poses (their mean rates
  /// against their calibrated accelerations), M from the motions with G·a taken out.
  bool g_sensitive = false;
  /// Model the bias as linear in temperature (bias_vs_temperature's line, from the still
  /// start in pieces and the still poses): every sample's rate is corrected by the line at its
  /// temperature. Needs a temperature column spanning at least min_temp_span_k.
  bool bias_temperature = false;
  double min_temp_span_k = 1.0;
  /// A motion whose residual exceeds this many times the median (and 2 deg) is left out.
  double outlier_factor = 5.0;
  int max_iterations = 100;
  /// Choose g_sensitive and fit_bias (whichever `choice` leaves free) by held-out motions;
  /// false: the model the fields above say.
  bool choose_model = true;
  GyroModelChoiceOptions choice;
  /// Threads the calibration may use: the model choice fits this many of its independent
  /// candidate groups at once (one per g-sensitivity), each solve on the threads left over; a
  /// single fit's solver evaluates its motions on all of them.
  int num_threads = 2;
  bool IsValid(std::string* error) const;
};

/// Why a motion was not used in the gyroscope fit.
enum class MotionLeftOut {
  kNone,          ///< it was used
  kSaturated,     ///< gyro samples pinned at the sensor's range
  kTimestampGap,  ///< a gap in the timestamps inside it
  kOutlier,       ///< its residual at the fit far beyond the others' (bumped, or too fast)
};

/// One motion between consecutive still poses.
struct MotionResidual {
  std::size_t from_pose = 0, to_pose = 0;  ///< indices into the accelerometer's poses
  double t_begin_s = 0.0, t_end_s = 0.0;   ///< [s]
  double rotation_deg = 0.0;               ///< angle turned, by the calibrated gyro [deg]
  double residual_before_deg = 0.0;        ///< gravity-prediction error of the initial model [deg]
  double residual_after_deg = 0.0;         ///< and of the calibration [deg]
  bool used = true;
  MotionLeftOut left_out = MotionLeftOut::kNone;  ///< why it was not used
  /// The figure the reason quotes: saturated samples [1], the gap [s] or the residual [deg].
  double left_out_figure = 0.0;
  double outlier_limit_deg = 0.0;  ///< an outlier's limit [deg]
};

/// Why `m` was left out in words, with its figures ("3 saturated gyro samples", "a 0.250 s gap
/// in the timestamps", "residual 9.10 deg, over 2.00 deg (bumped, or too fast?)"); empty when it
/// was used.
std::string left_out_reason(const MotionResidual& m);

/// Gyro bias against temperature, from the still intervals.
struct BiasTemperatureLine {
  Eigen::Vector3d slope = Eigen::Vector3d::Zero();        ///< [gyro input units / degC]
  Eigen::Vector3d bias_at_ref = Eigen::Vector3d::Zero();  ///< [gyro input units]
  Eigen::Vector3d slope_sigma = Eigen::Vector3d::Zero();  ///< 1-sigma of slope
  Eigen::Vector3d bias_sigma = Eigen::Vector3d::Zero();   ///< 1-sigma of bias_at_ref
  double ref_temp_c = 0.0, span_c = 0.0;
  std::size_t points = 0;
};

/// One candidate of the gyroscope model choice.
struct GyroModelTrial {
  bool g_sensitive = false, fit_bias = false;
  int parameters = 12;                     ///< M, b (and G)
  std::optional<models::GyroModel> model;  ///< unset when it could not be fitted
  double rms_fit_deg = 0.0;                ///< gravity-prediction RMS over the motions its fit used
  /// Each motion's error predicted by the fit without it, indexed like the motions; NaN for a
  /// motion the fit did not use (left out before the fit or as an outlier).
  std::vector<double> held_out_deg;
  double rms_held_out_deg = 0.0;  ///< over the motions every candidate used
  double t_vs_simplest = 0.0;     ///< paired t of the gain over the first trial (0 for it)
  /// kConverged or kNoConvergence when fitted; kRefused when the data cannot support it.
  FitStatus status = FitStatus::kNotRun;
  std::string failure;  ///< why it was not fitted (kRefused), as the user reads it
  [[nodiscard]] std::string name() const;
};

/// Why the model choice kept the model it kept.
enum class GyroChoiceReason {
  kRicherPredictsBetter,  ///< a richer model passed the rule; the best of those passing kept
  kNoneBetter,            ///< no richer model passed it; the simplest kept
};

/// The gyroscope model choice: every candidate, the one kept and why (report/ renders it).
struct GyroModelChoice {
  std::vector<GyroModelTrial> trials;  ///< the simplest first
  std::size_t chosen = 0;
  std::size_t compared_motions = 0;  ///< motions used by every candidate's fit
  GyroChoiceReason reason = GyroChoiceReason::kNoneBetter;
  /// The rule's thresholds, as the reason quotes them: standard errors [1] and fraction [1].
  double min_t = 0.0, min_gain = 0.0;
};

struct GyroCalibration {
  FitStatus status = FitStatus::kNotRun;  ///< kConverged, kNoConvergence, or kNotRun
  std::string solver_message;             ///< the solver's own words on how it ended
  int iterations = 0;
  models::GyroModel model;
  models::GyroModel initial;  ///< the scale-and-signs start
  bool bias_fitted = false;   ///< the bias was refined with the motions (options.fit_bias)
  std::vector<MotionResidual> motions;
  std::size_t motions_used = 0;
  double rms_before_deg = 0.0;  ///< RMS gravity-prediction error of `initial` over used motions
  double rms_after_deg = 0.0;   ///< and of `model`
  /// What `rms_before_deg` is of: kIdentity (physical units) or kScaleOnly (raw counts: the
  /// scale-and-signs start).
  BeforeModel before_model = BeforeModel::kScaleOnly;
  models::GyroModel::Params sigma = models::GyroModel::Params::Zero();  ///< 1-sigma
  /// Covariance of the matrix M's entries (row-major, GyroModel::Params order after the bias)
  /// [(output/input units)²], whose diagonal is sigma's tail; zero when not computed. The
  /// bias's own covariance is diagonal (sigma's head): its error is the still start's mean.
  Eigen::Matrix<double, 9, 9> matrix_covariance = Eigen::Matrix<double, 9, 9>::Zero();
  /// Always computed with a temperature column (the line the bias follows); the model uses it
  /// with options.bias_temperature, then model.bias_temp = slope with 1-sigma below.
  std::optional<BiasTemperatureLine> bias_vs_temperature;
  Eigen::Vector3d bias_temp_sigma = Eigen::Vector3d::Zero();
  /// The still poses' mean rates against their calibrated accelerations: rate = b + H·a.
  /// Reported whatever the model, as the evidence for or against g-sensitivity.
  struct PoseRates {
    std::size_t poses = 0;
    double spread_constant = 0.0;  ///< RMS of the pose means about their mean [output units]
    double spread_linear = 0.0;    ///< RMS about b + H·a [output units]
    double f_statistic = 0.0;      ///< of the 9 H terms against the residual (F(9, 3n−12))
  };
  std::optional<PoseRates> pose_rates;
  /// 1-sigma of model.g_sensitivity (g-sensitive model only) [output units per m/s²].
  Eigen::Matrix3d g_sensitivity_sigma = Eigen::Matrix3d::Zero();
  /// With options.choose_model: the candidates and the choice (model above is the chosen).
  std::optional<GyroModelChoice> model_choice;
  /// What the fit found on the way (Sensor::kGyro): left-out motions, weak excitation, a
  /// g-sensitivity left unmodelled, no convergence (warnings); the units assumed (a note).
  Diagnostics diagnostics;
};

/// Calibrates the gyroscope of `log` against the accelerometer calibration `accel` (its
/// poses and model), or with options.choose_model each candidate and keeps the one the
/// held-out motions choose. Throws DataError when the motions cannot support the fit.
GyroCalibration calibrate_gyro(const io::ImuLog& log, const AccelCalibration& accel,
                               const GyroCalibrationOptions& options);

/// Maps a raw accelerometer reading to the frame the gyro model maps into (an accelerometer
/// calibration's apply()).
using AccelToFrame = std::function<Eigen::Vector3d(const Eigen::Vector3d& accel_raw)>;
/// The same at a temperature [degC] (NaN without one), for a temperature accelerometer model.
using AccelToFrameAt =
    std::function<Eigen::Vector3d(const Eigen::Vector3d& accel_raw, double temp_c)>;

/// Body rotation R_a_b from sample `begin` to sample `end` of the log under `model` (vectors
/// of the body at `end` expressed in the body at `begin`), integrated as calibrate_gyro does.
/// A g-sensitive model needs `accel_mps2`: raw accelerometer reading at its temperature ->
/// calibrated, in m/s².
Eigen::Quaterniond integrate_rotation(const io::ImuLog& log, std::size_t begin, std::size_t end,
                                      const models::GyroModel& model,
                                      const AccelToFrameAt& accel_mps2 = {});

/// Gravity-prediction error [deg] of `model` for every motion between consecutive `poses`,
/// gravity taken through `to_frame`. For comparing calibrations on one log, e.g. against
/// imu_tk's parameters. A g-sensitive `model` takes the specific force from `to_frame` too,
/// times `frame_to_mps2` (to_frame's units to m/s²).
std::vector<double> gravity_prediction_errors_deg(const io::ImuLog& log,
                                                  const std::vector<detect::StillPose>& poses,
                                                  const AccelToFrame& to_frame,
                                                  const models::GyroModel& model,
                                                  double frame_to_mps2 = 1.0);
/// The same with gravity taken at each pose end's mean temperature.
std::vector<double> gravity_prediction_errors_deg(const io::ImuLog& log,
                                                  const std::vector<detect::StillPose>& poses,
                                                  const AccelToFrameAt& to_frame,
                                                  const models::GyroModel& model,
                                                  double frame_to_mps2 = 1.0);

}  // namespace plumb::calib
