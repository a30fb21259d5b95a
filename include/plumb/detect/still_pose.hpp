#pragma once
/// @file
/// A still pose: one static interval of a log reduced to the statistics the calibrators use.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "plumb/detect/static_detector.hpp"
#include "plumb/io/imu_log.hpp"

namespace plumb::detect {

struct StillPose {
  detect::SampleRange range;                                 ///< span of the pose's samples
  std::vector<detect::SampleRange> parts;                    ///< the still intervals in it
  std::size_t sample_count = 0;                              ///< samples in `parts`
  double t_begin_s = 0.0, t_end_s = 0.0;                     ///< time span [s]
  Eigen::Vector3d accel_mean_raw = Eigen::Vector3d::Zero();  ///< [accel input units]
  Eigen::Matrix3d accel_cov_raw = Eigen::Matrix3d::Zero();   ///< sample covariance [in^2]
  Eigen::Vector3d gyro_mean_raw = Eigen::Vector3d::Zero();   ///< [gyro input units], if any
  double temp_mean_c = 0.0;                                  ///< [degC], NaN without temperature
  /// ≥ 0 when this is one piece of a longer pose (the still start cut by time for the
  /// temperature model): the index of that pose. Pieces share that pose's weight and are
  /// never held out alone.
  int piece_of = -1;
  /// A quasi-static window of a motion (calib/accel_quasi_static.hpp), not a still pose: its
  /// accel_cov_raw / sample_count is the whole variance of its mean, taken as given; it is
  /// never held out.
  bool quasi_static = false;
  [[nodiscard]] std::size_t samples() const { return sample_count; }
  [[nodiscard]] double duration_s() const { return t_end_s - t_begin_s; }
};

/// Means and covariances of each interval. Consecutive intervals whose accelerometer
/// directions differ by less than `merge_angle_deg` (a pose interrupted by a brief twitch)
/// are one pose; 0 keeps every interval apart. Directions are taken about the centre of a
/// sphere fitted to the interval means, so raw counts with large offsets work.
std::vector<StillPose> summarize_poses(const io::ImuLog& log,
                                       const std::vector<detect::SampleRange>& ranges,
                                       double merge_angle_deg = 0.0);

/// The range the accelerometer reached in a log, to tell poses pinned at it (saturated).
struct AccelExtremes {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();  ///< smallest reading per axis [input units]
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();  ///< largest reading per axis [input units]
};
AccelExtremes accel_extremes(const io::ImuLog& log);

/// Axes on which `pose` is saturated, bit k for axis k: half or more of its samples read
/// exactly the log's extreme on that axis while another axis shows noise in the pose (noise
/// does not vanish from one axis in one orientation; a reading flattened against the range
/// does).
unsigned saturated_axes(const io::ImuLog& log, const StillPose& pose, const AccelExtremes& ext);

}  // namespace plumb::detect
