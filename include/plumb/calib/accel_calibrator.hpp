#pragma once
/// @file
/// Accelerometer multi-position calibration from a log: the still start and the poses are
/// detected, the still threshold chosen, and the model fitted on the pose means
/// (accel_fit.hpp), or chosen among the extended models (accel_model_choice.hpp).

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/accel_fit.hpp"
#include "plumb/calib/accel_model_choice.hpp"
#include "plumb/calib/accel_quasi_static.hpp"
#include "plumb/detect/static_detector.hpp"
#include "plumb/detect/still_pose.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/models/accel_model.hpp"

namespace plumb::calib {

/// Options of the whole accelerometer calibration from a log.
struct AccelCalibrationOptions {
  detect::StaticDetectorOptions detector;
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
  /// fit.model is the model fitted (linear by default); with `choose_model` the model is
  /// chosen by leave-one-pose-out cross-validation among `choice.candidates` instead.
  AccelFitOptions fit;  ///< units and gravity are filled from the fields above
  bool choose_model = false;
  AccelModelChoiceOptions choice;
  /// The temperature model's still start is cut into pieces of about this length [s] (at
  /// most 12), so that its warm-up drift shows.
  double temperature_piece_s = 5.0;
  /// The data fitted: still poses, the quasi-static samples of a slow motion, both, or
  /// chosen (docs/accel_tumble.md). The motion's samples are fitted with the linear model.
  /// auto (the default): the poses, joined by the motion when it predicts held-out poses
  /// better, or when the poses leave parameters weakly determined and the motion shrinks
  /// each one's sigma by weak_sigma_ratio or more (predicting the held-out poses no worse);
  /// the tumble when the poses are refused for want of still poses.
  AccelData data = AccelData::kAuto;
  QuasiStaticOptions quasi_static;
  double weak_sigma_ratio = 2.0;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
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
  FitStatus status = FitStatus::kNotRun;  ///< kRefused: `failure` says why
  std::string failure;                    ///< why this threshold could not be used
};

/// Why the accelerometer fit used the data it did (AccelCalibration::data).
enum class AccelDataReason {
  kStillPoses,            ///< the still poses, as asked (data: poses)
  kAsked,                 ///< the motion's samples alone or with the poses, as asked
  kExtendedModelKept,     ///< auto with an extended model: the motion fits the linear model only
  kNoUsablePoses,         ///< no usable still poses: the tumble stands in (`detail` says why)
  kMotionAddsNothing,     ///< the motion's samples could not be fitted (`detail` says why)
  kMotionPredictsBetter,  ///< held-out poses predicted better with the motion
  kMotionNotBetter,       ///< held-out poses not predicted better with the motion
  /// The poses leave parameters weakly determined and the motion determines them: their
  /// sigma falls by min_sigma_ratio or more, and the held-out poses are predicted no worse.
  kMotionDeterminesWeak,
};

/// The data choice and the figures it was made on.
struct AccelDataChoice {
  AccelDataReason reason = AccelDataReason::kStillPoses;
  /// The refusal that decided it (kNoUsablePoses, kMotionAddsNothing), as the user reads it.
  std::string detail;
  /// With the held-out comparison: the still poses compared, the held-out RMSE of |a| − g
  /// over them with and without the motion [out units], and the paired gain's t.
  std::size_t poses_compared = 0;
  double rmse_with_motion = std::numeric_limits<double>::quiet_NaN();
  double rmse_without_motion = std::numeric_limits<double>::quiet_NaN();
  double gain_t = 0.0;
  /// With a weak pose set: the weakly determined parameters, their smallest shrink of
  /// sigma with the motion (poses alone / both) [1], and the worst noise amplification
  /// without and with it (AccelFitSummary::worst_amplification) [1].
  std::vector<std::string> weak_parameters{};
  double weak_sigma_ratio = std::numeric_limits<double>::quiet_NaN();
  double amplification_without_motion = std::numeric_limits<double>::quiet_NaN();
  double amplification_with_motion = std::numeric_limits<double>::quiet_NaN();
};

struct AccelCalibration {
  detect::StillStart still_start;
  double threshold_factor = 0.0;
  bool threshold_auto = false;
  std::vector<ThresholdTrial> sweep;
  std::vector<detect::StillPose> poses;
  AccelFitSummary fit;
  /// The leave-one-pose-out residuals of fit.model (fit.rmse_held_out is their RMS).
  AccelCrossValidation cross_validation;
  std::optional<AccelModelChoice> model_choice;  ///< with choose_model: the table
  /// Decisions (units detected, threshold chosen, the data), in order; the fit's own warnings
  /// are fit.diagnostics.
  Diagnostics diagnostics;
  /// The data the fit used: kPoses, kTumble (no still start, no poses) or kBoth.
  AccelData data = AccelData::kPoses;
  AccelDataChoice data_choice;  ///< why this data
  /// The quasi-static windows fitted (kTumble, kBoth), in time order, and their figures.
  std::vector<detect::StillPose> quasi_static;
  QuasiStaticSummary quasi_static_summary;
};

/// The data choice in one sentence, figures in `units` (what the summary's `data:` line and
/// the data note say).
std::string describe(const AccelDataChoice& choice, std::string_view units);

/// Units of an accelerometer whose still reading has norm `norm`: about 1 is g, about 9.8
/// is m/s^2, anything else raw counts.
AccelUnits detect_accel_units(double norm);

/// The still start and poses of `log` (at `threshold_factor`) with a given, not fitted,
/// accelerometer model: for calibrating the gyroscope against a known accelerometer (one from
/// an earlier session, or a vendor's) when this log's poses cannot pin the accelerometer.
AccelCalibration accel_with_known_model(const io::ImuLog& log, const models::AccelModel& model,
                                        const detect::StaticDetectorOptions& detector,
                                        double threshold_factor, double merge_angle_deg = 2.0);

/// Detects the still start and the poses, chooses the threshold, fits. Throws DataError
/// (no still start, too few poses, unpinned parameters) with what to record differently.
AccelCalibration calibrate_accel(const io::ImuLog& log, const AccelCalibrationOptions& options);

}  // namespace plumb::calib
