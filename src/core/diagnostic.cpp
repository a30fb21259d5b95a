#include "plumb/core/diagnostic.hpp"

namespace plumb {

std::string_view to_string(FitStatus s) {
  switch (s) {
    case FitStatus::kNotRun:
      return "not run";
    case FitStatus::kConverged:
      return "converged";
    case FitStatus::kNoConvergence:
      return "no convergence";
    case FitStatus::kRefused:
      return "refused";
    case FitStatus::kGiven:
      return "given";
  }
  return "unknown";
}

std::string_view to_string(Sensor s) {
  switch (s) {
    case Sensor::kLog:
      return "log";
    case Sensor::kAccel:
      return "accelerometer";
    case Sensor::kGyro:
      return "gyroscope";
    case Sensor::kMag:
      return "magnetometer";
  }
  return "unknown";
}

std::string_view to_string(DiagnosticCode c) {
  switch (c) {
    case DiagnosticCode::kUnitsDetected:
      return "units_detected";
    case DiagnosticCode::kUnitsNotStated:
      return "units_not_stated";
    case DiagnosticCode::kStillStart:
      return "still_start";
    case DiagnosticCode::kThresholdChosen:
      return "threshold_chosen";
    case DiagnosticCode::kModelGiven:
      return "model_given";
    case DiagnosticCode::kDataChoice:
      return "data_choice";
    case DiagnosticCode::kTumbleModel:
      return "tumble_model";
    case DiagnosticCode::kSaturation:
      return "saturation";
    case DiagnosticCode::kMissingDirection:
      return "missing_direction";
    case DiagnosticCode::kWeakPoseSet:
      return "weak_pose_set";
    case DiagnosticCode::kWeaklyDetermined:
      return "weakly_determined";
    case DiagnosticCode::kNoConvergence:
      return "no_convergence";
    case DiagnosticCode::kMotionLeftOut:
      return "motion_left_out";
    case DiagnosticCode::kGyroBias:
      return "gyro_bias";
    case DiagnosticCode::kModelChoice:
      return "model_choice";
    case DiagnosticCode::kAlignment:
      return "alignment";
    case DiagnosticCode::kFieldDisturbed:
      return "field_disturbed";
    case DiagnosticCode::kCoverage:
      return "coverage";
    case DiagnosticCode::kOther:
      return "other";
  }
  return "unknown";
}

std::vector<std::string> messages(const Diagnostics& d, Severity s) {
  std::vector<std::string> out;
  for (const auto& x : d)
    if (x.severity == s) out.push_back(x.message);
  return out;
}

}  // namespace plumb
