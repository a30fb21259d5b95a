#pragma once
/// @file
/// What a fit says besides its numbers, as data: a status a program can switch on, and
/// diagnostics that each carry a code (for programs), a severity, the sensor they are about, a
/// message a person can act on, and the figures the message quotes (for tables and plots).
/// Front ends (the summary, --json, the report, Python) render these; a fit only fills them.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace plumb {

/// How a fit ended.
enum class FitStatus {
  kNotRun,         ///< not attempted
  kConverged,      ///< the solver met its tolerance
  kNoConvergence,  ///< the solver stopped at its iteration limit (the result is its last point)
  kRefused,        ///< the data cannot support this fit (the reason says why)
  kGiven,          ///< not fitted: a model given by the user, used as it is
};

/// "not run", "converged", "no convergence", "refused", "given".
std::string_view to_string(FitStatus s);

enum class Severity {
  kNote,     ///< a decision taken on the way (units detected, threshold chosen)
  kWarning,  ///< something about the result the user should know
};

/// The sensor a diagnostic is about (kLog: the recording as a whole).
enum class Sensor { kLog, kAccel, kGyro, kMag };

/// "log", "accelerometer", "gyroscope", "magnetometer".
std::string_view to_string(Sensor s);

/// What a diagnostic is about; stable names (to_string) for programs and files.
enum class DiagnosticCode {
  kUnitsDetected,     ///< input units told from the data, with the figure that told them
  kUnitsNotStated,    ///< input units assumed (raw counts): nothing said otherwise
  kStillStart,        ///< where the still start was found, and how
  kThresholdChosen,   ///< the still threshold the sweep chose
  kModelGiven,        ///< a given model was used, not fitted
  kDataChoice,        ///< the data the accelerometer fit used (poses, tumble, both) and why
  kTumbleModel,       ///< a tumble is fitted with the linear model only
  kSaturation,        ///< readings at the sensor's range were seen
  kMissingDirection,  ///< no pose (or sample) covers a direction
  kWeakPoseSet,       ///< the poses leave parameters weakly determined
  kWeaklyDetermined,  ///< parameters weakly determined (noise amplified)
  kNoConvergence,     ///< a fit stopped at its iteration limit
  kMotionLeftOut,     ///< a motion was not used in the gyroscope fit
  kGyroBias,          ///< about the gyroscope's bias (drift, temperature)
  kModelChoice,       ///< how a model choice went
  kAlignment,         ///< the magnetometer's alignment to the accelerometer
  kFieldDisturbed,    ///< the magnetic field is not constant over the log
  kCoverage,          ///< a sensor's samples cover directions unevenly
  kOther,             ///< anything else
};

/// The code's stable name, e.g. "weak_pose_set".
std::string_view to_string(DiagnosticCode c);

/// One thing a fit (or a reader) says.
struct Diagnostic {
  DiagnosticCode code = DiagnosticCode::kOther;
  Severity severity = Severity::kNote;
  Sensor sensor = Sensor::kLog;
  std::string message;  ///< one line a person can act on (what the summary prints)
  /// The figures the message quotes, by name (e.g. {"amplification", 15.9}); units as the
  /// message states them.
  std::vector<std::pair<std::string, double>> values;
};

using Diagnostics = std::vector<Diagnostic>;

/// The messages of `d` with severity `s`, in order (the lines a terminal prints).
std::vector<std::string> messages(const Diagnostics& d, Severity s);

}  // namespace plumb
