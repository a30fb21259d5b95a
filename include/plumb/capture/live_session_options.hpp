#pragma once
/// @file
/// The options of a live recording (capture::LiveSession): how it decides still or moving
/// and when a hold is a pose, and what the protocol needs to be complete.

#include <cstddef>
#include <string>

#include "plumb/calib/accel_fit.hpp"

namespace plumb::capture {

struct LiveSessionOptions {
  double still_start_s = 10.0;      ///< still start to count down [s]
  double window_s = 0.5;            ///< sliding variance window [s]
  double still_factor = 10.0;       ///< still: variance below this × the still start's [1]
  double min_hold_s = 2.0;          ///< a still stretch becomes a pose after this long [s]
  double merge_angle_deg = 2.0;     ///< a pose this close to the one before extends it [deg]
  std::size_t min_poses = 20;       ///< complete: at least this many poses, still start included
  double min_coverage = 0.5;        ///< complete: fraction of the 26 direction cells covered [1]
  double min_rotation_deg = 180.0;  ///< complete: rotation about every body axis [deg]
  std::size_t fit_every = 3;        ///< rerun the accelerometer fit every this many new poses
  /// The fit run on the poses (min_poses, units; gravity 1 g by default so the residual is
  /// in g whatever the raw units).
  calib::AccelFitOptions fit;

  bool IsValid(std::string* error) const;
};

}  // namespace plumb::capture
