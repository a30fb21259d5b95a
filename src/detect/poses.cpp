#include "plumb/detect/poses.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "plumb/core/error.hpp"

namespace plumb::detect {

bool PoseDetectionOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!detector.IsValid(error)) return false;
  if (!(threshold_factor > 0 && std::isfinite(threshold_factor)))
    return bad("the still threshold must be a positive factor");
  if (!(merge_angle_deg >= 0 && merge_angle_deg < 90))
    return bad("merge_angle_deg must be in [0, 90)");
  return true;
}

PoseDetection detect_poses(const io::ImuLog& log, const PoseDetectionOptions& options) {
  require_valid(options, "pose detection options");
  if (!log.has_accel() && !log.has_gyro())
    throw InputError(fmt::format("{}: no accelerometer or gyroscope columns", log.source));
  PoseDetection out;
  const StaticDetector detector(log, options.detector);
  out.still_start = detector.still_start();
  out.threshold_factor = options.threshold_factor;
  out.poses = summarize_poses(
      log, detector.intervals(out.still_start, options.threshold_factor, &out.turns),
      options.merge_angle_deg);
  std::sort(out.turns.begin(), out.turns.end(),
            [](const SampleRange& a, const SampleRange& b) { return a.begin < b.begin; });
  return out;
}

}  // namespace plumb::detect
