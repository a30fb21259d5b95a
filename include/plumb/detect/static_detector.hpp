#pragma once
/// @file
/// Static (still) interval detection, imu_tk style but with the still start detected rather
/// than assumed: a centred sliding window gives, at every sample, the norm of the per-axis
/// variance of the accelerometer (and of the gyroscope where present); a sample is still when
/// each norm is below `threshold_factor` times its value over the still start. A log without a
/// still start (short holds only) takes its still level from its own quietest windows instead,
/// with a window that fits short holds (docs/still_detection.md).

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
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
  /// Without a still start: the variance window [s], short enough for holds of 1-2 s, and the
  /// shortest pose kept then [s].
  double short_window_s = 0.4;
  double short_min_pose_s = 0.5;
  /// Without a still start a still gyroscope must also read its bias: a window whose mean rate
  /// is farther from the quiet windows' median rate than this many times the quiet level's
  /// standard deviation is turning (a slow steady turn has a quiet variance).
  double rate_tolerance = 4.0;
  /// Cut a still interval where its accelerometer's (or gyroscope's) mean steps between
  /// neighbouring windows of turn_window_s by more than noise allows (a slow turn the variance
  /// let through, detect/turn_cut.hpp); the parts of short_min_pose_s or more are kept.
  bool cut_at_turns = true;
  double turn_window_s = 0.25;
  double turn_step_factor = 50.0;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// A half-open range of sample indices [begin, end).
struct SampleRange {
  std::size_t begin = 0;
  std::size_t end = 0;
  [[nodiscard]] std::size_t size() const { return end - begin; }
};

/// How the still level was found.
enum class StillRule {
  kStillStart,       ///< from the first still stretch of min_still_start_s or more
  kQuietestWindows,  ///< no still start: from the quietest windows of the whole log
};

/// The still start and the noise level it sets. Under kQuietestWindows `range` is the first
/// still interval (the gyroscope's bias is taken there) and the variances are the quiet level.
struct StillStart {
  SampleRange range;
  double accel_variance = 0.0;  ///< median windowed variance norm of the accelerometer [in^2]
  double gyro_variance = 0.0;   ///< likewise for the gyroscope (0 without one)
  StillRule rule = StillRule::kStillStart;
  double window_s = 0.0;  ///< the variance window used [s]
  /// One line: which rule found the still level and why (for notes and `inspect`).
  std::string description;
};

/// Windowed variance norms at every sample, computed once and thresholded many times.
class StaticDetector {
 public:
  /// Throws DataError when the timestamps have a gap longer than options.max_gap_s. Finds
  /// the still level: the still start when there is one, else the quietest windows (with the
  /// short window).
  StaticDetector(const io::ImuLog& log, StaticDetectorOptions options);

  /// The still start; throws DataError when the log has no still interval at all.
  [[nodiscard]] StillStart still_start() const;

  /// Still intervals at `factor` × the still start's variance, trimmed and at least
  /// `min_pose_s` long, in time order. The still start is among them.
  /// The turning stretches cut out of them are added to `turns` when it is not null.
  [[nodiscard]] std::vector<SampleRange> intervals(const StillStart& start, double factor,
                                                   std::vector<SampleRange>* turns = nullptr) const;

  [[nodiscard]] const std::vector<double>& accel_variance() const { return acc_var_; }
  [[nodiscard]] const std::vector<double>& gyro_variance() const { return gyr_var_; }
  [[nodiscard]] std::size_t window_samples() const { return window_; }

 private:
  std::vector<SampleRange> runs(const std::vector<bool>& mask, std::size_t min_len,
                                std::size_t dilate = 0) const;
  void compute_variances(double window_s);
  std::optional<StillStart> find_still_start(std::string* failure) const;
  std::optional<StillStart> find_quietest_windows(std::string* failure);
  [[nodiscard]] bool turning(std::size_t i) const;
  std::vector<SampleRange> cut_turns(std::vector<SampleRange> ranges, double accel_level,
                                     double gyro_level, std::size_t min_len,
                                     std::vector<SampleRange>* turns) const;
  [[nodiscard]] std::optional<SampleRange> first_not_moving(
      const std::vector<SampleRange>& ranges) const;

  const io::ImuLog& log_;
  StaticDetectorOptions options_;
  std::size_t window_ = 0;
  std::vector<double> acc_var_, gyr_var_;
  double acc_floor_ = 0.0, gyr_floor_ = 0.0;  ///< their quietest tenth's level
  /// Quietest-windows rule: each window's mean rate's distance from the quiet median rate,
  /// and the distance beyond which it is turning.
  std::vector<double> rate_offset_;
  double rate_limit_ = 0.0;
  std::optional<StillStart> start_;
  std::string failure_;  ///< why no still interval was found, when none was
};

/// Norm of the per-axis variance over a centred window of `window` samples at every sample
/// (the window is cut at the ends of the log). Accumulates in long double around the mean,
/// so hours of data with large offsets (raw counts near 32768) lose no precision.
std::vector<double> windowed_variance_norm(const std::vector<Eigen::Vector3d>& x,
                                           std::size_t window);

/// The mean of a centred window of `window` samples at every sample (cut at the ends).
std::vector<Eigen::Vector3d> windowed_mean(const std::vector<Eigen::Vector3d>& x,
                                           std::size_t window);

/// How still a stretch of accelerometer samples is, from the samples alone.
struct Stillness {
  /// 1 − |mean a| / mean |a|: a turning vector's mean is shorter than its samples (a still
  /// pose's only by its noise, ~1e-5) [1].
  double shortfall = 0.0;
  /// Variance over half the mean squared successive difference: ~1 for white noise, large
  /// when the spread is a slow motion rather than noise [1].
  double smoothness = 1.0;
  /// Moving: the mean is short by more than noise explains, and the spread is motion.
  [[nodiscard]] bool moving() const { return shortfall > 1e-3 && smoothness > 10.0; }
};
Stillness stillness(const std::vector<Eigen::Vector3d>& x, SampleRange range);

}  // namespace plumb::detect
