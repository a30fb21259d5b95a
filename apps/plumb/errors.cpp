#include "errors.hpp"

#include <CLI/CLI.hpp>

namespace plumb::cli {

ExitCode exit_code_of(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e)) return ExitCode::kBadInput;
  if (dynamic_cast<const DataError*>(&e)) return ExitCode::kUnsupported;
  if (dynamic_cast<const CLI::Error*>(&e)) return ExitCode::kUsage;
  return ExitCode::kInternal;
}

std::string_view flag_hint(Remedy remedy) {
  switch (remedy) {
    case Remedy::kNone:
      return "";
    case Remedy::kNameColumns:
      return "pass --columns (e.g. --columns t,ax,ay,az,gx,gy,gz)";
    case Remedy::kNameTimeColumn:
      return "pass --rate HZ (or --columns with a 't' column)";
    case Remedy::kGiveRate:
      return "pass --rate HZ";
    case Remedy::kGiveTimeUnits:
      return "pass --time-units s|ms|us|ns";
    case Remedy::kGiveTemperature:
      return "name it with --columns, e.g. ...,temp";
    case Remedy::kGiveAccelScale:
      return "pass --calibration calib.yaml or a nominal scale such as --acc-lsb-per-g 16384";
    case Remedy::kGiveGyroScale:
      return "pass --calibration calib.yaml or a nominal scale such as --gyro-lsb-per-dps 131";
    case Remedy::kGiveGyroUnits:
      return "pass --gyro-units rad/s or deg/s";
    case Remedy::kSplitAtGaps:
      return "pass --split-gaps to cut the log at gaps and pool the pieces";
    case Remedy::kMagnetometerAlone:
      return "to calibrate the magnetometer alone (in its own frame), add --no-accel";
    case Remedy::kUseNineParameterModel:
      return "or calibrate with --acc-model linear";
    case Remedy::kUseStdin:
      return "pipe a file through --stdin instead";
    case Remedy::kLeaveGyroOut:
      return "to calibrate the other sensors without it, add --no-gyro";
    case Remedy::kLeaveMagOut:
      return "to calibrate the other sensors without it, add --no-mag";
  }
  return "";
}

std::string message_of(const std::exception& e) {
  std::string m = e.what();
  if (const auto* pe = dynamic_cast<const Error*>(&e)) {
    const std::string_view hint = flag_hint(pe->remedy());
    if (!hint.empty()) m += "; " + std::string(hint);
  }
  return m;
}

}  // namespace plumb::cli
