#pragma once
/// @file
/// Static (still) interval detection, imu_tk style but with the still start detected rather
/// than assumed: a centred sliding window gives, at every sample, the norm of the per-axis
/// variance of the accelerometer (and of the gyroscope where present); a sample is still when
/// each norm is below `threshold_factor` times its value over the still start.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "plumb/io/imu_log.hpp"

namespace plumb::detect {

struct StaticDetectorOptions {
  /// Length of the sliding variance window [s].
  double window_s = 1.0;
  /// Shortest still start accepted [s]; the still start is the first still stretch this long.
  double min_still_start_s = 5.0;
  /// Shortest pose kept, after trimming [s].
  double min_pose_s = 1.0;
  /// Trimmed off both ends of every interval [s], where the hand is settling or leaving.
  double trim_s = 0.1;
  /// Use the gyroscope's variance too, when the log has one.
  bool use_gyro = true;
  /// Longest step between timestamps accepted [s]; a longer gap is refused (DataError): the
  /// sensor may have moved unseen, and the sample-count windows would straddle it.
  double max_gap_s = 10.0;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// A half-open range of sample indices [begin, end).
struct SampleRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  [[nodiscard]] std::size_t size() const { return end - begin; }
};

/// The still start and the noise level it sets.
struct StillStart {
  SampleRange range;
  double accel_variance = 0.0;  ///< median windowed variance norm of the accelerometer [in^2]
  double gyro_variance = 0.0;   ///< likewise for the gyroscope (0 without one)
};

/// Windowed variance norms at every sample, computed once and thresholded many times.
class StaticDetector {
 public:
  /// Throws DataError when the timestamps have a gap longer than options.max_gap_s.
  StaticDetector(const io::ImuLog& log, StaticDetectorOptions options);

  /// Finds the still start; throws DataError when the log has none (`no still start: ...`).
  [[nodiscard]] StillStart still_start() const;

  /// Still intervals at `factor` × the still start's variance, trimmed and at least
  /// `min_pose_s` long, in time order. The still start is among them.
  [[nodiscard]] std::vector<SampleRange> intervals(const StillStart& start, double factor) const;

  [[nodiscard]] const std::vector<double>& accel_variance() const { return acc_var_; }
  [[nodiscard]] const std::vector<double>& gyro_variance() const { return gyr_var_; }
  [[nodiscard]] std::size_t window_samples() const { return window_; }

 private:
  std::vector<SampleRange> runs(const std::vector<bool>& mask, std::size_t min_len) const;
  const io::ImuLog& log_;
  StaticDetectorOptions options_;
  std::size_t window_ = 0;
  std::vector<double> acc_var_, gyr_var_;
};

/// Norm of the per-axis variance over a centred window of `window` samples at every sample
/// (the window is cut at the ends of the log). Accumulates in long double around the mean,
/// so hours of data with large offsets (raw counts near 32768) lose no precision.
std::vector<double> windowed_variance_norm(const std::vector<Eigen::Vector3d>& x,
                                           std::size_t window);

}  // namespace plumb::detect
