#pragma once
/// @file
/// The accelerometer from the quasi-static samples of a slow motion (a hand tumble, or the
/// slow turns between still poses): the log is cut into short windows, the windows whose
/// spread shows the sensor hardly turned or shook are kept as pseudo-poses (their mean, with
/// a covariance that covers the noise and the motion's effect on |mean|), and the pose fit
/// (accel_fit.hpp) runs on them with iterative rejection and a covariance inflated for the
/// windows' correlation. Method: docs/accel_tumble.md.

#include <string>
#include <vector>

#include "plumb/calib/accel_fit.hpp"
#include "plumb/detect/static_detector.hpp"
#include "plumb/detect/still_pose.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::calib {

/// Which data the accelerometer fit uses.
enum class AccelData {
  kPoses,   ///< the still poses only
  kTumble,  ///< the quasi-static samples of the motion only (no still poses needed)
  kBoth,    ///< the still poses, joined by the motion's quasi-static samples
  kAuto,    ///< chosen: see docs/accel_tumble.md
};
std::string_view to_string(AccelData d);
/// "poses", "tumble", "both" or "auto"; throws InputError otherwise.
AccelData parse_accel_data(std::string_view name);

/// How quasi-static windows are found and weighed.
struct QuasiStaticOptions {
  double window_s = 0.2;  ///< length of one window [s]
  /// A window is kept when the shortfall of its mean's norm that its spread implies
  /// (excess variance / 2|g|) is at most this many standard deviations of its mean's noise.
  double max_shortfall_sigmas = 1.0;
  /// With a gyroscope in deg/s or rad/s: windows turning faster than this are left out
  /// [deg/s].
  double max_rate_dps = 60.0;
  /// Fewest windows kept; fewer refuse the tumble.
  std::size_t min_windows = 30;
  /// Windows within this of a still pose are left out of the motion's samples [s].
  double pose_margin_s = 0.5;
  /// Rejection: a window whose residual exceeds this many of its standard deviations.
  double reject_sigmas = 4.0;
  int reject_rounds = 4;
  /// In `both`, the motion's total weight is at most this fraction of the poses'...
  double max_weight_ratio = 1.0;
  /// ... counting the windows whose gravity direction lies within this of a still pose's
  /// [deg]: where no pose is, the motion has nothing to outweigh, and keeps its own weight.
  double cap_radius_deg = 45.0;
  /// With the motion (both, auto): a "still" pose whose spread exceeds this many times the
  /// white noise turned during its hold; it is left to the motion's windows.
  double max_pose_spread = 4.0;

  bool IsValid(std::string* error) const;
};

/// The quasi-static samples a fit used, and what was done to them.
struct QuasiStaticSummary {
  std::size_t windows = 0;       ///< windows of the log (outside the still poses)
  std::size_t quasi_static = 0;  ///< kept as quasi-static
  std::size_t rejected = 0;      ///< of those, rejected as outliers by the fit
  double noise_raw = 0.0;        ///< white noise per sample, per axis [input units]
  double motion_sigma = 0.0;     ///< scatter of |a| the noise does not explain [out units]
  double correlation = 1.0;      ///< variance inflation for correlated windows (>= 1)
  double weight_scale = 1.0;     ///< factor on their variances from the weight cap (>= 1)
  std::size_t capped = 0;        ///< windows near a still pose, which the cap scaled
  /// Factor on the still poses' variances: their own fit's χ²/dof when above 1 (both).
  double pose_scale = 1.0;
  double rmse_before = 0.0, rmse_after = 0.0;  ///< |a| − g over the kept windows [out units]
};

/// "weight cap x5.00", or "weight cap x5.00 on the 1600 near a still pose" when some kept
/// windows lie farther from every pose and kept their own weight.
std::string weight_cap_text(const QuasiStaticSummary& q);

/// White-noise variance per axis of the accelerometer [input units²], from second
/// differences (which slow motion hardly reaches), taken robustly.
Eigen::Vector3d accel_white_noise(const io::ImuLog& log);

/// Quasi-static windows of `log` as pseudo-poses (StillPose::quasi_static set, in time
/// order), leaving out samples within `exclude` (the still poses, padded by pose_margin_s).
/// `summary` gets the counts and the noise. Refuses (DataError) fewer than min_windows.
std::vector<detect::StillPose> find_quasi_static(const io::ImuLog& log,
                                                 const std::vector<detect::SampleRange>& exclude,
                                                 const QuasiStaticOptions& options,
                                                 QuasiStaticSummary& summary);
/// The same with the white noise already known (accel_white_noise(log)).
std::vector<detect::StillPose> find_quasi_static(const io::ImuLog& log,
                                                 const std::vector<detect::SampleRange>& exclude,
                                                 const QuasiStaticOptions& options,
                                                 QuasiStaticSummary& summary,
                                                 const Eigen::Vector3d& white_noise);

/// Fits `poses` (may be empty) with the quasi-static windows `windows`: rejects outliers,
/// adds the unexplained scatter to each window's variance, inflates it for the windows'
/// correlation and caps their weight at the poses'. Returns the fit of poses + kept windows;
/// `kept` gets those windows, `summary` the figures.
AccelFitSummary fit_with_quasi_static(const std::vector<detect::StillPose>& poses,
                                      std::vector<detect::StillPose> windows,
                                      const AccelFitOptions& fit, const QuasiStaticOptions& options,
                                      std::vector<detect::StillPose>& kept,
                                      QuasiStaticSummary& summary);

}  // namespace plumb::calib
