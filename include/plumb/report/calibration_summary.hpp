#pragma once
/// @file
/// The calibration's summary as text, as `plumb calibrate` prints it: for each sensor the
/// data it used (still start, threshold, poses, motions, samples), the residual before and
/// after, the parameters with their 1-sigma, and the compensation equations.

#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/pipeline.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::report {

struct SummaryOptions {
  bool quiet = false;         ///< leave out the threshold sweep's table
  bool show_poses = false;    ///< every pose's residual before and after
  bool show_motions = false;  ///< every motion's residual before and after
  /// Where a given accelerometer model came from (a file name), for its one line.
  std::string accel_given_by = "the options";

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// The summary of `result` (calibrated from `log`), from the `log:` line on, each line ending
/// in a newline.
/// "file (N samples, R Hz, D s)": the inertial samples, or a magnetometer-only log's own.
std::string log_extent(const io::ImuLog& log);

std::string calibration_summary(const io::ImuLog& log, const calib::CalibrationResult& result,
                                const SummaryOptions& options = {});

/// One candidate of a model choice as its table shows it (the summary, --json, Python).
struct ModelChoiceRow {
  std::string model;  ///< "linear", "quadratic", ..., "g-sensitive + fitted bias"
  int parameters = 0;
  /// Over the poses (motions) its fit used: RMSE of |a| − g [accel output units], or the
  /// gravity-prediction RMS [deg]; unset when it was not fitted.
  std::optional<double> rmse_fit;
  std::optional<double> rmse_held_out;  ///< each pose (motion) predicted by the fit without it
  std::optional<double> t_vs_simplest;  ///< gain over the first candidate [standard errors]
  std::string failure;                  ///< why it was not fitted
  bool chosen = false;
};

/// The rows of a model choice, the simplest candidate first.
std::vector<ModelChoiceRow> model_choice_rows(const calib::AccelModelChoice& choice);
std::vector<ModelChoiceRow> model_choice_rows(const calib::GyroModelChoice& choice);

/// The accelerometer's model-choice table, one line per candidate and the reason, figures in
/// `units` (part of the summary).
std::string accel_model_choice_table(const calib::AccelModelChoice& choice, std::string_view units);

/// The gyroscope model choice for the terminal: a heading, one line per candidate (its
/// parameters, RMS fitted and held out, gain over the simplest in standard errors, the chosen
/// marked) and the reason, each line ending in a newline.
std::string gyro_model_choice_table(const calib::GyroModelChoice& choice);

/// Why the choice kept its model, in one sentence with its figures.
std::string gyro_model_choice_reason(const calib::GyroModelChoice& choice);

}  // namespace plumb::report
