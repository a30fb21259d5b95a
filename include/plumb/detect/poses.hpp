#pragma once
/// @file
/// The still poses of a log at one still threshold: the still start found, every still
/// interval at `threshold_factor` × its variance, and the intervals summarised as poses (those
/// closer in direction than `merge_angle_deg` merged). What `plumb inspect` shows, and where a
/// calibration with a given accelerometer model takes its poses from.

#include <string>
#include <vector>

#include "plumb/detect/static_detector.hpp"
#include "plumb/detect/still_pose.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::detect {

struct PoseDetectionOptions {
  StaticDetectorOptions detector;
  double threshold_factor = 6.0;  ///< still threshold, × the still start's variance [1]
  double merge_angle_deg = 2.0;   ///< consecutive intervals closer than this are one pose [deg]

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

struct PoseDetection {
  StillStart still_start;
  double threshold_factor = 0.0;  ///< the threshold used [1]
  std::vector<StillPose> poses;   ///< in time order, the still start's among them
  /// Turning stretches cut out of still intervals (detect/turn_cut.hpp), in time order.
  std::vector<SampleRange> turns;
};

/// Finds the still start and the poses. Throws DataError when the log has no still start, and
/// InputError when it has no accelerometer or the options are out of range.
PoseDetection detect_poses(const io::ImuLog& log, const PoseDetectionOptions& options = {});

}  // namespace plumb::detect
