#pragma once
/// @file
/// A still interval cut where it turns. A slow turn changes a windowed variance little (the
/// readings move smoothly), so holds joined by slow turns can pass a variance threshold as
/// one interval; the turn shows as a step between the means of neighbouring windows far
/// larger than the noise allows. Each still part of at least a minimum length is kept
/// (docs/still_detection.md, "Cutting at turns").

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "plumb/detect/static_detector.hpp"

namespace plumb::detect {

struct TurnCutOptions {
  /// Each of the two neighbouring windows whose means are compared [samples].
  std::size_t window = 25;
  /// A step is a turn when its squared length exceeds this many times its expected value
  /// under the still noise: for white noise that ratio is χ²₃/3 distributed, above 50/3 ≈
  /// 16.7 (χ²₃ > 50) with odds of 1e-10 a sample.
  double step_factor = 50.0;
  /// Shortest part kept [samples].
  std::size_t min_len = 50;
};

/// The still parts of `range` of `x` (the accelerometer, or the gyroscope), given the still
/// level: the norm of the per-axis variance of a still sample (StillStart's) [in²]. Adds the
/// turning stretches cut out to `turns` when not null. A range with no turn comes back whole.
std::vector<SampleRange> cut_at_turns(const std::vector<Eigen::Vector3d>& x, SampleRange range,
                                      double still_variance_norm, const TurnCutOptions& options,
                                      std::vector<SampleRange>* turns = nullptr);

/// The still core of `range` of `x`: its ends trimmed, `step` samples at a time from the end
/// whose removal lowers the spread more, until the trace of the sample covariance is at most
/// `max_spread` [in²]. A hold reached and left by slow turns keeps the turns' slow tails,
/// which a step test cannot see; they raise the spread. Empty when the core would be shorter
/// than `min_len` samples.
std::optional<SampleRange> still_core(const std::vector<Eigen::Vector3d>& x, SampleRange range,
                                      double max_spread, std::size_t min_len, std::size_t step);

}  // namespace plumb::detect
