#pragma once
/// @file
/// The machine-readable summary of one `plumb calibrate` or `plumb noise` run (`--json`),
/// for scripts on a production line: one JSON object on stdout, written whether the run
/// succeeded or not, so a script reads the outcome, the figures and the warnings from one
/// place and the exit code agrees with `exit_code`:
///
///     {
///       "plumb": "0.2.0", "command": "calibrate",
///       "exit_code": 0, "status": "ok", "error": null,
///       "log": {"source": "rec.csv", "samples": 24000, "rate_hz": 100, "duration_s": 240},
///       "warnings": ["..."],
///       "diagnostics": [{"code": "weak_pose_set", "severity": "warning",
///                        "sensor": "accelerometer", "message": "...", "values": {...}}],
///       "written": ["calib.yaml"],
///       "calibration": { the calibration file as JSON (formats/json.hpp): parameters, sigma,
///                        fit.rmse_before / rmse_after, ... },
///       "noise": {"axes": [{"name": "accel x", "unit": "m/s^2", "white": .., ...}]}
///     }
///
/// `status` names the exit code: ok, usage, bad_input, unsupported, internal. `calibration`
/// is present after a calibration fitted, `noise` after a noise analysis; both are absent
/// on failure. Numbers are written at full precision, NaN and infinity as null.

#include <optional>
#include <string>
#include <vector>

#include "errors.hpp"
#include "plumb/core/diagnostic.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/report/calibration_summary.hpp"

namespace plumb::cli {

/// What one run did.
struct RunSummary {
  std::string command;                 ///< "calibrate" or "noise"
  ExitCode exit_code = ExitCode::kOk;  ///< what the process exits with
  std::string error;                   ///< the one-line message when exit_code is not kOk
  std::string log;                     ///< the log(s) read; empty if none was read
  std::size_t samples = 0;             ///< samples read
  double rate_hz = 0;                  ///< mean sampling rate [Hz]
  double duration_s = 0;               ///< span of the log [s]
  /// An autopilot log's messages read, and their stage against its calibration.
  io::AutopilotSource imu_source, mag_source;
  std::vector<std::string> warnings;  ///< what the user should know, one line each
  std::vector<std::string> written;   ///< files written, in order
  /// `calibrate`: every note and warning of the fits, with its code and figures.
  Diagnostics diagnostics;
  std::optional<models::ImuCalibration> calibration;  ///< `calibrate`: the fitted calibration
  std::optional<noise::NoiseAnalysis> noise;          ///< `noise`: the analysis
  /// `calibrate --acc-model auto`: the table the accelerometer model was chosen from.
  using ModelTrial = report::ModelChoiceRow;
  std::vector<ModelTrial> accel_model_choice;
  /// The gyroscope's (rmse in deg, held out by motion).
  std::vector<ModelTrial> gyro_model_choice;
};

/// The name of an exit code in the summary's `status`.
std::string_view status_name(ExitCode code);

/// The JSON text (an object, two-space indented, ending in a newline).
std::string summary_json(const RunSummary& summary);

}  // namespace plumb::cli
